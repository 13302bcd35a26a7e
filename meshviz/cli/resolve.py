"""Parameters of ``meshviz mesh`` / ``gui``: the preset, then ``--params``, then the flags.

The flags only convert units (km on the command line, metres in the core); every check is the
parameter dataclasses' own (:mod:`meshviz.core.params`). When a check fails on a value that
came from a flag, its message is re-worded with the flag and the unit the user typed.
"""

from __future__ import annotations

import argparse

from meshviz.core.errors import ParameterError
from meshviz.core.inputs.paramfile import merged_dict, params_from_dict, read_toml
from meshviz.core.params import FieldError, Params

from .tideflags import apply as apply_tide_flags

#: flag dest -> (section, key, factor to core units, flag as typed, CLI unit).
FLAGS = {
    "D_star": ("metric", "D_star", 1.0, "--D-star", "m"),
    "h_star": ("metric", "h_star", 1e3, "--h-star", "km"),
    "s": ("metric", "s", 1.0, "--s", ""),
    "h_min": ("metric", "h_min", 1e3, "--h-min", "km"),
    "h_max": ("metric", "h_max", 1e3, "--h-max", "km"),
    "depth_min": ("metric", "depth_min", 1.0, "--depth-min", "m"),
    "max_anisotropy": ("metric", "max_anisotropy", 1.0, "--max-anisotropy", ""),
    "island_area_factor": ("domain", "island_area_factor", 1.0, "--island-area-factor", ""),
    "channel_factor": ("domain", "channel_factor", 1.0, "--channel-factor", ""),
    "grid_spacing": ("domain", "grid_spacing", 1e3, "--grid-spacing", "km"),
    "hgrad": ("mesher", "hgrad", 1.0, "--hgrad", ""),
    "along_factor": ("mesher", "along_factor", 1.0, "--along-factor", ""),
    "move_coast": ("mesher", "move_coast", None, "--fixed-coast", ""),
    "optimise": ("mesher", "optimise", None, "--no-optimise", ""),
    "max_passes": ("mesher", "max_passes", 1, "--max-passes", ""),
    "max_elements": ("mesher", "max_elements", 1, "--max-elements", ""),
    "crs": ("domain", "crs", None, "--crs", ""),
    "min_dt": ("mesher", "min_dt", 1.0, "--min-dt", "s"),
    "courant": ("mesher", "courant", 1.0, "--courant", ""),
}


def resolve_params(args: argparse.Namespace) -> tuple[str, Params]:
    """(preset name, Params) from the preset, ``--params`` and the flags (later wins)."""
    path = getattr(args, "params", None)
    where = path or ""
    toml = read_toml(path) if path else {}
    preset, merged = merged_dict(toml, getattr(args, "preset", None), where)
    given = {}
    for dest, (section, key, factor, flag, unit) in FLAGS.items():
        if not hasattr(args, dest):
            continue  # --hgrad is SUPPRESSed when absent
        v = getattr(args, dest)
        if v is None and dest != "hgrad":
            continue
        merged[section][key] = v if (factor in (None, 1) or v is None) else v * factor
        given[(section, key)] = (flag, unit, factor)
    apply_tide_flags(args, merged)  # the tide flags check their own values (meshviz.cli.tideflags)
    try:
        params = Params.from_dict(merged)
    except FieldError as exc:
        hit = given.get((exc.section, exc.field))
        if hit is None:
            return preset, params_from_dict(merged, where)  # raises, naming the file
        flag, unit, factor = hit
        value = exc.value
        if isinstance(value, (int, float)) and not isinstance(value, bool) and \
                factor not in (None, 1):
            value = value / factor
        shown_value = f"{value:g}" if isinstance(value, float) else str(value)
        raise ParameterError(f"{flag} {exc.rule}{f' ({unit})' if unit else ''}, "
                             f"got {shown_value}") from None
    except ParameterError:
        return preset, params_from_dict(merged, where)  # raises, naming the file
    _warn_implausible(params, given, toml, where)
    return preset, params


def _warn_implausible(params, given: dict, toml: dict, where: str) -> None:
    """A :class:`MeshvizWarning` for each value that is valid but implausible
    (:func:`meshviz.core.inputs.plausible.implausible`), worded as the user wrote it: the flag and
    its unit, or the file and its unit (bare numbers in a file are metres). The presets'
    own values are never warned about."""
    import warnings

    from meshviz.core.errors import MeshvizWarning
    from meshviz.core.inputs.paramfile import LENGTH_FIELDS
    from meshviz.core.inputs.plausible import implausible

    for f in implausible(params):
        b = f.bound
        advice = "is that what you meant?"
        if (b.section, b.field) in given:
            flag, unit, factor = given[(b.section, b.field)]
            shown = f.value / factor if factor not in (None, 1) else f.value
            text = f"{flag} {shown:g}{f' {unit}' if unit else ''} is"
        elif b.field in (toml.get(b.section) or {}):
            raw = toml[b.section][b.field]
            bare = b.field in LENGTH_FIELDS.get(b.section, ()) and not isinstance(raw, str)
            shown = f'"{raw}"' if isinstance(raw, str) else f"{raw:g}"
            text = f"{where}: {b.field} = {shown}"
            if not bare:
                text += " is"
            else:
                text += f" is {f.value:g} m (bare numbers in a parameter file are metres),"
                if f.below and b.field in ("h_star", "h_min", "h_max", "grid_spacing"):
                    advice = f'write {b.field} = "{raw:g} km" for kilometres'
        else:
            continue  # a preset's value
        warnings.warn(f"{text} {f.crossed}, an implausible {b.what}: {advice}", MeshvizWarning,
                      stacklevel=2)
