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
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import BudgetError, ParameterError, WriteError, one_line
from meshviz.core.geo.regions import REGIONS
from meshviz.core.io import FORMATS
from meshviz.core.outputs import MIN_OUTPUT_DEPTH
from meshviz.core.params import PRESETS

from . import domainflags as domain_flags
from . import meshchecks
from .common import (
    ProgressLine,
    hgrad_type,
    interrupt_once,
    km_type,
    list_type,
    positive_int,
    preset_default,
    seconds_type,
    warnings_as_lines,
)
from .domainflags import add_arguments as add_domain_arguments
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


def add_parser(sub) -> None:
    m = sub.add_parser(
        "mesh", help="design a mesh and write mesh.nc, mesh.msh, mesh.vtu and report.json",
        description=(
            "Design an anisotropic mesh of the sea in a bathymetry grid. Sizes are in km, depths "
            "in m. Parameters come from the preset, then --params, then the flags (later wins). "
            "Defaults are shown for both presets as 'coarse / fine'."
        ),
    )
    m.add_argument("--preset", choices=sorted(PRESETS), default=None,
                   help="Table 1 column to start from (default: the 'preset' key of --params, "
                        "else coarse)")
    m.add_argument("--bathymetry", metavar="FILE", action="append", default=None,
                   help="netCDF bathymetry/elevation grid on lon/lat, or on x/y metres of a "
                        "projected CRS named by its grid_mapping (a local survey); repeatable: "
                        "the first sets the domain and each later one wins where it has data "
                        "(default: the bundled ETOPO-5 cut of the NW European shelf)")
    m.add_argument("--blend", type=km_type, metavar="KM", default=None,
                   help="width of the band over which a later --bathymetry fades in from its "
                        "edge, km; 0 = a hard switch (default: 3 cells of the coarser grid)")
    m.add_argument("--bbox", nargs=4, type=float, metavar=("W", "E", "S", "N"), default=None,
                   help="region in degrees: west east south north (default: the whole grid)")
    m.add_argument("--crs", default=None,
                   help="projected CRS in metres, e.g. EPSG:32630 (default: UTM zone of the "
                        "bbox centre)")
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
    g = m.add_argument_group("metric (section 2, Table 1)")
    g.add_argument("--D-star", dest="D_star", type=float, metavar="M", default=None,
                   help=f"reference depth D* of eq. 3, m (default: "
                        f"{preset_default(lambda p: p.metric.D_star)})")
    g.add_argument("--h-star", dest="h_star", type=float, metavar="KM", default=None,
                   help=f"target size h* at depth D* (eq. 3), km (default: "
                        f"{preset_default(lambda p: p.metric.h_star / 1e3)})")
    g.add_argument("--s", dest="s", type=float, metavar="S", default=None,
                   help=f"hydrostatic-consistency factor s of eq. 5, > 0, dimensionless "
                        f"(default: {preset_default(lambda p: p.metric.s)})")
    g.add_argument("--h-min", dest="h_min", type=float, metavar="KM", default=None,
                   help=f"smallest element size h_min of eq. 6, km (default: "
                        f"{preset_default(lambda p: p.metric.h_min / 1e3)})")
    g.add_argument("--h-max", dest="h_max", type=float, metavar="KM", default=None,
                   help=f"largest element size h_max of eq. 6, km (default: "
                        f"{preset_default(lambda p: p.metric.h_max / 1e3)})")
    g.add_argument("--depth-min", dest="depth_min", type=float, metavar="M", default=None,
                   help=f"safeguard: depth floor in the length scale of eq. 5, m (default: "
                        f"{preset_default(lambda p: p.metric.depth_min)})")
    g.add_argument("--max-anisotropy", dest="max_anisotropy", type=float, metavar="R",
                   default=None,
                   help=f"safeguard: largest h_par/h_perp, ≥ 1, dimensionless (default: "
                        f"{preset_default(lambda p: p.metric.max_anisotropy)})")
    g = m.add_argument_group("sea (coastline from the 0 m isobath)")
    g.add_argument("--island-area-factor", dest="island_area_factor", type=float, metavar="F",
                   default=None,
                   help=f"islands smaller than F·h_min² are dropped, dimensionless (default: "
                        f"{preset_default(lambda p: p.domain.island_area_factor)})")
    g.add_argument("--channel-factor", dest="channel_factor", type=float, metavar="F",
                   default=None,
                   help=f"safeguard: sea channels and spikes narrower than F·h_min are removed, "
                        f"dimensionless, 0 = keep all (default: "
                        f"{preset_default(lambda p: p.domain.channel_factor)})")
    g.add_argument("--grid-spacing", dest="grid_spacing", type=float, metavar="KM", default=None,
                   help="spacing of the projected grid D and ∇D are sampled on, km (default: the "
                        "bathymetry's finest node spacing; a fine grid over a large bbox needs a "
                        "coarser one)")
    g = m.add_argument_group("mesher (MMG2D)")
    g.add_argument("--hgrad", type=hgrad_type, metavar="G|off", default=argparse.SUPPRESS,
                   help=f"metric gradation, > 1, or 'off' (default: "
                        f"{preset_default(lambda p: p.mesher.hgrad, lambda v: 'off' if v is None else f'{v:g}')})")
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
                   help="leave MMG2D's mesh as it is, without the edge flips and interior vertex "
                        "moves where β < 0.6 in the integrated metric (default: optimised)")
    g.add_argument("--min-dt", dest="min_dt", type=float, metavar="S", default=None,
                   help="a time step the mesh must allow, s: before meshing, the sizes of the "
                        "metric MMG2D is handed are raised to at least S·√(gD)/C (the gauges stay "
                        "against the paper's metric; the report says where and how much) "
                        "(default: none)")
    g.add_argument("--courant", dest="courant", type=float, metavar="C", default=None,
                   help="the Courant number the model runs at, > 0, dimensionless: --min-dt's "
                        "floor and the report's time steps are at C (default: 1)")
    m.add_argument("--dt", type=seconds_type, metavar="S", default=None,
                   help="a model time step to check, s: the report and the summary add the share "
                        "of elements whose Courant number √(gD)·Δt / (shortest edge) exceeds 1, "
                        "and where they are (default: only the largest stable Δt is reported)")
    m.add_argument("--region", dest="regions", nargs=5, action="append", default=None,
                   metavar=("NAME", "W", "E", "S", "N"),
                   help="also report the realised anisotropy on the slope (depth 200–2500 m) of "
                        "this lon/lat box, degrees; repeatable (default regions: "
                        + ", ".join(r.name for r in REGIONS) + ")")
    add_domain_arguments(m)
    add_tide_arguments(m)
    g = m.add_argument_group("parallel meshing (tiles on Dask)")
    g.add_argument("--workers", type=positive_int, metavar="N", default=None,
                   help="worker processes of a local Dask cluster (default: the number of cores); "
                        "1 meshes serially without dask")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="use an existing Dask cluster (e.g. started by dask-jobqueue; its workers "
                        "need meshviz installed) instead of a local one")
    g.add_argument("--tiles", type=positive_int, metavar="K", default=None,
                   help="mesh in K tiles; 1 = never tile (default: tiles of about 100 000 "
                        "predicted elements above 400 000 predicted, else one)")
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
    m.set_defaults(handler=cmd_mesh)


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


