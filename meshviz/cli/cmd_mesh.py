"""``meshviz mesh``: design a mesh and write it (mesh.nc, mesh.msh, mesh.vtu by default) with
report.json.

The inputs are checked before any meshing: the parameters, the bathymetry (its variable, units
and sign), the formats, and that ``--out`` can be written. The files are written into a private
directory inside ``--out`` and renamed together at the end, so an error or Ctrl-C at any moment
leaves ``--out`` as it was.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import BudgetError, ParameterError, WriteError, one_line
from meshviz.core.geo.regions import REGIONS
from meshviz.core.io import FORMATS
from meshviz.core.outputs import MIN_OUTPUT_DEPTH

from . import domainflags as domain_flags
from . import meshchecks
from .common import (
    ProgressLine,
    hgrad_type,
    interrupt_once,
    list_type,
    positive_int,
    preset_default,
    seconds_type,
    warnings_as_lines,
)
from .domainflags import add_arguments as add_domain_arguments
from .inputflags import add_source_arguments
from .resolve import resolve_params
from .summary import print_summary
from .tideflags import add_arguments as add_tide_arguments

#: Formats written when --format is not given.
DEFAULT_FORMATS = ("nc", "msh", "vtu")
#: The formats --format takes (the companions come with theirs: ``ll`` with ``gr3``, ...).
CLI_FORMATS = tuple(name for name in FORMATS if not FORMATS[name].companion)
#: What ``--format all`` writes: every format, MSH in ASCII (``msh-bin`` writes the same file).
ALL_FORMATS = tuple(name for name in CLI_FORMATS if name != "msh-bin")
REPORT = "report.json"


def format_list(text: str) -> list[str]:
    """``--format nc,fort14,gr3`` → the format names to write, companions added (gr3 → ll)."""
    names = list_type(text)
    if names == ["all"]:
        names = list(ALL_FORMATS)
    unknown = [n for n in names if n not in CLI_FORMATS]
    if unknown or not names:
        raise argparse.ArgumentTypeError(
            f"unknown format {', '.join(unknown) or repr(text)} (choose from "
            f"{', '.join(CLI_FORMATS)})")
    out: list[str] = []
    for name in names:
        for n in (name, *FORMATS[name].companions):
            if n not in out:
                out.append(n)
    files = [FORMATS[n].filename for n in out]
    clash = {f for f in files if files.count(f) > 1}
    if clash:
        raise argparse.ArgumentTypeError(
            f"formats {', '.join(n for n in out if FORMATS[n].filename in clash)} would both "
            f"write {', '.join(sorted(clash))}; choose one")
    return out


def _files(name: str) -> str:
    """The files a format writes: its own and its companions' (``hgrid.gr3 + hgrid.ll``)."""
    return " + ".join(FORMATS[n].filename for n in (name, *FORMATS[name].companions))


#: The flags whose default is the preset's, as (flag, dest, metavar, what it is, the preset's
#: value): section 2's metric (Table 1) and the sea's two size factors.
METRIC_FLAGS = (
    ("--D-star", "D_star", "M", "reference depth D* of eq. 3, m", lambda p: p.metric.D_star),
    ("--h-star", "h_star", "KM", "target size h* at depth D* (eq. 3), km",
     lambda p: p.metric.h_star / 1e3),
    ("--s", "s", "S", "hydrostatic-consistency factor s of eq. 5, > 0, dimensionless",
     lambda p: p.metric.s),
    ("--h-min", "h_min", "KM", "smallest element size h_min of eq. 6, km",
     lambda p: p.metric.h_min / 1e3),
    ("--h-max", "h_max", "KM", "largest element size h_max of eq. 6, km",
     lambda p: p.metric.h_max / 1e3),
    ("--depth-min", "depth_min", "M", "safeguard: depth floor in the length scale of eq. 5, m",
     lambda p: p.metric.depth_min),
    ("--max-anisotropy", "max_anisotropy", "R", "safeguard: largest h_par/h_perp, ≥ 1, "
     "dimensionless", lambda p: p.metric.max_anisotropy),
)
SEA_FLAGS = (
    ("--island-area-factor", "island_area_factor", "F", "islands smaller than F·h_min² are "
     "dropped, dimensionless", lambda p: p.domain.island_area_factor),
    ("--channel-factor", "channel_factor", "F", "safeguard: sea channels and spikes narrower than "
     "F·h_min are removed, dimensionless, 0 = keep all", lambda p: p.domain.channel_factor),
)


