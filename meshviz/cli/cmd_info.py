"""``meshviz info``: summarise a bathymetry grid, a mesh file or a run's report.json.

Every format meshviz writes is read (every file of :data:`meshviz.core.io.FORMATS`:
mesh.nc, mesh.msh, mesh.vtu, fort.14, hgrid.gr3, hgrid.ll, mesh.2dm, mesh_net.nc, mesh.mesh,
mesh.slf, mesh.cli, mesh_grd.dat, mesh_dep.dat, mesh_obc.dat; and report.json), and netCDF
bathymetry grids whatever their suffix (.nc, .cdf, .grd, .nc4: found by their first bytes);
anything else is "unsupported format". Only what is printed is read (for a mesh: the counts
from the file's dimensions or section headers, the coordinates for the extents, the boundary
tags). Every bbox is printed in one order,
W E S N, with its unit.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import ReadError

from .streams import write_out

#: First bytes of netCDF-3 (classic, 64-bit offset, CDF-5) and netCDF-4 (HDF5) files.
_NETCDF_MAGIC = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def add_parser(sub) -> None:
    i = sub.add_parser("info", help="summarise a bathymetry grid, a mesh file or a report.json",
                       description="Summarise a bathymetry (netCDF grid), a file written by "
                                   "meshviz mesh (" + ", ".join(
                                       f.filename for f in _formats().values() if f.readable
                                       and f.name != "msh-bin") + ") or a run's report.json.")
    i.add_argument("file", metavar="FILE")
    i.add_argument("--variable", metavar="NAME", default=None,
                   help="for a bathymetry: the elevation or depth variable to summarise "
                        "(default: found as meshviz mesh finds it)")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(handler=cmd_info)


def _formats():
    from meshviz.core.io import FORMATS

    return FORMATS


def _is_ugrid(path: Path) -> bool:
    try:
        import netCDF4

        with netCDF4.Dataset(path) as ds:
            return any(getattr(v, "cf_role", None) == "mesh_topology" for v in ds.variables.values())
    except (OSError, RuntimeError, ValueError):
        return False


def _is_netcdf(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            head = fh.read(8)
    except OSError:
        return False
    return head.startswith(_NETCDF_MAGIC)


def kind_of(path: Path) -> str:
    """"mesh", "report", "bathymetry"; ReadError "unsupported format" for anything else."""
    from meshviz.core.io import FORMATS, format_for_path

    f = format_for_path(path)
    if path.suffix.lower() == ".json":
        return "report"
    if f is not None and f.readable and (f.name != "nc" or _is_ugrid(path)):
        return "mesh"
    if _is_netcdf(path):
        return "mesh" if _is_ugrid(path) else "bathymetry"
    suffixes = ", ".join(s for f in FORMATS.values() if f.readable for s in f.suffixes)
    raise ReadError(f"cannot read {path}: unsupported format (meshviz info reads netCDF "
                    f"bathymetry grids, meshes ({suffixes}) and report.json)")


def cmd_info(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from .common import warnings_as_lines

    with warnings_as_lines():  # a grid's warnings as "meshviz: warning:" lines
        return _cmd_info(args, argv)


def _cmd_info(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from meshviz.core.gauges.report import plain

    path = Path(args.file)
    if not path.exists():
        raise ReadError(f"cannot read {path}: no such file")
    if not path.is_file():
        raise ReadError(f"cannot read {path}: not a regular file")
    kind = kind_of(path)
    if kind == "mesh":
        from meshviz.core.io import read_mesh

        info = plain({"kind": "mesh", **read_mesh(path)})
        if info.get("format") == "nc":
            info.setdefault("depth_range", check_faces(path))
        angles = _ugrid_angles(path) if _is_ugrid(path) else None
        if angles is not None:
            info["orthogonality"] = plain(angles)
        lines = _mesh_lines(info) + _angle_lines(info.get("orthogonality"))
    elif kind == "report":
        info = plain({"kind": "report", **_read_report(path)})
        lines = _report_lines(info)
    else:
        from meshviz.core.inputs.bathymetry import describe, load

        info = plain({"kind": "bathymetry", **describe(load(path, variable=args.variable))})
        lines = _bathymetry_lines(info)
    text = json.dumps(info, indent=2, ensure_ascii=False) if args.json else "\n".join(lines)
    why = write_out(text + "\n")
    if why:
        from meshviz.core.errors import WriteError

        raise WriteError(f"cannot print the summary of {path}: stdout: {why}")
    if why == "":
        raise BrokenPipeError  # the reader went away: 141, as for any pipe
    return 0


def check_faces(path: Path):
    """ReadError unless every face of a UGRID mesh indexes an existing vertex (its
    ``start_index`` and ``_FillValue`` honoured): a file whose faces point past its nodes is
    corrupt, and a summary of its counts would mislead. Returns the range of its node depth
    ``mesh_node_depth`` (m, positive down), or None when it has none."""
    import netCDF4
    import numpy as np

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        topo = next(v for v in ds.variables.values()
                    if getattr(v, "cf_role", None) == "mesh_topology")
        faces = ds.variables[str(topo.face_node_connectivity).split()[0]]
        x = ds.variables[str(topo.node_coordinates).split()[0]]
        n, start = int(x.shape[0]), int(getattr(faces, "start_index", 0))
        f = np.asarray(faces[:], dtype=np.int64)
        fill = getattr(faces, "_FillValue", None)
        d = ds.variables.get(f"{topo.name}_node_depth")
        depth = None if d is None or d.shape != (n,) else np.asarray(d[:], float)
    real = f if fill is None else np.where(f == int(fill), start, f)
    bad = ((real < start) | (real >= start + n)).any(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ReadError(f"{path}: {int(bad.sum()):,} of {len(f):,} faces index vertices that do "
                        f"not exist (face {k + start} has {', '.join(str(v) for v in f[k])}; the "
                        f"file has {n:,} nodes numbered from {start}): the file is corrupt, "
                        "write it again")
    if depth is None or not np.isfinite(depth).any():
        return None
    return [float(np.nanmin(depth)), float(np.nanmax(depth))]


def _read_report(path: Path) -> dict:
    """A report.json of ``meshviz mesh``, or ReadError."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ReadError(f"cannot read {path}: not a JSON file ({exc})") from None
    if not isinstance(data, dict) or "report_version" not in data or "counts" not in data:
        raise ReadError(f"cannot read {path}: unsupported format (a JSON file, but not the "
                        "report.json of meshviz mesh)")
    return {"path": str(path), "report": data}


