"""The optimiser after MMG2D, beside the yardstick: git refs' optimisers against this tree's, on
one MMG2D mesh.

Usage::

    .venv/bin/python benchmarks/bench_optimise.py [--preset coarse|fine] [--repeat 3]
        [--ref main] [--ref 68da377 ...] [--mesh saved.npz] [--save saved.npz]

Each optimiser runs in a child process of its own whose ``meshviz`` is that ref's whole package
(``git archive``; this tree's for "this tree"), so a ref's optimiser runs with its own working
mesh, guards and stages. The MMG2D mesh is made here (the preset's cold run without the
optimiser; fine tiles on the local cluster and takes many minutes) unless ``--mesh`` names one
saved by ``--save``. Prints, for each optimiser: wall seconds (median of ``--repeat``), CPU
seconds of its process and its forked children, × the yardstick
(``/work/shared/tools/yardstick.py``, median before and after), and what the result scores
against the paper's metric with this tree's gauges (β, γ, elements with β < 0.5 and < 0.3, worst
β, vertices). This tree's stages are also given one by one (CPU seconds summed over the parts)
with the region worked on. The machine's load is printed at the start and the end: on a shared
machine wall times are noisy and the CPU times the steadier figure.
"""

from __future__ import annotations

import argparse
import os
import pickle
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
YARDSTICK = Path("/work/shared/tools/yardstick.py")


def yardstick() -> float:
    out = subprocess.run([sys.executable, str(YARDSTICK)], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def ref_tree(ref: str, into: Path) -> Path | None:
    """``ref``'s meshviz package extracted under ``into`` (its parent directory), or None when
    git does not have it."""
    out = into / ref.replace("/", "_")
    out.mkdir(parents=True, exist_ok=True)
    archive = out / "meshviz.tar"
    done = subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(archive), ref, "meshviz"],
                          capture_output=True)
    if done.returncode:
        return None
    with tarfile.open(archive) as tar:
        tar.extractall(out, filter="data")
    return out


def params_of(preset: str):
    from meshviz.core.params import COARSE, FINE

    return {"coarse": COARSE, "fine": FINE}[preset]


def mmg_mesh(preset: str, prep, aims):
    """The preset's MMG2D mesh, as its cold run makes it before the optimiser."""
    from meshviz.core.meshing.mesher import iter_mesh
    from meshviz.core.progress import drain

    params = params_of(preset)
    if preset == "fine":
        from meshviz.core.meshing.tiling import TilingParams
        from meshviz.core.meshing.tiling.plan import tile_count
        from meshviz.core.meshing.tiling.run import iter_tiled_mesh

        tiling = TilingParams()
        k = tile_count(aims.mesher_metric, tiling, aims.predicted)
        return drain(iter_tiled_mesh(aims.domain, aims.mesher_metric, params.mesher, tiling, k, None)).mesh
    return drain(iter_mesh(aims.domain, aims.mesher_metric, params.mesher)).mesh


def save_mesh(mesh, path: str) -> None:
    np.savez(path, points=mesh.points, triangles=mesh.triangles, edges=mesh.boundary_edges,
             tags=mesh.boundary_tags, lonlat=mesh.lonlat, crs=np.array(mesh.crs.to_wkt()))


def load_mesh(path: str):
    import pyproj

    from meshviz.core.mesh import Mesh

    d = np.load(path)
    return Mesh(d["points"], d["triangles"], d["edges"], d["tags"], pyproj.CRS.from_wkt(str(d["crs"])), d["lonlat"])


def child(preset: str, mesh_path: str, repeat: int, out_path: str) -> None:
    """In a child whose ``meshviz`` is one tree's: its optimiser on the saved mesh, ``repeat``
    times; pickles (wall, CPU, points, triangles, info, the package's path) to ``out_path``."""
    import meshviz
    from meshviz.core.inputs.bathymetry import default_asset_path, load
    from meshviz.core.meshing import optimise
    from meshviz.core.pipeline import prepare, targets
    from meshviz.core.progress import drain

    params = params_of(preset)
    prep = prepare(load(default_asset_path()), params)
    metric = targets(prep, params).mesher_metric
    mmg = load_mesh(mesh_path)
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), os.times()
        mesh, info = drain(optimise.iter_optimise(mmg, metric, prep.projector))
        t1, c1 = time.perf_counter(), os.times()
        walls.append(t1 - t0)
        cpus.append((c1.user + c1.system + c1.children_user + c1.children_system)
                    - (c0.user + c0.system + c0.children_user + c0.children_system))
    with open(out_path, "wb") as f:
        pickle.dump((statistics.median(walls), statistics.median(cpus), mesh.points, mesh.triangles, info,
                     meshviz.__file__), f)


