"""Tiled meshing end to end: wall time, peak memory over all processes, counts, gauges, seams.

Usage::

    nice -n 5 python benchmarks/bench_tiling.py --preset fine --workers 2 [--tiles K]
        [--h-star KM --h-min KM --bbox W E S N] [--label NAME]

Runs ``meshviz mesh`` as a child process (so the Dask workers and the MMG2D children are its
descendants) and samples the proportional set size (PSS, shared pages counted once) of the
whole process tree every 0.5 s; prints wall time, peak PSS, the machine's load average, counts,
β and γ from report.json, the per-tile records, and the critical path of the task graph
projected to 4–64 workers (rounds run one after another; in a round, tiles are scheduled
longest first on W workers).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil


def tree_pss(pid: int) -> float:
    try:
        root = psutil.Process(pid)
        procs = [root, *root.children(recursive=True)]
    except psutil.NoSuchProcess:
        return 0.0
    total = 0
    for p in procs:
        try:
            total += p.memory_full_info().pss
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return total / 2**20


def projected(tiles: list[dict], workers: int, key: str = "cpu_seconds") -> float:
    """Makespan of the rounds on ``workers`` (list scheduling, longest first), seconds.

    ``cpu_seconds`` (user + system of the task and its MMG2D children) does not grow with the
    load of a shared machine, as wall seconds do."""
    total = 0.0
    for rnd in sorted({t["round"] for t in tiles}):
        loads = [0.0] * workers
        for s in sorted((t.get(key) or t["seconds"] for t in tiles if t["round"] == rnd), reverse=True):
            i = loads.index(min(loads))
            loads[i] += s
        total += max(loads)
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="fine")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--tiles", type=int, default=None)
    ap.add_argument("--label", default="")
    ap.add_argument("--keep", metavar="REPORT.json", default=None, help="copy report.json here")
    ap.add_argument("extra", nargs="*", help="more meshviz mesh flags, after --")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        cmd = [sys.executable, "-m", "meshviz", "mesh", "--preset", a.preset, "--out", d,
               "--workers", str(a.workers), "--quiet", *a.extra]
        if a.tiles:
            cmd += ["--tiles", str(a.tiles)]
        load0 = os.getloadavg()
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        peak = [0.0]

        def sample():
            while proc.poll() is None:
                peak[0] = max(peak[0], tree_pss(proc.pid))
                time.sleep(0.5)

        th = threading.Thread(target=sample, daemon=True)
        th.start()
        out = proc.communicate()[0]
        wall = time.perf_counter() - t0
        th.join()
        if proc.returncode:
            print(out)
            raise SystemExit(proc.returncode)
        rep = json.loads((Path(d) / "report.json").read_text())
        if a.keep:
            Path(a.keep).write_text(json.dumps(rep, indent=1))
    c, g = rep["counts"], rep["gauges"]
    mesher = g.get("paper") or g.get("mesher") or g  # the headline gauges: the paper's metric
    print(f"{a.label or a.preset}: workers {a.workers}, wall {wall:.1f} s, peak PSS {peak[0]:.0f} MB, "
          f"load average before {load0[0]:.2f} / after {os.getloadavg()[0]:.2f}")
    print(f"  counts {json.dumps(c)}")
    print(f"  gauges beta {mesher['beta']['mean']:.4f} gamma {mesher['gamma']['mean']:.4f}")
    print(f"  timings {json.dumps({k: v for k, v in rep['timings'].items() if not isinstance(v, dict)})}")
    print(f"  mesh timings {json.dumps(rep['timings'].get('mesh', {}))}")
    tiles = rep.get("tiles", [])
    if tiles:
        for rnd in sorted({t['round'] for t in tiles}):
            tt = [t for t in tiles if t["round"] == rnd]
            pr = [t["predicted"] for t in tt]
            print(f"  round {rnd}: {len(tt)} tiles, seconds {sum(t['seconds'] for t in tt):.1f} in all, "
                  f"longest {max(t['seconds'] for t in tt):.1f}; predicted {min(pr):,.0f}–{max(pr):,.0f}; "
                  f"made {min(t['elements'] for t in tt):,}–{max(t['elements'] for t in tt):,}")
        print("  projected makespan of the tile rounds (critical path, list scheduling, task CPU seconds):")
        for w in (1, 2, 4, 8, 16, 32, 64):
            print(f"    {w:>2} workers: {projected(tiles, w):7.1f} s   (from wall seconds {projected(tiles, w, 'seconds'):7.1f} s)")
    if "seams" in rep:
        print(f"  seams {json.dumps(rep['seams'])}")


if __name__ == "__main__":
    main()
