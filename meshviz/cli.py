"""The ``meshviz`` command: ``meshviz mesh``, ``meshviz info``, ``meshviz gui``.

Sizes are given in **km** on the command line (the core works in metres); depths in metres.
Parameters are resolved in this order, later winning: the preset (Table 1 of Legrand et al.
2007), the ``--params`` TOML file (same nested layout as :meth:`Params.to_dict`, metres), the
flags.

Every error meshviz anticipates (:class:`~meshviz.core.errors.MeshvizError`, :class:`OSError`)
is printed as one line ``meshviz: error: <message>`` on stderr with exit code 1; an interrupt
prints ``meshviz: error: interrupted`` and exits with 130; argparse usage errors exit with 2.
Nothing here imports Qt except inside ``meshviz gui``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Sequence

from meshviz.core.errors import MeshvizError, ParameterError, ReadError, WriteError
from meshviz.core.params import PRESETS, TABLE1

PROG = "meshviz"

#: Output file names inside ``--out``.
OUTPUT_FILES = {"nc": "mesh.nc", "msh": "mesh.msh", "vtu": "mesh.vtu", "report": "report.json"}


# --------------------------------------------------------------------------------------------
# small helpers


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


def _err(message: str) -> None:
    print(f"{PROG}: error: {_one_line(message)}", file=sys.stderr, flush=True)


def _os_message(exc: OSError) -> str:
    what = exc.strerror or _one_line(exc) or type(exc).__name__
    return f"{exc.filename}: {what}" if exc.filename else what


def _km(metres: float) -> str:
    return f"{metres / 1e3:g}"


def _preset_default(getter, fmt=lambda v: f"{v:g}") -> str:
    """'6 coarse / 0.5 fine' — a default shown for every preset."""
    return " / ".join(f"{fmt(getter(p))} {name}" for name, p in PRESETS.items())


def _hgrad(text: str) -> float | None:
    if text.strip().lower() in ("off", "none", "no", "false"):
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 1 or 'off', got {text!r}") from None


def _positive_int(text: str) -> int:
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    return int(value)


def _layers(text: str) -> list[str]:
    return [t.strip() for t in text.split(",") if t.strip()]


def _scale(text: str) -> int | float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    return int(v) if v.is_integer() else v


# --------------------------------------------------------------------------------------------
# parser


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG,
        description="Anisotropic meshes of shelf seas following Legrand et al. (2007).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    # ---- mesh
    c, f = PRESETS["coarse"], PRESETS["fine"]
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
                        f"{_preset_default(lambda p: p.metric.D_star)})")
    g.add_argument("--h-star", dest="h_star", type=float, metavar="KM", default=None,
                   help=f"target size h* at depth D* (eq. 3), km (default: "
                        f"{_preset_default(lambda p: p.metric.h_star / 1e3)})")
    g.add_argument("--s", dest="s", type=float, metavar="S", default=None,
                   help=f"hydrostatic-consistency factor s of eq. 5, > 0, dimensionless "
                        f"(default: {_preset_default(lambda p: p.metric.s)})")
    g.add_argument("--h-min", dest="h_min", type=float, metavar="KM", default=None,
                   help=f"smallest element size h_min of eq. 6, km (default: "
                        f"{_preset_default(lambda p: p.metric.h_min / 1e3)})")
    g.add_argument("--h-max", dest="h_max", type=float, metavar="KM", default=None,
                   help=f"largest element size h_max of eq. 6, km (default: "
                        f"{_preset_default(lambda p: p.metric.h_max / 1e3)})")
    g.add_argument("--depth-min", dest="depth_min", type=float, metavar="M", default=None,
                   help=f"safeguard: depth floor in the length scale of eq. 5, m (default: "
                        f"{_preset_default(lambda p: p.metric.depth_min)})")
    g.add_argument("--max-anisotropy", dest="max_anisotropy", type=float, metavar="R",
                   default=None,
                   help=f"safeguard: largest h_par/h_perp, ≥ 1, dimensionless (default: "
                        f"{_preset_default(lambda p: p.metric.max_anisotropy)})")
    g.add_argument("--smoothing", type=float, metavar="F", default=None,
                   help=f"safeguard: the metric is averaged over a Gaussian of σ = F·h_par, "
                        f"dimensionless, 0 = off (default: "
                        f"{_preset_default(lambda p: p.metric.smoothing)})")
    g = m.add_argument_group("sea (coastline from the 0 m isobath)")
    g.add_argument("--island-area-factor", dest="island_area_factor", type=float, metavar="F",
                   default=None,
                   help=f"islands smaller than F·h_min² are dropped, dimensionless (default: "
                        f"{_preset_default(lambda p: p.domain.island_area_factor)})")
    g.add_argument("--channel-factor", dest="channel_factor", type=float, metavar="F",
                   default=None,
                   help=f"safeguard: sea channels and spikes narrower than F·h_min are removed, "
                        f"dimensionless, 0 = keep all (default: "
                        f"{_preset_default(lambda p: p.domain.channel_factor)})")
    g = m.add_argument_group("mesher (MMG2D)")
    g.add_argument("--hgrad", type=_hgrad, metavar="G|off", default=argparse.SUPPRESS,
                   help=f"metric gradation, > 1, or 'off' (default: "
                        f"{_preset_default(lambda p: p.mesher.hgrad, lambda v: 'off' if v is None else f'{v:g}')})")
    g.add_argument("--max-passes", dest="max_passes", type=_positive_int, metavar="N",
                   default=None,
                   help=f"remeshing passes at most, 1..20 (default: "
                        f"{_preset_default(lambda p: p.mesher.max_passes)})")
    g.add_argument("--max-elements", dest="max_elements", type=_positive_int, metavar="N",
                   default=None,
                   help=f"element budget; a larger predicted mesh is refused before meshing "
                        f"(default: {_preset_default(lambda p: p.mesher.max_elements, lambda v: f'{v:,}')})")
    m.add_argument("--params", metavar="FILE.toml", default=None,
                   help="TOML file with [metric] [domain] [mesher] tables in metres (the layout "
                        "of report.json's 'parameters'); overrides the preset, overridden by flags")
    m.add_argument("--out", metavar="DIR", required=True,
                   help="output directory (created if missing)")
    m.add_argument("--quiet", action="store_true",
                   help="no progress indicator on stderr (the summary is still printed)")
    m.set_defaults(handler=cmd_mesh)

    # ---- info
    i = sub.add_parser("info", help="summarise a bathymetry grid or a mesh file",
                       description="Summarise a bathymetry (netCDF grid) or a mesh written by "
                                   "meshviz (.nc UGRID, .msh, .vtu).")
    i.add_argument("file", metavar="FILE")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(handler=cmd_info)

    # ---- gui
    u = sub.add_parser("gui", help="open the interactive designer (needs meshviz[gui])",
                       description="Open the interactive mesh designer (PySide6; install with "
                                   "pip install 'meshviz[gui]').")
    u.add_argument("--preset", choices=sorted(PRESETS), default="coarse",
                   help="Table 1 column to start from (default: coarse)")
    u.add_argument("--bathymetry", metavar="FILE", default=None,
                   help="netCDF bathymetry (default: the bundled ETOPO-5 cut)")
    u.add_argument("--bbox", nargs=4, type=float, metavar=("W", "E", "S", "N"), default=None,
                   help="region in degrees (default: the whole grid)")
    u.add_argument("--crs", default=None, help="projected CRS (default: UTM of the bbox centre)")
    u.add_argument("--params", metavar="FILE.toml", default=None, help="parameter file (metres)")
    u.add_argument("--layers", type=_layers, metavar="a,b,c", default=None,
                   help="comma-separated layers to show")
    u.add_argument("--camera", metavar="NAME", default=None, help="named camera view")
    u.add_argument("--screenshot", metavar="PNG", default=None,
                   help="render, save a screenshot to PNG and quit")
    u.add_argument("--scale", type=_scale, metavar="N", default=1,
                   help="screenshot scale factor (default: 1)")
    u.set_defaults(handler=cmd_gui)
    return parser


def _version() -> str:
    from meshviz.core.report import meshviz_version

    return meshviz_version()


# --------------------------------------------------------------------------------------------
# parameters


def _read_toml(path: str) -> dict:
    import tomllib

    p = Path(path)
    if not p.is_file():
        raise ReadError(f"parameter file not found: {p}" if not p.exists()
                        else f"parameter path is not a file: {p}")
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{p}: not valid TOML ({_one_line(exc)})") from None
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{p}: not valid TOML ({_one_line(exc)})") from None
    return data


def resolve_params(args: argparse.Namespace):
    """(preset name, Params) from the preset, ``--params`` and the flags (later wins)."""
    from meshviz.core.params import Params

    toml = _read_toml(args.params) if getattr(args, "params", None) else {}
    where = args.params or ""
    preset = getattr(args, "preset", None) or toml.get("preset") or "coarse"
    if preset not in PRESETS:
        raise ParameterError(f"{where}: unknown preset {preset!r} (choose {', '.join(sorted(PRESETS))})")
    merged = PRESETS[preset].to_dict()
    for key, value in toml.items():
        if key == "preset":
            continue
        if key in merged and not isinstance(value, dict):
            raise ParameterError(f"{where}: [{key}] must be a table, got {type(value).__name__}")
        if key not in merged:
            merged[key] = value  # from_dict names it as unknown
            continue
        value = dict(value)
        if "hgrad" in value and isinstance(value["hgrad"], (str, bool)):
            if str(value["hgrad"]).lower() in ("off", "none", "false"):
                value["hgrad"] = None
        merged[key].update(value)

    flags_m = {  # flag dest -> (section, key, factor to metres, shown name, unit)
        "D_star": ("metric", "D_star", 1.0, "--D-star", "m"),
        "h_star": ("metric", "h_star", 1e3, "--h-star", "km"),
        "s": ("metric", "s", 1.0, "--s", ""),
        "h_min": ("metric", "h_min", 1e3, "--h-min", "km"),
        "h_max": ("metric", "h_max", 1e3, "--h-max", "km"),
        "depth_min": ("metric", "depth_min", 1.0, "--depth-min", "m"),
        "max_anisotropy": ("metric", "max_anisotropy", 1.0, "--max-anisotropy", ""),
    }
    for dest, (section, key, factor, flag, unit) in flags_m.items():
        v = getattr(args, dest, None)
        if v is None:
            continue
        if not (math.isfinite(v) and v > 0):
            unit_text = f" {unit}" if unit else ""
            raise ParameterError(f"{flag} must be a positive number{' of' + unit_text if unit else ''}, "
                                 f"got {v:g}")
        merged[section][key] = v * factor
    for dest, section, flag in (("smoothing", "metric", "--smoothing"),
                                ("island_area_factor", "domain", "--island-area-factor"),
                                ("channel_factor", "domain", "--channel-factor")):
        v = getattr(args, dest, None)
        if v is None:
            continue
        if not (math.isfinite(v) and v >= 0):
            raise ParameterError(f"{flag} must be a number ≥ 0, got {v:g}")
        merged[section][dest] = v
    if hasattr(args, "hgrad"):
        merged["mesher"]["hgrad"] = args.hgrad
    for dest, flag in (("max_passes", "--max-passes"), ("max_elements", "--max-elements")):
        v = getattr(args, dest, None)
        if v is None:
            continue
        if v <= 0:
            raise ParameterError(f"{flag} must be a positive integer, got {v}")
        merged["mesher"][dest] = v
    if getattr(args, "crs", None):
        merged["domain"]["crs"] = args.crs
    try:
        params = Params.from_dict(merged)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}" if where else str(exc)) from None
    return preset, params


# --------------------------------------------------------------------------------------------
# progress


class ProgressLine:
    """One progress line on ``stream``: rewritten with ``\\r`` on a TTY, plain lines otherwise."""

    def __init__(self, stream=None, enabled: bool = True):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self._width = 0
        self._open = False
        self.t0 = time.perf_counter()

    def show(self, stage: str, *, step: int | None = None, total: int | None = None,
             vertices: int | None = None, elements: int | None = None) -> None:
        if not self.enabled:
            return
        parts = [f"{PROG}: {stage:<11}"]
        if step is not None and total:
            parts.append(f"pass {step}/{total}")
        if vertices is not None:
            parts.append(f"{vertices:,} vertices")
        if elements is not None:
            parts.append(f"{elements:,} elements")
        parts.append(f"{time.perf_counter() - self.t0:.1f} s")
        text = "  ".join(parts)
        try:
            if self.tty:
                pad = max(self._width - len(text), 0)
                self.stream.write("\r" + text + " " * pad)
                self._width = len(text)
                self._open = True
            else:
                self.stream.write(text + "\n")
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False

    def progress(self, p) -> None:
        """Show a :class:`~meshviz.core.mesher.Progress`."""
        passes = p.stage in ("remesh", "done")
        self.show(p.stage, step=int(p.step) if passes else None, total=p.total if passes else None,
                  vertices=p.vertices, elements=p.elements or None)

    def close(self) -> None:
        if self._open:
            try:
                self.stream.write("\n")
                self.stream.flush()
            except (OSError, ValueError):
                pass
            self._open = False


# --------------------------------------------------------------------------------------------
# meshviz mesh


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
        raise WriteError(f"cannot create output directory {out}: {exc.strerror or _one_line(exc)}") from None
    return created


def _write_json(path: Path, data: dict) -> None:
    text = json.dumps(data, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    try:
        from meshviz.core.io.atomic import atomic_path
    except ImportError:  # pragma: no cover - the io package ships it
        tmp = path.with_name(f".{path.name}.tmp")
        try:
            tmp.write_text(text, encoding="utf-8")
            os.replace(tmp, path)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
        return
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
        t0 = time.perf_counter()
        progress.show("load")
        bathy = _load_bathymetry(args.bathymetry, args.bbox, args.positive)
        t_load = time.perf_counter() - t0
        progress.show("prepare")
        prepared = prepare(bathy, params)

        out = Path(args.out)
        created = _prepare_outdir(out)
        try:
            result = _run(prepared, params, progress)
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


def _run(prepared, params, progress: ProgressLine):
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain

    return drain(iter_run(prepared, params), progress.progress)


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


def _pct(rel: float | None) -> str:
    return "n/a" if rel is None else f"{100 * rel:+.1f} %"


def _num(v: float | None, fmt: str = ".3f") -> str:
    return "n/a" if v is None else format(v, fmt)


def print_summary(report: dict, stream) -> None:
    c = report["counts"]
    g = report["gauges"]
    t1 = report.get("table1") or {}
    rows = t1.get("rows", {})
    inp = report["input"]
    epsg = f"EPSG:{inp['crs_epsg']}" if inp.get("crs_epsg") else "custom CRS"
    lines = [f"{PROG}: mesh of {Path(inp['bathymetry']).name} "
             f"(preset {report.get('preset') or 'custom'}"
             + ("" if t1.get("parameters_match_preset", True) else ", modified")
             + ("" if t1.get("whole_grid", True) else ", sub-region: Table 1 counts not comparable")
             + f"; {inp['crs']}, {epsg})"]

    def vs(key, fmt):
        r = rows.get(key)
        return "" if not r else f"   Table 1: {format(r['paper'], fmt)} ({_pct(r['rel_diff'])})"

    for key in ("vertices", "elements", "edges"):
        lines.append(f"  {key:<10} {c[key]:>12,}{vs(key, ',')}")
    lines.append(f"  {'boundary':<10} {c['boundary_edges']:>12,} edges ({c['boundary_edges_coast']:,} coast, "
                 f"{c['boundary_edges_open']:,} open); islands {c['islands_kept']} kept, "
                 f"{c['islands_dropped']} dropped; {c['water_bodies_dropped']} water bodies dropped")
    for key, sym in (("beta", "β"), ("gamma", "γ")):
        r = rows.get(key)
        paper = f"   Table 1: {r['paper']:.2f} ({_pct(r['rel_diff'])})" if r else ""
        lines.append(f"  {sym + ' (' + key + ')':<10} mesher {_num(g['mesher'][key]['mean'])}  "
                     f"raw {_num(g['raw'][key]['mean'])}{paper}")
    lines.append(f"  {'predicted':<10} {c['predicted_elements']:>12,} elements (density integral); "
                 f"uniform {c['uniform_grid_h_km']:g} km grid: {c['uniform_grid_squares']:,} squares")
    lines.append(f"  {'sea area':<10} {c['sea_area_km2']:>12,.0f} km²")
    b = report["boundary"]
    lines.append(f"  {'coastline':<10} max deviation {_num(b['max_deviation'])} × h "
                 f"(bound {b['hausdorff']:g})")
    lines.append(f"  {'passes':<10} {len(report['passes']):>12}   time {report['timings'].get('total', 0):.1f} s")
    lines.append(f"  {'files':<10} " + ", ".join(report["files"].values()))
    try:
        stream.write("\n".join(lines) + "\n")
        stream.flush()
    except BrokenPipeError:  # pragma: no cover - e.g. `meshviz mesh … | head -1`
        pass


# --------------------------------------------------------------------------------------------
# meshviz info


def _is_ugrid(path: Path) -> bool:
    try:
        import netCDF4

        with netCDF4.Dataset(path) as ds:
            return any(getattr(v, "cf_role", None) == "mesh_topology" for v in ds.variables.values())
    except (OSError, RuntimeError, ValueError):
        return False


def cmd_info(args: argparse.Namespace, argv: Sequence[str]) -> int:
    path = Path(args.file)
    if not path.exists():
        raise ReadError(f"cannot read {path}: no such file")
    if not path.is_file():
        raise ReadError(f"cannot read {path}: not a regular file")
    suffix = path.suffix.lower()
    if suffix in (".msh", ".vtu") or (suffix == ".nc" and _is_ugrid(path)):
        from meshviz.core.io import read_mesh

        kind, info = "mesh", read_mesh(path)
    else:
        from meshviz.core.bathymetry import describe, load

        kind, info = "bathymetry", describe(load(path))
    from meshviz.core.report import plain

    info = plain({"kind": kind, **info})
    if args.json:
        print(json.dumps(info, indent=2, ensure_ascii=False))
        return 0
    for key, value in info.items():
        if isinstance(value, dict):
            if not value:
                continue
            print(f"{key}:")
            for k, v in value.items():
                text = v if isinstance(v, str) else json.dumps(v, ensure_ascii=False)
                print(f"  {k}: {text if len(text) <= 100 else text[:97] + '...'}")
        elif isinstance(value, list) and value and all(isinstance(v, (int, float)) or v is None
                                                       for v in value):
            print(f"{key}: " + ", ".join("nan" if v is None else f"{v:g}" for v in value))
        elif isinstance(value, list):
            print(f"{key}: " + (", ".join(map(str, value)) or "-"))
        elif isinstance(value, float):
            print(f"{key}: {value:g}")
        else:
            print(f"{key}: {'n/a' if value is None else value}")
    return 0


# --------------------------------------------------------------------------------------------
# meshviz gui


def _has_display() -> bool:
    if sys.platform in ("win32", "darwin"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def cmd_gui(args: argparse.Namespace, argv: Sequence[str]) -> int:
    if not os.environ.get("QT_QPA_PLATFORM") and not _has_display():
        # Qt would abort the whole process (core dump) when no display is reachable. A headless
        # --screenshot runs itself under a private virtual X server instead (Xvfb: the VTK view
        # needs a real GL context, which QT_QPA_PLATFORM=offscreen does not give).
        xvfb = shutil.which("xvfb-run")
        if args.screenshot and xvfb and not os.environ.get("MESHVIZ_UNDER_XVFB"):
            env = dict(os.environ, MESHVIZ_UNDER_XVFB="1")
            cmd = [xvfb, "-a", "-s", "-screen 0 1920x1200x24", sys.executable, "-m", "meshviz", *argv]
            return subprocess.run(cmd, env=env).returncode
        raise MeshvizError("no display available for the GUI (DISPLAY / WAYLAND_DISPLAY unset); "
                           + ("install xvfb for headless --screenshot" if args.screenshot
                              else "run it on a desktop, or under xvfb-run with --screenshot"))
    try:
        from meshviz.ui.app import launch
    except ImportError as exc:
        _err(f"the GUI is not installed ({_one_line(exc)}); install it with: pip install 'meshviz[gui]'")
        return 1
    return int(launch(
        preset=args.preset, bathymetry=args.bathymetry, bbox=args.bbox, params_file=args.params,
        layers=args.layers, camera=args.camera, screenshot=args.screenshot, scale=args.scale,
        crs=args.crs,
    ) or 0)


# --------------------------------------------------------------------------------------------
# entry point


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``meshviz`` command line; returns the exit code (0, 1 error, 2 usage, 130 interrupt)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version (0) and usage errors (2)
        return int(exc.code or 0) if not isinstance(exc.code, str) else 2
    try:
        return args.handler(args, argv)
    except KeyboardInterrupt:
        _err("interrupted")
        return 130
    except MeshvizError as exc:
        _err(str(exc) or type(exc).__name__)
        return 1
    except OSError as exc:
        _err(_os_message(exc))
        return 1


__all__ = ["main", "build_parser", "resolve_params", "print_summary", "ProgressLine", "TABLE1"]
