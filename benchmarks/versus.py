"""Side-by-side speed against another commit, on a shared, noisy machine.

Usage: python benchmarks/versus.py REV [--preset coarse] [--rounds 5]

Checks REV out into a temporary directory (``git archive``), then runs that tree's
``benchmarks/bench_pipeline.py --repeat 1`` and this tree's, alternately, ``--rounds`` times, in
the same Python environment. Alternating puts both through the same load, so the ratio of the
medians is meaningful where absolute seconds are not. Prints both medians and the ratio
(this tree / REV; < 1 is faster).
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]


def _end_to_end(tree: Path, preset: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run([sys.executable, str(tree / "benchmarks" / "bench_pipeline.py"),
                          "--preset", preset, "--repeat", "1"],
                         cwd=tree, env=env, capture_output=True, text=True, check=True).stdout
    return float(re.search(r"end_to_end ([0-9.]+)", out).group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", help="the commit to compare with, e.g. HEAD~1")
    ap.add_argument("--preset", default="coarse")
    ap.add_argument("--rounds", type=int, default=5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        other = Path(d)
        archive = subprocess.run(["git", "archive", a.rev], cwd=HERE, capture_output=True, check=True)
        tar = other / "rev.tar"
        tar.write_bytes(archive.stdout)
        with tarfile.open(tar) as t:
            t.extractall(other, filter="data")
        theirs, ours = [], []
        for i in range(a.rounds):
            theirs.append(_end_to_end(other, a.preset))
            ours.append(_end_to_end(HERE, a.preset))
            print(f"round {i + 1}: {a.rev} {theirs[-1]:.2f} s, this tree {ours[-1]:.2f} s", flush=True)
    mt, mo = statistics.median(theirs), statistics.median(ours)
    print(f"{a.preset} end to end, median of {a.rounds}: {a.rev} {mt:.2f} s, this tree {mo:.2f} s, "
          f"ratio {mo / mt:.2f}")


if __name__ == "__main__":
    main()