def add_parser(sub) -> None:
    m = sub.add_parser(
        "mesh", help="design a mesh and write mesh.nc, mesh.msh, mesh.vtu and report.json",
        description=(
            "Design an anisotropic mesh of the sea in a bathymetry grid. Sizes are in km, depths "
            "in m. Parameters come from the preset, then --params, then the flags (later wins). "
            "Defaults are shown for both presets as 'coarse / fine'."
        ),
    )
    _add_input_arguments(m)
    _add_preset_flags(m.add_argument_group("metric (section 2, Table 1)"), METRIC_FLAGS)
    g = m.add_argument_group("sea (coastline from the 0 m isobath)")
    _add_preset_flags(g, SEA_FLAGS)
    g.add_argument("--grid-spacing", dest="grid_spacing", type=float, metavar="KM", default=None,
                   help="spacing of the projected grid D and ∇D are sampled on, km (default: the "
                        "bathymetry's finest node spacing; a fine grid over a large bbox needs a "
                        "coarser one)")
    _add_mesher_arguments(m.add_argument_group("mesher (MMG2D)"))
    _add_report_arguments(m)
    add_domain_arguments(m)
    add_tide_arguments(m)
    _add_parallel_arguments(m.add_argument_group("parallel meshing (tiles on Dask)"))
    _add_output_arguments(m)
    m.set_defaults(handler=cmd_mesh)


def _add_input_arguments(m) -> None:
    """The bathymetry (which files, their variable and sign, where) and the coastline."""
    add_source_arguments(m, "netCDF bathymetry/elevation grid on lon/lat, or on x/y metres of a "
                            "projected CRS named by its grid_mapping (a local survey); repeatable: "
                            "the first sets the domain and each later one wins where it has data "
                            "(default: the bundled ETOPO-5 cut of the NW European shelf)")
    m.add_argument("--variable", metavar="NAME", action="append", default=None,
                   help="the elevation or depth variable of the file (default: found by CF "
                        "standard_name, then by name, among variables whose units are a length); "
                        "once for every --bathymetry, or once per --bathymetry in their order")
    m.add_argument("--positive", choices=("up", "down"), action="append", default=None,
                   help="direction the file's values are positive in; 'down' = depths; refused "
                        "if the variable says otherwise (default: from the variable's "
                        "attributes, else up); once for all, or once per --bathymetry")
    m.add_argument("--coastline", metavar="FILE", default=None,
                   help="land polygons or coastline lines (Shapefile, GeoPackage, GeoJSON, GMT "
                        "multi-segment, in lon/lat) to cut the sea with: the sea is the "
                        "bathymetry's water that the file does not call land; 'gshhg' = the "
                        "bundled GSHHG cut of the NW European shelf")
    m.add_argument("--coast-snap", dest="coast_snap", type=float, metavar="KM", default=None,
                   help="coastline line ends inside the bbox are joined to the nearest other "
                        "end (or the bbox edge) within KM; wider gaps are crossed by the "
                        "bathymetry's 0 m isobath, km (default: one cell of the bathymetry grid)")


def _add_preset_flags(g, flags) -> None:
    """One float flag per row of ``flags`` (as :data:`METRIC_FLAGS`), its default shown for
    every preset."""
    for flag, dest, metavar, what, getter in flags:
        g.add_argument(flag, dest=dest, type=float, metavar=metavar, default=None,
                       help=f"{what} (default: {preset_default(getter)})")


