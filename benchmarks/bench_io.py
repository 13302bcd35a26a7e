"""Sizes and write times of every mesh format at the fine preset's size, on a synthetic mesh.

Usage: python benchmarks/bench_io.py [--triangles 4350000] [--cache DIR] [--formats nc,msh,...]
       [--out DIR] [--compare]

The fine preset makes ~4.35 M triangles and ~2.2 M vertices (docs/reproducing-table1.md), and
takes ~9 min to run end to end. This benchmark instead meshes a 2 400 km × 2 300 km rectangle in
UTM 30N with MMG2D at a uniform size chosen for the requested triangle count (one pass; ~4 min
for the fine size, cached in --cache), with coast / open tags on its sides, synthetic lon/lat
and the same node and face data the CLI writes (metric, depth, h_par, h_perp as float32, beta as
float32). MMG2D's own node and element order is kept, as in a real run, since it decides how
well the connectivity compresses.

It prints, per format, the file size and the write time (median of --repeat runs), then the
totals of the default formats (nc, msh, vtu) against the targets (≤ 350 MB, ≤ 10 s), the time
of `meshviz info` on each readable file and its peak memory. With --compare it also prints the
alternatives that were measured to choose the defaults: netCDF zlib levels 1, 4 and 9, VTU
zlib levels 1 and 6, MSH ASCII vs binary, float64 vs float32 data.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pyproj

from meshviz.core.io import FORMATS, write_mesh
from meshviz.core.mesh import COAST, OPEN, Mesh

UTM30 = pyproj.CRS.from_epsg(32630)
WIDTH, HEIGHT = 2_400e3, 2_300e3  # metres, about the fine mesh's projected extent
ORIGIN = (-885e3, 4_780e3)


def synthetic_mesh(triangles: int, cache: Path) -> Mesh:
    """An MMG2D mesh of the rectangle with about ``triangles`` triangles (cached)."""
    path = cache / f"synthetic_{triangles}.npz"
    if not path.is_file():
        import shapely

        from meshviz.core.mesh import MeshArrays
        from meshviz.core.meshing.mmg import ccw as _ccw
        from meshviz.core.meshing.mmg import constrained_delaunay, mmg_pass

        h = np.sqrt((4 / np.sqrt(3)) * WIDTH * HEIGHT / triangles)  # equilateral of side h
        nx, ny = int(round(WIDTH / h)), int(round(HEIGHT / h))
        x0, y0 = ORIGIN
        xs = x0 + np.linspace(0, WIDTH, nx + 1)
        ys = y0 + np.linspace(0, HEIGHT, ny + 1)
        ring = np.concatenate([np.column_stack([xs[:-1], np.full(nx, ys[0])]),
                               np.column_stack([np.full(ny, xs[-1]), ys[:-1]]),
                               np.column_stack([xs[::-1][:-1], np.full(nx, ys[-1])]),
                               np.column_stack([np.full(ny, xs[0]), ys[::-1][:-1]])])
        k = len(ring)
        edges = np.column_stack([np.arange(k), (np.arange(k) + 1) % k])
        # west and north sides open, east and south coast (like the NW European box)
        tags = np.where(np.arange(k) >= 2 * nx + ny, OPEN, COAST).astype(np.int8)
        tags[nx + ny:2 * nx + ny] = OPEN
        tri = constrained_delaunay(shapely.Polygon(ring), ring)
        tensor = np.tile([1 / h**2, 0.0, 1 / h**2], (k, 1))
        t0 = time.perf_counter()
        out = mmg_pass(MeshArrays(ring, _ccw(ring, tri), edges, tags), tensor)
        pts, tri, e, tg = out.points, out.triangles, out.edges, out.tags
        print(f"# synthetic mesh: {len(tri):,} triangles, {len(pts):,} vertices in "
              f"{time.perf_counter() - t0:.0f} s (one MMG2D pass, h = {h:.0f} m)", flush=True)
        cache.mkdir(parents=True, exist_ok=True)
        np.savez(path, points=pts, triangles=_ccw(pts, tri), edges=e, tags=tg)
    d = np.load(path)
    to_ll = pyproj.Transformer.from_crs(UTM30, 4326, always_xy=True)
    lonlat = np.column_stack(to_ll.transform(d["points"][:, 0], d["points"][:, 1]))
    return Mesh(d["points"], d["triangles"].astype(np.int64), d["edges"].astype(np.int64),
                d["tags"].astype(np.int8), UTM30, lonlat)


def mesh_data(mesh: Mesh, dtype=np.float32) -> dict:
    """Node and face data with the CLI's names, dtypes and realistic variability."""
    rng = np.random.default_rng(0)
    x, y = (mesh.points - mesh.points.min(axis=0)).T / 1e3
    depth = 10 + 4000 * (0.5 + 0.5 * np.sin(x / 300) * np.cos(y / 250)) ** 2
    h_par = np.clip(500 * np.sqrt(depth / 10), 500, 5000)
    h_perp = h_par / (1 + 9 * rng.random(len(x)) ** 4)
    theta = np.arctan2(np.cos(y / 250), np.sin(x / 300))
    c, s = np.cos(theta), np.sin(theta)
    a, b = 1 / h_par**2, 1 / h_perp**2
    metric = np.column_stack([c * c * a + s * s * b, c * s * (a - b), s * s * a + c * c * b])
    beta = np.clip(rng.normal(0.9, 0.06, mesh.n_elements), 0, 1)
    node = {"metric": metric, "depth": depth, "h_par": h_par, "h_perp": h_perp}
    return {"node_data": {k: v.astype(dtype) for k, v in node.items()},
            "face_data": {"beta": beta.astype(dtype)}}