def _cmd_mesh(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from meshviz.core.gauges.report import build_report
    from meshviz.core.geo.segments import segment_table
    from meshviz.core.inputs.bathymetry import is_default_asset
    from meshviz.core.inputs.paramfile import BARE_METRES
    from meshviz.core.io.atomic import staged_directory
    from meshviz.core.io.lock import output_lock
    from meshviz.core.io.many import write_many
    from meshviz.core.outputs import run_outputs
    from meshviz.core.pipeline import prepare

    progress = ProgressLine(sys.stderr, enabled=not args.quiet)
    created = False
    stack = contextlib.ExitStack()
    try:
        out = out_path(args.out)
        preset, params = resolve_params(args)
        if params.domain.crs is not None:  # a bad CRS is found before anything is loaded
            from meshviz.core.geo.projection import resolve_crs

            resolve_crs(params.domain.crs, None)
        if args.scheduler:  # an unreachable cluster is an error whatever the job's size
            from meshviz.core.executor import check_scheduler

            check_scheduler(args.scheduler)
        coastline_path = _coastline_path(args.coastline)
        domain_path = domain_flags.check(args, coastline_path)
        meshchecks.check_options(args)
        created = check_out(out)
        # One run per --out at a time; released (and its file removed) however this ends.
        stack.enter_context(output_lock(out))
        regions = _regions(args.regions)
        tiling = _tiling(args)
        t0 = time.perf_counter()
        progress.show("load")
        domain = floor = None
        if domain_path is not None:
            from meshviz.core.inputs.mosaic import as_mosaic

            if len(args.bathymetry or []) > 1:
                raise ParameterError("--domain takes one --bathymetry: the floor it puts under the "
                                     "drawn sea's land is defined for one grid")
            domain = domain_flags.load(args, domain_path, _paths(args)[0])
            meshchecks.check_sizes(_paths(args), args.bbox or domain.bbox, args.variable, params)
            read_as_is = domain_flags.bathymetry_for(domain, args,
                                                     lambda bbox: _load_bathymetry(args, bbox).base)
            floored_grid, floored = domain.floored(read_as_is, params.metric.depth_min)
            bathy = as_mosaic(floored_grid)
            floor = {"grid_nodes": floored}
        else:
            meshchecks.check_sizes(_paths(args), args.bbox, args.variable, params)
            bathy = _load_bathymetry(args)
        coastline = (_load_coastline(coastline_path, bathy, args.coast_snap)
                     if coastline_path else None)
        t_load = time.perf_counter() - t0
        progress.show("prepare")
        prepared = prepare(bathy, params, coastline=coastline, domain=domain)
        try:
            result = _run(prepared, params, progress, regions, tiling)
        except BudgetError as exc:
            if args.params:
                raise BudgetError(f"{exc}; {BARE_METRES}") from None
            raise
        mesh = result.mesh  # its boundary labelled by the pipeline (core.segments)
        if floor is not None:
            floor["mesh_nodes"] = domain_flags.dry_nodes(read_as_is, mesh.lonlat)
        # MMG2D installs its own C signal handlers (SIGINT kills the process without any
        # clean-up); give Ctrl-C back to Python before writing, so it unwinds and cleans up,
        # and only once, so that a second Ctrl-C cannot cut that clean-up short.
        interrupt_once()
        with staged_directory(out) as stage:
            tw = time.perf_counter()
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
            files = {name: out / FORMATS[name].filename for name in args.formats}
            t_write = time.perf_counter() - tw
            report = build_report(
                result, list(argv), {**files, "report": out / REPORT}, preset=preset,
                requested_bbox=args.bbox,
                bundled=len(bathy.sources) == 1 and is_default_asset(bathy.sources[0].path),
                coastline=None if coastline_path is None else str(coastline_path), dt=args.dt,
                seconds={"load": t_load, "write": t_write, "total": time.perf_counter() - t0},
                segments=segment_table(mesh), model_depths=depths,
                domain_file=None if domain is None else _domain_record(domain, floor, params),
                coastline_gaps=None if coastline is None else coastline.gaps,
            )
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


def _domain_record(domain, floor: dict, params) -> dict:
    return {"file": domain.source, "tag_field": domain.tag_field,
            "open_tags": sorted(domain.open_tags), "tags": domain.names(),
            "features": domain.features, "islands": len(domain.islands),
            "joined_ends": [{"lon": x, "lat": y, "gap_km": km} for (x, y), km in domain.joins],
            "depth_floor_m": float(params.metric.depth_min),
            "grid_nodes_floored": int(floor["grid_nodes"]),
            "mesh_nodes_floored": int(floor["mesh_nodes"])}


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

    # distributed logs a lost scheduler as a raw "distributed.client - ERROR" line; the run's
    # own one-line error says it (meshviz.core.executor)
    logging.getLogger("distributed.client").setLevel(logging.CRITICAL)

    return TilingParams(tiles=args.tiles, workers=args.workers, scheduler=args.scheduler)


def _run(prepared, params, progress: ProgressLine, regions=REGIONS, tiling=None):
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain

    return drain(iter_run(prepared, params, regions=regions, tiling=tiling), progress.progress)