def _add_mesher_arguments(g) -> None:
    """MMG2D's gradation, passes and budget; the coast, the optimiser and the time step."""
    g.add_argument("--hgrad", type=hgrad_type, metavar="G|off", default=argparse.SUPPRESS,
                   help=f"metric gradation, > 1, or 'off' (default: "
                        f"{preset_default(lambda p: p.mesher.hgrad, lambda v: 'off' if v is None else f'{v:g}')})")
    g.add_argument("--along-factor", dest="along_factor", type=float, metavar="F", default=None,
                   help="MMG2D is handed h∥ ÷ F where the metric is anisotropic, ≥ 1, dimensionless "
                        "(it reads the metric at the vertices and makes edges along curving "
                        "isobaths longer than eq. 9 measures; 1 hands it the metric itself; the "
                        f"optimiser and the gauges use the metric as asked) (default: "
                        f"{preset_default(lambda p: p.mesher.along_factor)})")
    g.add_argument("--max-passes", dest="max_passes", type=positive_int, metavar="N",
                   default=None,
                   help=f"remeshing passes at most, 1..20 (default: "
                        f"{preset_default(lambda p: p.mesher.max_passes)})")
    g.add_argument("--max-elements", dest="max_elements", type=positive_int, metavar="N",
                   default=None,
                   help=f"element budget; a larger predicted mesh is refused before meshing "
                        f"(default: {preset_default(lambda p: p.mesher.max_elements, lambda v: f'{v:,}')})")
    g.add_argument("--fixed-coast", dest="move_coast", action="store_false", default=None,
                   help="keep the coast at its first discretisation (required edges) instead of "
                        "letting MMG2D move it within the Hausdorff bound (default: moved)")
    g.add_argument("--no-optimise", dest="optimise", action="store_false", default=None,
                   help="leave MMG2D's mesh as it is, without the edge flips, interior vertex "
                        "moves, splits and collapses where β < 0.6 in the integrated metric and the "
                        "moves for the edge lengths (default: optimised)")
    g.add_argument("--min-dt", dest="min_dt", type=float, metavar="S", default=None,
                   help="a time step the mesh must allow, s: before meshing, the sizes of the "
                        "metric MMG2D is handed are raised to at least S·√(gD)/C (the gauges stay "
                        "against the paper's metric; the report says where and how much) "
                        "(default: none)")
    g.add_argument("--courant", dest="courant", type=float, metavar="C", default=None,
                   help="the Courant number the model runs at, > 0, dimensionless: --min-dt's "
                        "floor and the report's time steps are at C (default: 1)")


def _add_report_arguments(m) -> None:
    """What the report measures beyond the defaults: a time step, more slope regions."""
    m.add_argument("--dt", type=seconds_type, metavar="S", default=None,
                   help="a model time step to check, s: the report and the summary add the share "
                        "of elements whose Courant number √(gD)·Δt / (shortest edge) exceeds 1, "
                        "and where they are (default: only the largest stable Δt is reported)")
    m.add_argument("--region", dest="regions", nargs=5, action="append", default=None,
                   metavar=("NAME", "W", "E", "S", "N"),
                   help="also report the realised anisotropy on the slope (depth 200–2500 m) of "
                        "this lon/lat box, degrees; repeatable (default regions: "
                        + ", ".join(r.name for r in REGIONS) + ")")


def _add_parallel_arguments(g) -> None:
    """Tiles on a local or an existing Dask cluster."""
    g.add_argument("--workers", type=positive_int, metavar="N", default=None,
                   help="worker processes of a local Dask cluster (default: the number of cores); "
                        "1 meshes serially without dask")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="use an existing Dask cluster (e.g. started by dask-jobqueue; its workers "
                        "need meshviz installed) instead of a local one")
    g.add_argument("--tiles", type=positive_int, metavar="K", default=None,
                   help="mesh in K tiles; 1 = never tile (default: tiles of about 100 000 "
                        "predicted elements above 400 000 predicted, else one)")


