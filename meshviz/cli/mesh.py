"""``meshviz mesh``: design a mesh and write mesh.nc, mesh.msh, mesh.vtu and report.json."""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import WriteError, one_line
from meshviz.core.params import PRESETS
from .common import ProgressLine, hgrad_type, positive_int, preset_default
from .params import resolve_params
from .summary import print_summary

#: Output file names inside ``--out``.
OUTPUT_FILES = {"nc": "mesh.nc", "msh": "mesh.msh", "vtu": "mesh.vtu", "report": "report.json"}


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
    m.add_argument("--bathymetry", metavar="FILE", default=None,
                   help="netCDF bathymetry/elevation grid on lon/lat (default: the bundled "
                        "ETOPO-5 cut of the NW European shelf)")
    m.add_argument("--bbox", nargs=4, type=float, metavar=("W", "E", "S", "N"), default=None,
                   help="region in degrees: west east south north (default: the whole grid)")
    m.add_argument("--crs", default=None,
                   help="projected CRS in metres, e.g. EPSG:32630 (default: UTM zone of the "
                        "bbox centre)")
    m.add_argument("--positive", choices=("up", "down"), default=None,
                   help="direction the file's values are positive in; 'down' = depths "
                        "(default: from the variable's attributes, else up)")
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
    g.add_argument("--smoothing", type=float, metavar="F", default=None,
                   help=f"safeguard: the metric is averaged over a Gaussian of σ = F·h_par, "
                        f"dimensionless, 0 = off (default: "
                        f"{preset_default(lambda p: p.metric.smoothing)})")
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
    g = m.add_argument_group("parallel meshing (tiles on Dask)")
    g.add_argument("--workers", type=positive_int, metavar="N", default=None,
                   help="worker processes of a local Dask cluster (default: the number of cores); "
                        "1 meshes serially without dask")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT", default=None,
                   help="use an existing Dask cluster (e.g. started by dask-jobqueue) instead of "
                        "a local one")
    g.add_argument("--tiles", type=positive_int, metavar="K", default=None,
                   help="mesh in K tiles; 1 = never tile (default: tiles of about 100 000 "
                        "predicted elements above 400 000 predicted, else one)")
    m.add_argument("--params", metavar="FILE.toml", default=None,
                   help="TOML file with [metric] [domain] [mesher] tables in metres (the layout "
                        "of report.json's 'parameters'); overrides the preset, overridden by flags")
    m.add_argument("--out", metavar="DIR", required=True,
                   help="output directory (created if missing)")
    m.add_argument("--quiet", action="store_true",
                   help="no progress indicator on stderr (the summary is still printed)")
    m.set_defaults(handler=cmd_mesh)


def _load_bathymetry(path, bbox, positive=None):
    from meshviz.core import bathymetry

    src = Path(path) if path else bathymetry.default_asset_path()
    return bathymetry.load(src, bbox, positive=positive)


def _prepare_outdir(out: Path) -> bool:
    """Create ``out`` if needed; returns whether it was created here."""
    if out.exists() and not out.is_dir():
        raise WriteError(f"output path {out} exists and is not a directory")
    created = not out.exists()
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WriteError(f"cannot create output directory {out}: {exc.strerror or one_line(exc)}") from None
    return created


def _write_json(path: Path, data: dict) -> None:
    from meshviz.core.io.atomic import atomic_path

    text = json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def mesh_data(result) -> tuple[dict, dict, dict]:
    """(node_data, face_data, attrs) written with the mesh."""
    from meshviz.core.report import meshviz_version, plain

    mesh = result.mesh
    sample = result.metric.at(mesh.points)
    node_data = {
        "metric": result.metric.tensor_at(mesh.points),
        "depth": sample.depth,
        "h_par": sample.h_par,
        "h_perp": sample.h_perp,
    }
    face_data = {"beta": result.quality.beta}
    attrs = {
        "global": {
            "title": "meshviz anisotropic mesh (Legrand et al. 2007)",
            "source": f"meshviz {meshviz_version()}",
            "bathymetry": str(result.prepared.bathymetry.source),
            "parameters": json.dumps(plain(result.params.to_dict())),
        },
        "depth": {"long_name": "water depth D at the vertex", "units": "m"},
        "h_par": {"long_name": "target size along the isobaths h_par (eq. 6)", "units": "m"},
        "h_perp": {"long_name": "target size across the isobaths h_perp (eq. 7)", "units": "m"},
    }
    return node_data, face_data, attrs


def cmd_mesh(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from meshviz.core.io import write_mesh
    from meshviz.core.pipeline import prepare
    from meshviz.core.report import build_report

    progress = ProgressLine(sys.stderr, enabled=not args.quiet)
    try:
        preset, params = resolve_params(args)
        tiling = _tiling(args)
        t0 = time.perf_counter()
        progress.show("load")
        bathy = _load_bathymetry(args.bathymetry, args.bbox, args.positive)
        t_load = time.perf_counter() - t0
        progress.show("prepare")
        prepared = prepare(bathy, params)

        out = Path(args.out)
        created = _prepare_outdir(out)
        try:
            result = _run(prepared, params, progress, tiling)
            tmpdir = Path(tempfile.mkdtemp(prefix=".meshviz-", dir=out))
            try:
                progress.show("write", vertices=result.mesh.n_vertices,
                              elements=result.mesh.n_elements)
                tw = time.perf_counter()
                node_data, face_data, attrs = mesh_data(result)
                for kind in ("nc", "msh", "vtu"):
                    write_mesh(tmpdir / OUTPUT_FILES[kind], result.mesh, node_data=node_data,
                               face_data=face_data, attrs=attrs)
                t_write = time.perf_counter() - tw
                finals = {kind: out / name for kind, name in OUTPUT_FILES.items()}
                report = build_report(
                    result, list(argv), finals, preset=preset, requested_bbox=args.bbox,
                    seconds={"load": t_load, "write": t_write,
                             "total": time.perf_counter() - t0},
                )
                _write_json(tmpdir / OUTPUT_FILES["report"], report)
                _move_all(tmpdir, out)
            finally:
                shutil.rmtree(tmpdir, ignore_errors=True)
        except BaseException:
            if created:
                try:
                    out.rmdir()  # only if still empty
                except OSError:
                    pass
            raise
    finally:
        progress.close()
    print_summary(report, sys.stdout)
    return 0


def _tiling(args):
    from meshviz.core.tiling import TilingParams

    return TilingParams(tiles=args.tiles, workers=args.workers, scheduler=args.scheduler)


def _run(prepared, params, progress: ProgressLine, tiling=None):
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain

    return drain(iter_run(prepared, params, tiling=tiling), progress.progress)


def _move_all(tmpdir: Path, out: Path) -> None:
    """Rename every output from ``tmpdir`` into ``out``; undo the renames done if one fails."""
    moved = []
    try:
        for name in OUTPUT_FILES.values():
            os.replace(tmpdir / name, out / name)
            moved.append(out / name)
    except BaseException:
        for p in moved:
            try:
                p.unlink()
            except OSError:
                pass
        raise