def _report_lines(s: dict) -> list[str]:
    r = s["report"]
    c, g, inp = r["counts"], r["gauges"]["paper"], r["input"]
    lines = [
        "kind: report",
        f"file: {s['path']} (report version {r['report_version']}, meshviz "
        f"{r['versions'].get('meshviz')})",
        f"command: {(r.get('command') or {}).get('line', 'n/a')}",
        f"bathymetry: {inp['bathymetry']}" + (f"; coastline: {inp['coastline']}"
                                              if inp.get("coastline") else ""),
        f"crs: {inp['crs']}",
        f"vertices: {c['vertices']:,}; elements: {c['elements']:,}; edges: {c['edges']:,}",
        f"boundary edges: {c['boundary_edges']:,} ({c['boundary_edges_coast']:,} coast, "
        f"{c['boundary_edges_open']:,} open)",
        f"β mean {g['beta']['mean']:.3f}, γ mean {g['gamma']['mean']:.3f} (against the "
        "paper's metric)",
    ]
    for o in r.get("open_segments") or []:
        lines.append(f"open segment {o['name']}: {o['nodes']:,} nodes, {o['length_km']:,.1f} km"
                     + (f", {o['strings']} strings" if o["strings"] > 1 else ""))
    if r.get("model_depths"):
        md = r["model_depths"]
        lines.append(f"model depths: {md['nodes_raised']:,} nodes raised to "
                     f"{md['min_output_depth_m']:g} m")
    lines.extend(_angle_lines(r.get("orthogonality")))
    lines.append("files: " + ", ".join(r.get("files", {}).values()))
    return lines


def _ugrid_angles(path: Path) -> dict | None:
    """D-Flow FM's orthogonality and the obtuse triangles of a UGRID file, from its node x/y
    and face nodes (:mod:`meshviz.core.gauges.orthogonality`); None if it has no triangles."""
    import netCDF4
    import numpy as np

    from meshviz.core.gauges.orthogonality import summary

    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        topo = next((v for v in ds.variables.values() if getattr(v, "cf_role", "") == "mesh_topology"), None)
        if topo is None or not hasattr(topo, "face_node_connectivity"):
            return None
        faces = ds.variables[topo.face_node_connectivity]
        tri = np.asarray(faces[:], np.int64) - int(getattr(faces, "start_index", 0))
        x, y = (np.asarray(ds.variables[n][:], float) for n in topo.node_coordinates.split()[:2])
    if tri.ndim != 2 or tri.shape[1] != 3:
        return None
    return summary(np.column_stack([x, y]), tri)


def _angle_lines(o: dict | None) -> list[str]:
    """The orthogonality and obtuse-triangle line (a report's block or a mesh file's)."""
    if not o:
        return []
    return [f"orthogonality (D-Flow FM): median {o['p50']:.3f}, p99 {o['p99']:.2f}, "
            f"{100 * o['above_guideline_share']:.1f} % of {o['inner_edges']:,} inner edges above "
            f"{o['guideline']:g}; obtuse triangles {o['obtuse_count']:,} "
            f"({100 * o['obtuse_share']:.1f} %), largest angle {o['largest_angle_deg']['max']:.1f}°"]