def _add_output_arguments(m) -> None:
    """The parameter file, where and what to write, and the progress indicator."""
    m.add_argument("--params", metavar="FILE.toml", default=None,
                   help="TOML file with [metric] [domain] [mesher] tables in metres (the layout "
                        "of report.json's 'parameters'); overrides the preset, overridden by flags")
    m.add_argument("--out", metavar="DIR", required=True,
                   help="output directory (created if missing; checked before meshing)")
    m.add_argument("--format", dest="formats", type=format_list, metavar="LIST",
                   default=list(DEFAULT_FORMATS),
                   help=f"comma-separated formats to write, or 'all' ({','.join(ALL_FORMATS)}): "
                        + "; ".join(f"{n} = {_files(n)}" for n in CLI_FORMATS)
                        + " (default: " + ",".join(DEFAULT_FORMATS) + ")")
    m.add_argument("--min-output-depth", dest="min_output_depth", type=float, metavar="M",
                   default=MIN_OUTPUT_DEPTH,
                   help="the model grids (" + ", ".join(_files(n) for n in CLI_FORMATS
                                                        if FORMATS[n].model)
                        + ") write depths shallower than M as M, m: a model without wetting and "
                        "drying needs a positive depth everywhere; 0 writes the depths as they "
                        "are; mesh.nc, mesh.msh and mesh.vtu keep them as they are (default: "
                        f"{MIN_OUTPUT_DEPTH:g})")
    m.add_argument("--quiet", action="store_true",
                   help="no progress indicator on stderr (the summary is still printed)")


def _load_bathymetry(args, bbox=None):
    """The sources of ``--bathymetry`` (the bundled asset by default) over ``--bbox`` (or
    ``bbox``), as a Mosaic."""
    from meshviz.core.errors import ParameterError
    from meshviz.core.inputs import bathymetry
    from meshviz.core.inputs.mosaic import build_mosaic, load_sources

    paths = args.bathymetry or [bathymetry.default_asset_path()]
    if args.blend is not None and len(paths) < 2:
        raise ParameterError("--blend needs two or more --bathymetry files")
    sources = load_sources([Path(p) for p in paths], args.bbox if bbox is None else bbox, args.variable,
                           args.positive)
    return build_mosaic(sources, None if args.blend is None else args.blend * 1e3)


def _paths(args) -> list:
    """The ``--bathymetry`` files, the bundled asset by default."""
    from meshviz.core.inputs import bathymetry

    return [Path(p) for p in (args.bathymetry or [bathymetry.default_asset_path()])]


def _load_coastline(path, bathy, snap_km=None):
    from meshviz.core.inputs.coastline import load_coastline

    return load_coastline(path, bathy.bbox, bathy.base, snap_km=snap_km)


def out_path(text: str) -> Path:
    """``--out`` as a Path; an empty value is refused (``Path("")`` would be the current
    directory, which nobody writing ``--out ''`` meant)."""
    if not str(text).strip():
        raise WriteError("--out is empty: give the directory to write into (--out . for the "
                         "current directory)")
    return Path(text)


def check_out(out: Path) -> bool:
    """Create ``out`` if needed and make sure files can be written in it, before any meshing.

    Returns whether it was created here. Raises WriteError naming ``--out``.
    """
    if out.exists() and not out.is_dir():
        raise WriteError(f"--out {out} exists and is not a directory")
    if out.is_symlink() and not out.exists():
        raise WriteError(f"--out {out} is a symbolic link to {os.readlink(out)}, which does not "
                         "exist: create that directory, or give another --out")
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".meshviz-probe-{os.getpid()}"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        if created:
            _remove_if_empty(out)
        raise WriteError(f"cannot write to --out {out}: "
                         f"{exc.strerror or one_line(exc)}") from None
    return created


