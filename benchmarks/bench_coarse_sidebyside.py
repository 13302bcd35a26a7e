"""Coarse end to end, this tree against another commit, runs interleaved (A B A B …).

Usage: python benchmarks/bench_coarse_sidebyside.py [--base COMMIT] [--repeat N]

The other commit is checked out with ``git worktree add`` into a temporary directory and run
with this interpreter (same packages). Each run is ``meshviz mesh --preset coarse`` in a fresh
process; the wall time of the whole command is taken, and the medians and their ratio printed.
Interleaving spreads the load of a shared machine evenly over both.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def one(tree: Path, out: Path) -> tuple[float, float]:
    """(wall, CPU) seconds of one run; CPU counts the command and its MMG2D children."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    c0, t0 = _cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse", "--quiet", "--out", str(out)],
                   check=True, env=env, cwd=str(tree), stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0, _cpu() - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", default="1775a54")
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        base = Path(d) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), a.base],
                       check=True, capture_output=True)
        try:
            times = {"this": [], "base": []}
            cpus = {"this": [], "base": []}
            for i in range(a.repeat):
                for name, tree in (("this", ROOT), ("base", base)) if i % 2 == 0 else (("base", base), ("this", ROOT)):
                    w, c = one(tree, Path(d) / f"out-{name}-{i}")
                    times[name].append(w)
                    cpus[name].append(c)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], capture_output=True)
    m = {k: statistics.median(v) for k, v in times.items()}
    c = {k: statistics.median(v) for k, v in cpus.items()}
    print(f"load average {os.getloadavg()[0]:.2f}")
    for k, v in times.items():
        print(f"{k:>4}: wall median {m[k]:.2f} s  ({', '.join(f'{x:.2f}' for x in v)}); "
              f"CPU median {c[k]:.2f} s")
    print(f"ratio this / {a.base}: wall {m['this'] / m['base']:.3f}, CPU {c['this'] / c['base']:.3f}")


if __name__ == "__main__":
    main()
