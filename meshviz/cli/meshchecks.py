"""``meshviz mesh``'s checks of its own options, made before anything is loaded or meshed.

- distances and depths that cannot be right (a negative snap, a floor deeper than any sea) are
  refused naming the flag; valid but implausible ones (a time step of a day, a snap of 500 km)
  are warned about, as the parameters are (:mod:`meshviz.core.inputs.plausible`);
- the grid's size is checked from its coordinates alone: the nodes read from the file and the
  projected grid the metric is sampled on (:func:`check_sizes`), naming the flag that fixes it;
- a write that fails on a full disk says so (:func:`disk_full`).
"""

from __future__ import annotations

import math
import os
import warnings

from meshviz.core.errors import MeshvizWarning, ParameterError

#: No sea is deeper (m): a model-depth floor beyond it would write every depth as the floor.
DEEPEST_SEA = 11_000.0
#: (flag, dest, unit, what, largest plausible value): warned about beyond it.
PLAUSIBLE = (
    ("--dt", "dt", "s", "model time step (external modes step seconds to minutes)", 3600.0),
    ("--coast-snap", "coast_snap", "km", "snapping distance (the default is one grid cell)",
     100.0),
    ("--domain-snap", "domain_snap", "km", "snapping distance (the default is one grid cell)",
     100.0),
    ("--blend", "blend", "km", "blending band (the default is 3 grid cells)", 1000.0),
    ("--min-output-depth", "min_output_depth", "m", "depth floor of the model formats (ADCIRC's "
     "users floor at about 1 m)", 100.0),
)


def check_options(args) -> None:
    """Refuse what cannot be right and warn about what is implausible, naming the flag."""
    for flag, value, what in (("--min-output-depth", args.min_output_depth, "a depth ≥ 0 m"),
                              ("--coast-snap", args.coast_snap, "a distance ≥ 0 km"),
                              ("--domain-snap", getattr(args, "domain_snap", None),
                               "a distance ≥ 0 km"),
                              ("--grid-spacing", getattr(args, "grid_spacing", None),
                               "a distance > 0 km")):
        positive = flag == "--grid-spacing"
        if value is not None and not (math.isfinite(value) and (value > 0 if positive
                                                                 else value >= 0)):
            raise ParameterError(f"{flag} must be {what}, got {value:g}")
    if args.min_output_depth > DEEPEST_SEA:
        raise ParameterError(f"--min-output-depth {args.min_output_depth:g} m is deeper than any "
                             f"sea ({DEEPEST_SEA:,.0f} m): every depth of fort.14, hgrid.gr3 and "
                             "mesh.2dm would be written as it; give a floor of about 1 m, or 0")
    for flag, dest, unit, what, high in PLAUSIBLE:
        value = getattr(args, dest, None)
        if value is not None and value > high:
            warnings.warn(f"{flag} {value:g} {unit} is over {high:g} {unit}, an implausible "
                          f"{what}: is that what you meant?", MeshvizWarning, stacklevel=2)
    workers = getattr(args, "workers", None)
    cores = os.cpu_count() or 1
    if workers is not None and not args.scheduler and workers > 4 * cores:
        warnings.warn(f"--workers {workers} starts {workers} local processes on a machine with "
                      f"{cores} cores, each holding its tiles' bathymetry: is that what you "
                      "meant? (--scheduler uses a cluster's workers)", MeshvizWarning,
                      stacklevel=2)


def check_sizes(paths, bbox, variables, params) -> None:
    """The first grid's window and the projected grid it makes, checked from the coordinates
    before the data are read (:func:`meshviz.core.inputs.bathymetry.peek`): a grid too large
    to read names ``--bbox``; a projected grid too large names ``--grid-spacing``. A grid in a
    projected CRS (a survey) is checked by its own reader."""
    from meshviz.core.geo.grid import check_grid_size, finest_spacing
    from meshviz.core.geo.projection import Projector
    from meshviz.core.inputs.bathymetry import check_source_size, peek
    from meshviz.core.inputs.survey import is_projected

    variables = list(variables or [])
    for k, path in enumerate(paths):
        if is_projected(path):
            continue
        var = variables[k] if len(variables) > 1 else (variables[0] if variables else None)
        window = peek(path, bbox, variable=var)
        check_source_size(window)
        if k == 0:
            projector = Projector.for_grid(params.domain.crs, window)
            spacing = params.domain.grid_spacing or finest_spacing(window)
            check_grid_size(window.bbox, projector, spacing, str(path))
        else:
            return  # later sources are read over the first's extent only (checked on reading)


def disk_full(out, exc) -> str | None:
    """"no space left on device" with what is free, when the filesystem of ``out`` is (nearly)
    full after a write failed with ``exc``; None otherwise (the failure is something else)."""
    errno_full = getattr(exc, "errno", None) == 28 or "No space left" in str(exc)
    try:
        st = os.statvfs(out)
        free = st.f_bavail * st.f_frsize
        nearly = free < max(16e6, 0.001 * st.f_blocks * st.f_frsize)
    except OSError:
        free, nearly = None, False
    if not (errno_full or nearly):
        return None
    shown = "" if free is None else f" ({free / 1e6:,.1f} MB free)"
    return (f"cannot write to --out {out}: no space left on device{shown}; free some space or "
            "choose another --out (nothing was left there)")