def _remove_if_empty(out: Path) -> None:
    try:
        out.rmdir()  # only if still empty
    except OSError:
        pass


def _write_json(path: Path, data: dict) -> None:
    from meshviz.core.io.atomic import atomic_path

    text = json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def cmd_mesh(args: argparse.Namespace, argv: Sequence[str]) -> int:
    with warnings_as_lines():
        return _cmd_mesh(args, argv)


#: What a run imports, loaded before its progress line starts: a Ctrl-C or a broken install
#: meanwhile ends it with one line and nothing shown, and the load time is the reading's.
RUN_MODULES = ("meshviz.core.gauges.report", "meshviz.core.geo.segments",
               "meshviz.core.inputs.bathymetry", "meshviz.core.inputs.paramfile",
               "meshviz.core.io.atomic", "meshviz.core.io.lock", "meshviz.core.io.many",
               "meshviz.core.outputs", "meshviz.core.pipeline")


def _cmd_mesh(args: argparse.Namespace, argv: Sequence[str]) -> int:
    import importlib

    for name in RUN_MODULES:
        importlib.import_module(name)
    from meshviz.core.gauges.report import build_report
    from meshviz.core.geo.segments import segment_table
    from meshviz.core.io.atomic import staged_directory
    from meshviz.core.io.lock import output_lock

    progress = ProgressLine(sys.stderr, enabled=not args.quiet)
    created = False
    stack = contextlib.ExitStack()
    try:
        out = out_path(args.out)
        preset, params = resolve_params(args)
        coastline_path, domain_path = _check_before_loading(args, params)
        created = check_out(out)
        # One run per --out at a time; released (and its file removed) however this ends.
        stack.enter_context(output_lock(out))
        regions = _regions(args.regions)
        tiling = _tiling(args)
        t0 = time.perf_counter()
        progress.show("load")
        inputs = _load_inputs(args, params, coastline_path, domain_path)
        t_load = time.perf_counter() - t0
        progress.show("prepare")
        result = _mesh(args, inputs, params, progress, regions, tiling)
        mesh = result.mesh  # its boundary labelled by the pipeline (core.segments)
        floored = (None if inputs.domain is None
                   else domain_flags.dry_nodes(inputs.read_as_is, mesh.lonlat))
        # MMG2D's C SIGINT handler kills the process: Ctrl-C back to Python, once, for the clean-up
        interrupt_once()
        with staged_directory(out) as stage:
            tw = time.perf_counter()
            files, depths = _write_files(stage, out, result, args, progress)
            t_write = time.perf_counter() - tw
            report = build_report(result, replace(
                _asked(args, argv, preset, inputs), paths={**files, "report": out / REPORT},
                seconds={"load": t_load, "write": t_write, "total": time.perf_counter() - t0},
                segments=segment_table(mesh), model_depths=depths,
                domain_file=None if inputs.domain is None else _domain_record(inputs, floored, params)))
            _write_json(stage / REPORT, report)
        stack.close()
    except BaseException:
        stack.close()  # the lock file first: then an --out created here is empty again
        if created:
            _remove_if_empty(out)
        raise
    finally:
        progress.close()
    print_summary(report, sys.stdout)
    return 0


def _check_before_loading(args, params) -> tuple[Path | None, Path | None]:
    """(coastline file, domain file): the flags checked that loading would refuse late."""
    if params.domain.crs is not None:  # a bad CRS is found before anything is loaded
        from meshviz.core.geo.projection import resolve_crs

        resolve_crs(params.domain.crs, None)
    if args.scheduler:  # an unreachable cluster is an error whatever the job's size
        from meshviz.core.executor import check_scheduler

        check_scheduler(args.scheduler)
    coastline_path = _coastline_path(args.coastline)
    domain_path = domain_flags.check(args, coastline_path)
    meshchecks.check_options(args)
    return coastline_path, domain_path