def run_child(tree: Path, preset: str, mesh_path: str, repeat: int, tmp: Path):
    out = tmp / f"out_{abs(hash(str(tree)))}.pkl"
    env = {**os.environ, "PYTHONPATH": str(tree)}
    subprocess.run([sys.executable, __file__, "--child", "--preset", preset, "--mesh", mesh_path,
                    "--repeat", str(repeat), "--out", str(out)], env=env, check=True)
    with open(out, "rb") as f:
        return pickle.load(f)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", choices=("coarse", "fine"), default="coarse")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref", action="append", help="git ref of an optimiser to compare (default: main)")
    ap.add_argument("--mesh", help="an MMG2D mesh saved by --save (.npz)")
    ap.add_argument("--save", help="save the MMG2D mesh here (.npz)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.child:
        child(a.preset, a.mesh, a.repeat, a.out)
        return 0

    from meshviz.core.gauges.quality import assess
    from meshviz.core.inputs.bathymetry import default_asset_path, load
    from meshviz.core.pipeline import prepare, targets

    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    print(f"bench_optimise ({a.preset}): commit {commit}, {os.cpu_count()} cores, "
          f"load {os.getloadavg()[0]:.1f} at the start", flush=True)
    y0 = statistics.median(yardstick() for _ in range(3))
    params = params_of(a.preset)
    prep = prepare(load(default_asset_path()), params)
    aims = targets(prep, params)
    tmp = Path(tempfile.mkdtemp())
    mesh_path = a.mesh
    if mesh_path is None:
        mesh_path = a.save or str(tmp / "mmg.npz")
        save_mesh(mmg_mesh(a.preset, prep, aims), mesh_path)
    elif a.save:
        save_mesh(load_mesh(mesh_path), a.save)
    mmg = load_mesh(mesh_path)
    print(f"MMG2D mesh: {mmg.n_vertices:,} vertices, {mmg.n_elements:,} elements", flush=True)

    def score(points, triangles):
        import dataclasses

        mesh = dataclasses.replace(mmg, points=points, triangles=triangles)
        q = assess(mesh, aims.metric)
        return (f"β {q.beta.mean():.4f}, γ {q.gamma.mean():.4f}, β < 0.5: {int((q.beta < 0.5).sum())}, "
                f"< 0.3: {int((q.beta < 0.3).sum())}, worst {q.beta.min():.3f}; {len(points):,} vertices")

    rows, info = [], {}
    trees = [(ref, ref_tree(ref, tmp)) for ref in a.ref or ["main"]] + [("this tree", ROOT)]
    for name, tree in trees:
        if tree is None:
            print(f"{name}: not in git, left out")
            continue
        wall, cpu, points, triangles, info, where = run_child(tree, a.preset, mesh_path, a.repeat, tmp)
        assert Path(where).resolve().is_relative_to(tree.resolve()), where  # the tree's own package ran
        rows.append((name, wall, cpu, score(points, triangles)))
        print(f"  {name}: {wall:.2f} s wall", flush=True)
    y1 = statistics.median(yardstick() for _ in range(3))
    ys = 0.5 * (y0 + y1)
    print(f"yardstick (one bare MMG2D pass of ~46 k triangles): {y0:.2f} s before, {y1:.2f} s after; "
          f"load {os.getloadavg()[0]:.1f} at the end")
    print(f"{'optimiser':<12} {'wall s':>7} {'× yard':>7} {'CPU s':>7}  result against the paper's metric")
    for what, wall, cpu, res in rows:
        print(f"{what:<12} {wall:7.2f} {wall / ys:7.2f} {cpu:7.2f}  {res}")
    print(f"this tree's stages, CPU s summed over the parts (last run; region "
          f"{info.get('region_elements', 0):,} of {mmg.n_elements:,} elements):")
    for key, sec in info["cpu_seconds"].items():
        print(f"  {key:<22} {sec:6.2f}  ({sec / ys:.2f} × yardstick)")
    counts = {k: info[k] for k in ("flips", "moves", "collapses", "splits", "length_moves")}
    print("  work:", ", ".join(f"{v:,} {k.replace('_', ' ')}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    raise SystemExit(main())