def _bbox(values, unit: str) -> str:
    from meshviz.core.geo.projection import format_bbox

    return "n/a" if values is None else format_bbox(values, unit)


def _mesh_lines(s: dict) -> list[str]:
    tags = s.get("tag_counts") or {}
    tag_text = ", ".join(f"{k} {v:,}" for k, v in tags.items())
    attrs = s.get("global_attrs") or {}
    lines = ["kind: mesh", f"file: {s['path']} ({s['format']})"]
    # a companion file (mesh.cli, mesh_obc.dat, mesh_dep.dat) may hold no nodes or no cells
    for key, what in (("n_vertices", "vertices"), ("n_elements", "elements"), ("n_edges", "edges")):
        if s.get(key) is not None:
            lines.append(f"{what}: {s[key]:,}" + (" triangles" if key == "n_elements" else ""))
    if s.get("n_boundary_edges") is not None:
        lines.append(f"boundary edges: {s['n_boundary_edges']:,}" + (f" ({tag_text})" if tag_text else ""))
    if s.get("n_boundary_nodes") is not None:
        lines.append(f"boundary nodes: {s['n_boundary_nodes']:,}")
    if s.get("open_runs") is not None:
        lines.append(f"runs of open nodes: {s['open_runs']}")
    segments = s.get("segment_counts") or {}
    if segments:
        lines.append("boundary segments: " + ", ".join(f"{k} {v:,}" for k, v in segments.items())
                     + " edges")
    for b in s.get("strings") or []:
        lines.append(f"  {b['kind']} string {b['name']}: {b['nodes']:,} nodes"
                     + (f", type {b['type']}" if b.get("type") is not None else ""))
    if s.get("depth_range") is not None:
        lines.append(f"depth: {_num(s['depth_range'][0], ' m')} to {_num(s['depth_range'][1], ' m')}"
                     " (positive down)")
    lines.append(f"crs: {s['crs'] or 'not stored'}")
    if s.get("bbox") is not None:
        lines.append(f"bbox (W E S N): {_bbox(s['bbox'], 'm')} (metres of the CRS)")
    if s.get("lonlat_bbox") is not None:
        lines.append(f"lon/lat bbox (W E S N): {_bbox(s['lonlat_bbox'], '°')}")
    lines.extend(_source_lines(attrs.get("bathymetry_sources")))
    lines.append("node data: " + (", ".join(s["node_data"]) or "none"))
    lines.append("face data: " + (", ".join(s["face_data"]) or "none"))
    if attrs:
        lines.append("attributes:")
        for k, v in attrs.items():
            text = v if isinstance(v, str) else json.dumps(v, ensure_ascii=False)
            lines.append(f"  {k}: {text if len(text) <= 100 else text[:97] + '...'}")
    return lines


def _source_lines(text) -> list[str]:
    """Which bathymetry each region of a mesh came from (the ``bathymetry_sources`` attribute
    that ``meshviz mesh`` writes when given several --bathymetry)."""
    try:
        table = json.loads(text) if isinstance(text, str) else None
    except ValueError:
        table = None
    if not isinstance(table, list) or not table:
        return []
    from .summary import spacing_text

    lines = ["bathymetry sources (each later one wins where it has data):"]
    for t in table:
        where = (f", region {_bbox(t['region'], '°')}" if t.get("region") else "")
        band = f", blended in over {t['blend_km']:.1f} km" if t.get("blend_km") else ""
        lines.append(f"  {t['index']} {t['name']} ({spacing_text(*t['spacing_m'])}, {t['crs']}{band}): "
                     f"{t['vertices']:,} vertices{where}")
    return lines


def _num(v, unit: str = "") -> str:
    return "n/a" if v is None else f"{v:g}{unit}"


def _bathymetry_lines(s: dict) -> list[str]:
    ny, nx = s["shape"]
    dlon, dlat = s["resolution_deg"]
    sea = s["sea_fraction"]
    return [
        "kind: bathymetry",
        f"file: {s['source']}",
        f"variable: {s['variable']}",
        f"shape: {ny} × {nx} (lat × lon)",
        f"bbox (W E S N): {_bbox(s['bbox'], '°')}",
        f"spacing: {dlon:.6g}° lon, {dlat:.6g}° lat ({dlon * 60:.4g}′ × {dlat * 60:.4g}′)",
        f"elevation: {_num(s['elevation_min'], ' m')} to {_num(s['elevation_max'], ' m')} "
        "(positive up)",
        f"missing nodes: {s['nan_count']:,}",
        f"sea (elevation < 0): {'n/a' if sea is None else f'{100 * sea:.1f} %'} of the nodes "
        "with data",
    ]