@dataclass(frozen=True, eq=False)
class _Inputs:
    """What ``meshviz mesh`` read before meshing.

    Attributes
    ----------
    bathy : Mosaic
        The bathymetry meshed (floored inside a ``--domain`` where it has land or no data).
    coastline : Coastline or None
        The ``--coastline`` file's land.
    coastline_path : Path or None
    domain : DomainFile or None
        The ``--domain`` file.
    read_as_is : Bathymetry or None
        With ``--domain``: the bathymetry as read, before the floor.
    grid_nodes_floored : int
        With ``--domain``: the grid nodes whose depth the floor gave.
    """

    bathy: object
    coastline: object = None
    coastline_path: Path | None = None
    domain: object = None
    read_as_is: object = None
    grid_nodes_floored: int = 0


def _load_inputs(args, params, coastline_path, domain_path) -> _Inputs:
    """The bathymetry and the coastline, or the domain file and the bathymetry under it."""
    if domain_path is not None:
        return _load_domain(args, params, domain_path)
    meshchecks.check_sizes(_paths(args), args.bbox, args.variable, params)
    bathy = _load_bathymetry(args)
    coastline = _load_coastline(coastline_path, bathy, args.coast_snap) if coastline_path else None
    return _Inputs(bathy, coastline, coastline_path)


def _load_domain(args, params, domain_path) -> _Inputs:
    """The ``--domain`` file and the one bathymetry under it, floored at ``depth_min`` inside."""
    from meshviz.core.inputs.mosaic import as_mosaic

    if len(args.bathymetry or []) > 1:
        raise ParameterError("--domain takes one --bathymetry: the floor it puts under the "
                             "drawn sea's land is defined for one grid")
    domain = domain_flags.load(args, domain_path, _paths(args)[0])
    meshchecks.check_sizes(_paths(args), args.bbox or domain.bbox, args.variable, params)
    read_as_is = domain_flags.bathymetry_for(domain, args,
                                             lambda bbox: _load_bathymetry(args, bbox).base)
    floored_grid, floored = domain.floored(read_as_is, params.metric.depth_min)
    return _Inputs(as_mosaic(floored_grid), domain=domain, read_as_is=read_as_is,
                   grid_nodes_floored=floored)


def _mesh(args, inputs: _Inputs, params, progress: ProgressLine, regions, tiling):
    """The RunResult of the inputs; a budget refused in a ``--params`` run says the file's
    sizes are metres."""
    from meshviz.core.inputs.paramfile import BARE_METRES
    from meshviz.core.pipeline import prepare

    prepared = prepare(inputs.bathy, params, coastline=inputs.coastline, domain=inputs.domain)
    try:
        return _run(prepared, params, progress, regions, tiling)
    except BudgetError as exc:
        if args.params:
            raise BudgetError(f"{exc}; {BARE_METRES}") from None
        raise


def _write_files(stage: Path, out: Path, result, args, progress: ProgressLine) -> tuple[dict, dict | None]:
    """Every ``--format`` of the run written into ``stage``: ({format: its path in ``out``},
    what ``--min-output-depth`` did); a full disk is said so."""
    from meshviz.core.io.many import write_many
    from meshviz.core.outputs import run_outputs

    mesh = result.mesh
    outputs = run_outputs(result)
    depths = _model_depths(outputs.node_data["depth"], args)
    progress.show("write", vertices=mesh.n_vertices, elements=mesh.n_elements)
    try:
        write_many(stage, outputs, args.formats, min_depth=args.min_output_depth or None,
                   on_tick=lambda s: progress.beat("write", s, vertices=mesh.n_vertices,
                                                   elements=mesh.n_elements))
    except (WriteError, OSError, RuntimeError) as exc:
        full = meshchecks.disk_full(out, exc)  # "NetCDF: HDF error" says no more
        if full is None:
            raise
        raise WriteError(full) from None
    return {name: out / FORMATS[name].filename for name in args.formats}, depths