def time_write(mesh, data, fmt: str, path: Path, repeat: int) -> tuple[float, float, int]:
    """(median wall s, median CPU s of all threads, bytes) of writing ``fmt``."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        write_mesh(path, mesh, **data, fmt=fmt)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), path.stat().st_size


def time_info(path: Path) -> tuple[float, float]:
    """Wall time and peak RSS (MB) of `meshviz info FILE` in a fresh process."""
    # VmHWM, not ru_maxrss: the latter survives exec and would report this (large) process.
    code = ("import sys, time; t = time.perf_counter(); from meshviz.cli import main; "
            "import io, contextlib; buf = io.StringIO()\n"
            "with contextlib.redirect_stdout(buf): rc = main(['info', sys.argv[1]])\n"
            "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1]\n"
            "print(time.perf_counter() - t, hwm)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True,
                         text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]) / 1024


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--triangles", type=int, default=4_350_000)
    p.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "meshviz-bench")
    p.add_argument("--formats", default=",".join(n for n in FORMATS))
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--compare", action="store_true")
    args = p.parse_args()
    print(f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    mesh = synthetic_mesh(args.triangles, args.cache)
    print(f"# mesh: {mesh.n_vertices:,} vertices, {mesh.n_elements:,} triangles, "
          f"{len(mesh.boundary_edges):,} boundary edges")
    data = mesh_data(mesh)
    out = args.out or Path(tempfile.mkdtemp(prefix="meshviz-bench-"))
    results = {}
    print(f"# load average {os.getloadavg()[0]:.1f} (wall times grow with it; CPU times less)")
    print(f"{'format':<8} {'file':<10} {'MB':>8} {'wall s':>8} {'CPU s':>8}")
    for name in args.formats.split(","):
        path = out / (name.replace("-", "_") + "_" + FORMATS[name].filename)
        wall, cpu, size = time_write(mesh, data, name, path, args.repeat)
        results[name] = (wall, cpu, size, path)
        print(f"{name:<8} {FORMATS[name].filename:<10} {size / 1e6:8.1f} {wall:8.2f} {cpu:8.2f}",
              flush=True)
    default = [n for n in ("nc", "msh", "vtu") if n in results]
    total_mb = sum(results[n][2] for n in default) / 1e6
    total_wall = sum(results[n][0] for n in default)
    total_cpu = sum(results[n][1] for n in default)
    print(f"default formats ({', '.join(default)}): {total_mb:.1f} MB (target ≤ 350), written "
          f"in {total_wall:.1f} s wall, {total_cpu:.1f} s CPU (target ≤ 10 s)")
    if len(default) > 1:
        from meshviz.core.io.many import write_many

        both = out / "together"
        both.mkdir(exist_ok=True)
        t0, c0 = time.perf_counter(), time.process_time()
        write_many(both, mesh, default, **data)
        print(f"write_many({', '.join(default)}) as `meshviz mesh` writes them, in "
              f"{min(len(default), os.cpu_count() or 1)} processes: "
              f"{time.perf_counter() - t0:.1f} s wall (parent CPU {time.process_time() - c0:.1f} s)")
    for name in default:
        seconds, rss = time_info(results[name][3])
        print(f"meshviz info {FORMATS[name].filename}: {seconds:.2f} s, peak RSS {rss:.0f} MB")
    if args.compare:
        compare(mesh, out)
    print(f"# peak RSS of this process {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


def compare(mesh: Mesh, out: Path) -> None:
    """The alternatives behind the defaults, side by side."""
    from meshviz.core.io import ugrid, vtu

    print("# alternatives")
    for dtype in (np.float64, np.float32):
        data = mesh_data(mesh, dtype)
        for level in (1, 4, 9):
            ugrid.LEVEL = level
            s, c, size = time_write(mesh, data, "nc", out / "cmp.nc", 1)
            print(f"nc   data {np.dtype(dtype).name} zlib {level}: {size / 1e6:7.1f} MB "
                  f"{s:6.2f} s wall {c:6.2f} s CPU")
        ugrid.LEVEL = 1
        for level in (1, 6):
            vtu.LEVEL = level
            s, c, size = time_write(mesh, data, "vtu", out / "cmp.vtu", 1)
            print(f"vtu  data {np.dtype(dtype).name} zlib {level}: {size / 1e6:7.1f} MB "
                  f"{s:6.2f} s wall {c:6.2f} s CPU")
        vtu.LEVEL = 1
        for fmt in ("msh", "msh-bin"):
            s, c, size = time_write(mesh, data, fmt, out / "cmp.msh", 1)
            print(f"{fmt:<7} data {np.dtype(dtype).name}: {size / 1e6:7.1f} MB "
                  f"{s:6.2f} s wall {c:6.2f} s CPU")


if __name__ == "__main__":
    main()
