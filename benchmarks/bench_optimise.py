"""The optimiser after MMG2D on coarse, beside the yardstick: the landed flips and moves
(``main``'s optimise.py, loaded from git) against this tree's stages, on one MMG2D mesh.

Usage::

    .venv/bin/python benchmarks/bench_optimise.py [--repeat 3] [--ref main]

Prints, for each: wall seconds (median of ``--repeat``), CPU seconds of the process and its
forked children, × the yardstick (``/work/shared/tools/yardstick.py``, median before and after),
and what the result scores against the paper's metric (β, γ, elements with β < 0.5). This
tree's stages are also given one by one (CPU seconds summed over the parts). The machine's load
is printed at the start and the end: on a shared machine wall times are noisy and the CPU times
the steadier figure.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
YARDSTICK = Path("/work/shared/tools/yardstick.py")


def yardstick() -> float:
    out = subprocess.run([sys.executable, str(YARDSTICK)], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def landed_optimiser(ref: str):
    """``ref``'s meshviz/core/meshing/optimise.py as a module of this package (its relative
    imports resolve here), or None when git does not have it."""
    try:
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{ref}:meshviz/core/meshing/optimise.py"],
                              capture_output=True, text=True, check=True).stdout
    except subprocess.CalledProcessError:
        return None
    path = Path(tempfile.mkdtemp()) / "optimise_landed.py"
    path.write_text(text)
    spec = importlib.util.spec_from_file_location("meshviz.core.meshing.optimise_landed", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def timed(fn, repeat: int):
    """(median wall s, median CPU s of this process and its children, last result)."""
    walls, cpus, out = [], [], None
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), os.times()
        out = fn()
        t1, c1 = time.perf_counter(), os.times()
        walls.append(t1 - t0)
        cpus.append((c1.user + c1.system + c1.children_user + c1.children_system)
                    - (c0.user + c0.system + c0.children_user + c0.children_system))
    return statistics.median(walls), statistics.median(cpus), out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref", default="main", help="git ref of the landed optimiser (default main)")
    a = ap.parse_args(argv)

    from meshviz.core.gauges.quality import assess
    from meshviz.core.inputs.bathymetry import default_asset_path, load
    from meshviz.core.meshing import optimise
    from meshviz.core.meshing.mesher import iter_mesh
    from meshviz.core.params import COARSE
    from meshviz.core.pipeline import prepare
    from meshviz.core.progress import drain

    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    print(f"bench_optimise: commit {commit}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f} at the start")
    y0 = statistics.median(yardstick() for _ in range(3))
    prep = prepare(load(default_asset_path()), COARSE)
    metric = prep.metric(COARSE.metric)
    mmg = drain(iter_mesh(prep.domain(COARSE.metric), metric, COARSE.mesher)).mesh
    rows = []

    def score(mesh):
        q = assess(mesh, metric)
        return f"β {q.beta.mean():.4f}, γ {q.gamma.mean():.4f}, β < 0.5: {int((q.beta < 0.5).sum())}"

    old = landed_optimiser(a.ref)
    if old is not None:
        wall, cpu, (mesh, _) = timed(lambda: drain(old.iter_optimise(mmg, metric, prep.projector)), a.repeat)
        rows.append((f"{a.ref}: flips and moves", wall, cpu, score(mesh)))
    wall, cpu, (mesh, info) = timed(lambda: drain(optimise.iter_optimise(mmg, metric, prep.projector)), a.repeat)
    rows.append(("this tree: every stage", wall, cpu, score(mesh)))
    y1 = statistics.median(yardstick() for _ in range(3))
    ys = 0.5 * (y0 + y1)
    print(f"yardstick (one bare MMG2D pass of ~46 k triangles): {y0:.2f} s before, {y1:.2f} s after; "
          f"load {os.getloadavg()[0]:.1f} at the end")
    print(f"{'what':<28} {'wall s':>7} {'× yard':>7} {'CPU s':>7}  result against the paper's metric")
    for what, wall, cpu, res in rows:
        print(f"{what:<28} {wall:7.2f} {wall / ys:7.2f} {cpu:7.2f}  {res}")
    print("this tree's stages, CPU s summed over the parts (last run):")
    for key, sec in info["cpu_seconds"].items():
        print(f"  {key:<22} {sec:6.2f}  ({sec / ys:.2f} × yardstick)")
    counts = {k: info[k] for k in ("flips", "moves", "collapses", "splits", "length_moves")}
    print("  work:", ", ".join(f"{v:,} {k.replace('_', ' ')}" for k, v in counts.items()))
    return 0


if __name__ == "__main__":
    np.seterr(all="ignore")
    raise SystemExit(main())