def _asked(args, argv: Sequence[str], preset: str | None, inputs: _Inputs):
    """The report's context as far as the run was asked for (what it wrote is added after)."""
    from meshviz.core.gauges.report import ReportContext
    from meshviz.core.inputs.bathymetry import is_default_asset

    sources = inputs.bathy.sources
    return ReportContext(
        argv=tuple(argv), preset=preset, requested_bbox=args.bbox, dt=args.dt,
        bundled=len(sources) == 1 and is_default_asset(sources[0].path),
        coastline=None if inputs.coastline_path is None else str(inputs.coastline_path),
        coastline_gaps=None if inputs.coastline is None else inputs.coastline.gaps)


def _model_depths(depth, args) -> dict | None:
    """What --min-output-depth did to the model formats' depths (None when none is written)."""
    import numpy as np

    written = [f for f in args.formats if FORMATS[f].model]
    if not written:
        return None
    m = float(args.min_output_depth)
    raised = np.asarray(depth) < m
    return {"min_output_depth_m": m, "formats": written, "nodes_raised": int(raised.sum()),
            "shallowest_before_m": float(np.min(depth)),
            "nodes_at_zero": int(np.count_nonzero(np.asarray(depth) == 0))}


def _domain_record(inputs: _Inputs, mesh_nodes_floored: int, params) -> dict:
    """The report's ``domain``: the ``--domain`` file's tags and the nodes floored."""
    domain = inputs.domain
    return {"file": domain.source, "tag_field": domain.tag_field,
            "open_tags": sorted(domain.open_tags), "tags": domain.names(),
            "features": domain.features, "islands": len(domain.islands),
            "joined_ends": [{"lon": x, "lat": y, "gap_km": km} for (x, y), km in domain.joins],
            "depth_floor_m": float(params.metric.depth_min),
            "grid_nodes_floored": int(inputs.grid_nodes_floored),
            "mesh_nodes_floored": int(mesh_nodes_floored)}


def _coastline_path(text):
    """The ``--coastline`` file, checked before anything is loaded: a missing file is said to
    be missing (whether pyogrio is installed or not); ``gshhg`` names the bundled cut."""
    if not text:
        return None
    from meshviz.core.inputs.coastline import bundled_coastline_path
    from meshviz.core.inputs.vectorfile import check_vector_path

    here = Path(text)
    # a directory called gshhg (an --out of an earlier run) is not a coastline file
    if text == "gshhg" and not (here.is_file() or (here.is_dir() and any(here.glob("*.shp")))):
        return bundled_coastline_path()
    return check_vector_path(text, "coastline")


def _regions(specs) -> tuple:
    """REGIONS plus the ``--region NAME W E S N`` boxes."""
    from meshviz.core.errors import ParameterError
    from meshviz.core.gauges.anisotropy import Region

    extra = []
    for name, *box in specs or []:
        try:
            bbox = tuple(float(v) for v in box)
        except ValueError:
            raise ParameterError(f"--region {name}: W E S N must be numbers in degrees, "
                                 f"got {' '.join(box)}") from None
        try:
            extra.append(Region(name, bbox))
        except ParameterError as exc:
            raise ParameterError(f"--{exc}") from None  # "region NAME: ..." names the flag
    return (*REGIONS, *extra)


def _tiling(args):
    import logging

    from meshviz.core.meshing.tiling import TilingParams

    # the run's one-line error says a scheduler was lost, not distributed's raw ERROR log line
    logging.getLogger("distributed.client").setLevel(logging.CRITICAL)

    return TilingParams(tiles=args.tiles, workers=args.workers, scheduler=args.scheduler)


def _run(prepared, params, progress: ProgressLine, regions=REGIONS, tiling=None):
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain

    return drain(iter_run(prepared, params, regions=regions, tiling=tiling), progress.progress)
