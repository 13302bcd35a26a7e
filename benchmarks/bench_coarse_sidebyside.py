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
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one(tree: Path, out: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(tree))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse", "--quiet", "--out", str(out)],
                   check=True, env=env, cwd=str(tree), stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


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
            for i in range(a.repeat):
                for name, tree in (("this", ROOT), ("base", base)) if i % 2 == 0 else (("base", base), ("this", ROOT)):
                    times[name].append(one(tree, Path(d) / f"out-{name}-{i}"))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], capture_output=True)
    m = {k: statistics.median(v) for k, v in times.items()}
    print(f"load average {os.getloadavg()[0]:.2f}")
    for k, v in times.items():
        print(f"{k:>4}: median {m[k]:.2f} s  ({', '.join(f'{x:.2f}' for x in v)})")
    print(f"ratio this / {a.base}: {m['this'] / m['base']:.3f}")


if __name__ == "__main__":
    main()
