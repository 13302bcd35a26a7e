"""meshviz's own writers beside the maintained libraries that write the same formats, in one run.

Usage: python benchmarks/bench_writers.py [--triangles 3000000] [--cache DIR] [--repeat 3]
       [--skip-coarse] [--skip-big]

Three formats meshviz writes by hand (docs/architecture.md says why):

* ``mesh.nc`` (UGRID 1.0): :mod:`meshviz.core.io.ugrid` vs xugrid's ``UgridDataset.ugrid.to_netcdf``
  (xarray, netCDF4 engine), once with xarray's defaults (no compression) and once with the
  encoding meshviz uses (zlib level 1 and the shuffle filter on every variable);
* ``mesh.vtu`` (VTK XML): :mod:`meshviz.core.io.vtu` vs VTK's own ``vtkXMLUnstructuredGridWriter``
  (appended raw data, zlib level 1, UInt64 headers, 1 MiB blocks: meshviz's settings) and
  meshio's VTU writer (zlib);
* ``mesh.msh`` (Gmsh 4.1, ASCII and binary): :mod:`meshviz.core.io.msh` vs meshio's gmsh writer.

Each library is handed the same content meshviz writes (points, triangles, the boundary edges
with their tags and segment labels, lon/lat, the node and face data) as far as its format model
allows, and the time includes building its objects from the numpy arrays (what a switch would
cost). Every file is read back (xugrid, meshio) and its element count checked, so a faster
writer that writes something else is not counted as one. Cases: the coarse preset's mesh (a real
run, ~20 s, with the data ``meshviz mesh`` writes) and a synthetic MMG2D mesh of ``--triangles``
triangles (``benchmarks/bench_io.py``'s, cached in ``--cache``; a few minutes the first time).
Wall time and CPU time (all threads of this process) are medians of ``--repeat`` writes.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import io
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # benchmarks.bench_io, run from anywhere

from benchmarks.bench_io import mesh_data as synthetic_data  # noqa: E402
from benchmarks.bench_io import synthetic_mesh
from meshviz.core.io import prepare_payload, write_mesh  # noqa: E402

# -- the libraries, each handed what meshviz writes --------------------------------------------

def _payload(mesh, data, path):
    return prepare_payload(path, mesh, data["node_data"], data["face_data"], data.get("attrs"))


def xugrid_nc(path: Path, mesh, data, compress: bool) -> None:
    import xarray as xr
    import xugrid as xu

    p = _payload(mesh, data, path)
    g = xu.Ugrid2d(p.points[:, 0], p.points[:, 1], -1, p.triangles, crs=p.crs)
    uds = xu.UgridDataset(grids=[g])
    n, f = g.node_dimension, g.face_dimension
    uds["lon"] = xu.UgridDataArray(xr.DataArray(p.lonlat[:, 0], dims=[n]), g)
    uds["lat"] = xu.UgridDataArray(xr.DataArray(p.lonlat[:, 1], dims=[n]), g)
    for name, a in p.node_data.items():
        uds[name] = xu.UgridDataArray(xr.DataArray(a, dims=[n, *([f"{name}_w"] if a.ndim > 1 else [])]), g)
    for name, a in p.face_data.items():
        uds[name] = xu.UgridDataArray(xr.DataArray(a, dims=[f]), g)
    # UGRID's boundary_node_connectivity has no place in xugrid's model: plain variables
    uds["boundary_nodes"] = xr.DataArray(p.edges.astype(np.int32), dims=["boundary", "two"])
    uds["boundary_tag"] = xr.DataArray(p.tags, dims=["boundary"])
    uds["boundary_segment"] = xr.DataArray(p.labels.astype(np.int32), dims=["boundary"])
    encoding = None
    if compress:
        names = list(uds.ugrid.to_dataset().variables)
        encoding = {v: {"zlib": True, "complevel": 1, "shuffle": True} for v in names}
    uds.ugrid.to_netcdf(path, encoding=encoding)


def vtk_vtu(path: Path, mesh, data) -> None:
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray

    p = _payload(mesh, data, path)
    m, k = len(p.triangles), len(p.edges)
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(np.column_stack([p.points, np.zeros(p.n)]), deep=True))
    conn = np.concatenate([p.triangles.ravel(), p.edges.ravel()]).astype(np.int64)
    offsets = np.concatenate([[0], np.cumsum(np.r_[np.full(m, 3), np.full(k, 2)])]).astype(np.int64)
    cells = vtk.vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(offsets, deep=True), numpy_to_vtkIdTypeArray(conn, deep=True))
    types = np.r_[np.full(m, vtk.VTK_TRIANGLE), np.full(k, vtk.VTK_LINE)].astype(np.uint8)
    grid = vtk.vtkUnstructuredGrid()
    grid.SetPoints(pts)
    grid.SetCells(numpy_to_vtk(types, deep=True, array_type=vtk.VTK_UNSIGNED_CHAR), cells)

    def add(target, name, a):
        arr = numpy_to_vtk(np.ascontiguousarray(a), deep=True)
        arr.SetName(name)
        target.AddArray(arr)

    add(grid.GetPointData(), "lon", p.lonlat[:, 0])
    add(grid.GetPointData(), "lat", p.lonlat[:, 1])
    for name, a in p.node_data.items():
        add(grid.GetPointData(), name, a)
    add(grid.GetCellData(), "boundary_tag", np.r_[np.zeros(m, np.int8), p.tags])
    add(grid.GetCellData(), "boundary_segment", np.r_[np.zeros(m, np.int32), p.labels.astype(np.int32)])
    for name, a in p.face_data.items():
        add(grid.GetCellData(), name, np.r_[a, np.full(k, np.nan, a.dtype)])
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetFileName(str(path))
    w.SetInputData(grid)
    w.SetDataModeToAppended()
    w.EncodeAppendedDataOff()
    w.SetCompressorTypeToZLib()
    w.SetCompressionLevel(1)
    w.SetHeaderTypeToUInt64()
    w.SetBlockSize(1 << 20)
    if not w.Write():
        raise RuntimeError("vtkXMLUnstructuredGridWriter failed")


def _meshio_mesh(p, with_data: bool, depth: bool = True):
    import meshio

    m, k = len(p.triangles), len(p.edges)
    cells = [("triangle", p.triangles), ("line", p.edges)]
    if not with_data:  # MSH: physical groups, geometrical entities, the depth view
        # meshio's model: one cell block per entity (a curve per segment label, as meshviz has)
        labels = [int(t) for t in np.unique(p.labels)]
        cells = [("triangle", p.triangles)] + [("line", p.edges[p.labels == t]) for t in labels]
        blocks = [np.full(m, 3, np.int32)] + [np.full(int((p.labels == t).sum()), t, np.int32) for t in labels]
        cell_data = {"gmsh:physical": blocks,
                     "gmsh:geometrical": [np.ones(m, np.int32), *blocks[1:]]}
        field = {p.label_name(int(t)): np.array([int(t), 1]) for t in np.unique(p.labels)}
        field["sea"] = np.array([3, 2])
        # meshio declares the entities its nodes are classified on: interior nodes on the
        # surface, boundary nodes on the curve (segment label) of one of their edges
        dim_tags = np.tile(np.array([2, 1]), (p.n, 1))
        dim_tags[p.edges[:, 0]] = np.column_stack([np.ones(k, int), p.labels])
        point = {"gmsh:dim_tags": dim_tags}
        if depth and "depth" in p.node_data:
            point["depth"] = p.node_data["depth"]
        return meshio.Mesh(np.column_stack([p.points, np.zeros(p.n)]), cells, point_data=point,
                           cell_data=cell_data, field_data=field)
    point = {"lon": p.lonlat[:, 0], "lat": p.lonlat[:, 1], **p.node_data}
    cell_data = {"boundary_tag": [np.zeros(m, np.int8), p.tags],
                 "boundary_segment": [np.zeros(m, np.int32), p.labels.astype(np.int32)]}
    for name, a in p.face_data.items():
        cell_data[name] = [a, np.full(k, np.nan, a.dtype)]
    return meshio.Mesh(np.column_stack([p.points, np.zeros(p.n)]), cells, point_data=point, cell_data=cell_data)


def meshio_vtu(path: Path, mesh, data) -> None:
    import meshio

    meshio.write(path, _meshio_mesh(_payload(mesh, data, path), True), file_format="vtu",
                 binary=True, compression="zlib")


def meshio_msh(path: Path, mesh, data, binary: bool, depth: bool = True) -> None:
    import meshio

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "binary gmsh needs 32-bit integers" and the like
        meshio.write(path, _meshio_mesh(_payload(mesh, data, path), False, depth), file_format="gmsh",
                     binary=binary)


def meshviz_writer(fmt: str):
    def write(path: Path, mesh, data) -> None:
        write_mesh(path, mesh, node_data=data["node_data"], face_data=data["face_data"],
                   attrs=data.get("attrs"), fmt=fmt)
    return write


#: (format, writer name, file suffix, function(path, mesh, data), how to read it back)
WRITERS = [
    ("nc", "meshviz", ".nc", meshviz_writer("nc"), "xugrid"),
    ("nc", "xugrid (xarray defaults)", ".nc", lambda p, m, d: xugrid_nc(p, m, d, False), "xugrid"),
    ("nc", "xugrid (zlib 1 + shuffle)", ".nc", lambda p, m, d: xugrid_nc(p, m, d, True), "xugrid"),
    ("vtu", "meshviz", ".vtu", meshviz_writer("vtu"), "meshio"),
    ("vtu", "vtk XML writer", ".vtu", vtk_vtu, "meshio"),
    ("vtu", "meshio", ".vtu", meshio_vtu, "meshio"),
    ("msh", "meshviz ASCII", ".msh", meshviz_writer("msh"), "meshio"),
    ("msh", "meshio ASCII", ".msh", lambda p, m, d: meshio_msh(p, m, d, False), "meshio"),
    ("msh", "meshio ASCII, no depth view", ".msh", lambda p, m, d: meshio_msh(p, m, d, False, False), "meshio"),
    ("msh", "meshviz binary", ".msh", meshviz_writer("msh-bin"), "meshio"),
    ("msh", "meshio binary", ".msh", lambda p, m, d: meshio_msh(p, m, d, True), "meshio"),
]


def read_back(path: Path, how: str, mesh) -> str:
    """Whether a library reads the file back with the mesh's triangles (and, through meshio,
    its boundary lines): "yes", or what it found instead."""
    try:
        # meshio's gmsh reader prints blank lines: keep them out of the table
        with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
            warnings.simplefilter("ignore")
            if how == "xugrid":
                import xugrid as xu

                with xu.open_dataset(path) as ds:
                    got, want = (int(ds.ugrid.grid.n_face),), (mesh.n_elements,)
            else:
                import meshio

                m = meshio.read(path)
                got = tuple(int(sum(len(c.data) for c in m.cells if c.type == t)) for t in ("triangle", "line"))
                want = (mesh.n_elements, len(mesh.boundary_edges))
                if path.suffix == ".msh":  # and the boundary's physical groups (segment labels)
                    lines = [i for i, c in enumerate(m.cells) if c.type == "line"]
                    tags = np.sort(np.concatenate([m.cell_data["gmsh:physical"][i] for i in lines]))
                    labels = mesh.boundary_labels if mesh.boundary_labels is not None else mesh.boundary_tags
                    got += (bool(np.array_equal(tags, np.sort(labels))),)
                    want += (True,)
    except Exception as exc:  # noqa: BLE001 — an unreadable file is the result
        return f"{how}: FAILS ({type(exc).__name__}: {str(exc).splitlines()[0][:60]})"
    return f"{how}: " + ("yes" if got == want else f"NO ({got} for {want})")


def run_case(label: str, mesh, data, out: Path, repeat: int, formats=("nc", "vtu", "msh")) -> None:
    print(f"\n## {label}: {mesh.n_vertices:,} vertices, {mesh.n_elements:,} triangles, "
          f"{len(mesh.boundary_edges):,} boundary edges; load average {os.getloadavg()[0]:.1f}")
    print(f"{'format':<6} {'writer':<27} {'MB':>8} {'wall s':>8} {'CPU s':>8}  read back")
    for fmt, name, suffix, fn, how in WRITERS:
        if fmt not in formats:
            continue
        path = out / f"{label.split()[0]}_{name.split()[0]}_{fmt}_{'bin' if 'binary' in name else ''}{suffix}"
        wall, cpu = [], []
        try:
            for _ in range(repeat):
                if path.exists():
                    path.unlink()
                t0, c0 = time.perf_counter(), time.process_time()
                fn(path, mesh, data)
                wall.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
        except Exception as exc:  # noqa: BLE001 — a library that cannot write it is a result too
            print(f"{fmt:<6} {name:<27} {'—':>8} {'—':>8} {'—':>8}  failed: {type(exc).__name__}: "
                  f"{str(exc).splitlines()[0][:80]}", flush=True)
            continue
        print(f"{fmt:<6} {name:<27} {path.stat().st_size / 1e6:8.1f} {statistics.median(wall):8.2f} "
              f"{statistics.median(cpu):8.2f}  {read_back(path, how, mesh)}", flush=True)
        path.unlink()


def coarse_case():
    """The coarse preset's mesh and the data ``meshviz mesh`` writes with it."""
    from meshviz.core import COARSE, default_asset_path, load, run
    from meshviz.core.outputs import run_outputs

    o = run_outputs(run(load(default_asset_path()), COARSE))
    return o.mesh, {"node_data": o.node_data, "face_data": o.face_data, "attrs": o.attrs}


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--triangles", type=int, default=3_000_000)
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "meshviz-bench")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-coarse", action="store_true")
    ap.add_argument("--skip-big", action="store_true")
    ap.add_argument("--formats", default="nc,vtu,msh", help="comma-separated: nc, vtu, msh")
    args = ap.parse_args()
    import meshio
    import vtk
    import xarray
    import xugrid

    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "?"
    cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                if ln.startswith("model name")), platform.machine())
    print(f"# {datetime.date.today()}, commit {commit}; {cpu}, {os.cpu_count()} cores; Python "
          f"{platform.python_version()}, numpy {np.__version__}; xugrid {xugrid.__version__} "
          f"(xarray {xarray.__version__}, numba {_version('numba')}), vtk {vtk.vtkVersion.GetVTKVersion()}, "
          f"meshio {meshio.__version__}")
    out = Path(tempfile.mkdtemp(prefix="meshviz-writers-"))
    if not args.skip_coarse:
        mesh, data = coarse_case()
        run_case("coarse preset", mesh, data, out, args.repeat, args.formats.split(","))
    if not args.skip_big:
        mesh = synthetic_mesh(args.triangles, args.cache)
        run_case("synthetic MMG2D mesh", mesh, synthetic_data(mesh), out, max(1, args.repeat // 3),
                 args.formats.split(","))


if __name__ == "__main__":
    main()
