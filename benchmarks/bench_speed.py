"""The speed table of docs/performance.md: every figure beside one bare MMG2D pass, in one run.

Usage::

    python benchmarks/bench_speed.py [--repeat 3] [--warm] [--fine] [--markdown FILE]

Prints the machine (CPU model, cores, load), the date and the commit, then, each as wall seconds
and as a ratio to the **yardstick** measured in the same run (one MMG2D pass of ~46 k triangles
on a fixed analytic anisotropic problem, the workplace's ``yardstick.py``; median of the runs
before and after, so that a machine busier at the end than at the start shows as a spread):

* ``meshviz --version`` and ``meshviz --help`` (subprocesses);
* ``meshviz mesh --preset coarse`` end to end (a subprocess, as a user runs it);
* with ``--warm``: a warm remesh of coarse (:mod:`meshviz.core.meshing.warm`) for s, h_min and D* at
  ±20 %: seconds to the first landed pass, to the final mesh and to the gauges, and the gauges
  against a cold run of the same values;
* with ``--fine``: ``meshviz mesh --preset fine`` end to end on the local Dask cluster, with its
  peak memory (the process tree's summed RSS, sampled).

Nothing here is a test: the machines are shared and noisy; read the ratios.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # tests.machine, run from anywhere

# the yardstick's problem, written once
from tests.machine import metric as _metric
from tests.machine import square as _square


# ------------------------------------------------------------------ the yardstick (same problem)
def _mmg(P, T, M):
    import mmgpy

    m = mmgpy.MmgMesh2D()
    m.set_mesh_size(vertices=len(P), triangles=len(T), edges=0)
    m.set_vertices(np.ascontiguousarray(P, np.float64))
    m.set_triangles(np.ascontiguousarray(T, np.int32))
    m["tensor"] = np.ascontiguousarray(M, np.float64)
    t = time.perf_counter()
    m.remesh(verbose=-1, hgrad=-1.0)
    return np.asarray(m.get_vertices()), np.asarray(m.get_triangles()), time.perf_counter() - t


def yardstick(h0: float = 0.008, repeat: int = 3) -> float:
    """Median seconds of one MMG2D pass of ~46 k triangles (the workplace yardstick's problem)."""
    ts = []
    for _ in range(repeat):
        P, T = _square(60)
        P, T, _ = _mmg(P, T, _metric(P, h0 * 4))
        P, T, dt = _mmg(P, T, _metric(P, h0))
        ts.append(dt)
    return statistics.median(ts)


# ------------------------------------------------------------------ the machine
def machine() -> dict:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        commit += " (with uncommitted changes)" if dirty else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "commit": commit, "load": " ".join(f"{x:.2f}" for x in os.getloadavg())}


# ------------------------------------------------------------------ measurements
def _cli(args, repeat=1, out=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    ts, peak = [], 0.0
    for _ in range(repeat):
        t = time.perf_counter()
        p = subprocess.Popen([sys.executable, "-m", "meshviz", *args], stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
        peak = max(peak, _watch_rss(p))
        _, err = p.communicate()
        if p.returncode:
            raise SystemExit(f"meshviz {' '.join(args)} failed: {err.strip().splitlines()[-1:]}")
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), peak


def _gauges(out) -> str:
    """Elements and the mean β and γ against the paper's metric, from a run's report.json."""
    r = json.loads((Path(out) / "report.json").read_text())
    g = r["gauges"]["paper"]
    return f"{r['counts']['elements']:,}, {g['beta']['mean']:.4f}, {g['gamma']['mean']:.4f}"


def _watch_rss(p) -> float:
    """Peak summed RSS (GB) of ``p`` and its children, sampled every 0.2 s until it ends."""
    try:
        import psutil
    except ImportError:
        p.wait()
        return float("nan")
    peak = 0.0
    try:
        proc = psutil.Process(p.pid)
        while p.poll() is None:
            try:
                rss = proc.memory_info().rss + sum(c.memory_info().rss for c in proc.children(recursive=True))
                peak = max(peak, rss / 1e9)
            except psutil.Error:
                pass
            time.sleep(0.2)
    except psutil.Error:
        pass
    return peak


def warm_rows(with_quality: bool = True) -> list[dict]:
    """A warm remesh of coarse for each slider at ±20 %, beside a cold run of the same values."""
    from meshviz.core import COARSE, default_asset_path, load
    from meshviz.core.pipeline import iter_run, prepare
    from meshviz.core.progress import ColdStart, MeshLanded, drain
    from meshviz.core.remesh import iter_warm

    prepared = prepare(load(default_asset_path()), COARSE)
    base = drain(iter_run(prepared, COARSE))
    rows = []
    steps = [("s", 0.8), ("s", 1.2), ("h_min", 0.8), ("h_min", 1.2), ("D_star", 0.8), ("D_star", 1.2)]
    for name, f in steps:
        mp = dataclasses.replace(COARSE.metric, **{name: getattr(COARSE.metric, name) * f})
        params = dataclasses.replace(COARSE, metric=mp)
        marks = {}
        t0 = time.perf_counter()

        def seen(p):
            if isinstance(p, MeshLanded):
                marks.setdefault("first", time.perf_counter() - t0)
                if p.final:
                    marks["final"] = time.perf_counter() - t0
            if isinstance(p, ColdStart):
                marks["cold"] = p.reason

        r = drain(iter_warm(base, params), seen)
        row = {"step": f"{name} ×{f:g}", "first_pass_s": marks.get("first"), "final_mesh_s": marks.get("final"),
               "gauges_s": time.perf_counter() - t0, "cold_fallback": marks.get("cold"),
               "elements": r.mesh.n_elements, "beta": float(r.quality.beta.mean()),
               "gamma": float(r.quality.gamma.mean())}
        if with_quality:
            tc = time.perf_counter()
            cold = drain(iter_run(prepared, params))
            row.update(cold_s=time.perf_counter() - tc, cold_elements=cold.mesh.n_elements,
                       cold_beta=float(cold.quality.beta.mean()), cold_gamma=float(cold.quality.gamma.mean()),
                       regions={w["name"]: [w["mesh"].get("h_perp_min_km"), w["mesh"].get("r_p99"),
                                            c["mesh"].get("h_perp_min_km"), c["mesh"].get("r_p99")]
                                for w, c in zip(r.anisotropy, cold.anisotropy)})
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each short measurement (median)")
    ap.add_argument("--warm", action="store_true", help="also time warm remeshes of coarse")
    ap.add_argument("--fine", action="store_true", help="also run the fine preset (minutes)")
    ap.add_argument("--markdown", metavar="FILE", help="also write the table to FILE")
    a = ap.parse_args(argv)
    info = machine()
    print(f"machine: {info['cpu']}, {info['cores']} cores, Python {info['python']}; load {info['load']}")
    print(f"date: {info['date']}; commit: {info['commit']}")
    y0 = yardstick(repeat=a.repeat)
    print(f"yardstick (one MMG2D pass, ~46 k triangles): {y0:.2f} s", flush=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for label, args, rep in (("meshviz --version", ["--version"], a.repeat),
                                 ("meshviz --help", ["--help"], a.repeat),
                                 ("mesh --preset coarse, end to end", ["mesh", "--preset", "coarse", "--quiet",
                                                                      "--out", f"{tmp}/coarse"], a.repeat)):
            t, peak = _cli(args, rep)
            rows.append((label, t, peak, _gauges(f"{tmp}/coarse") if "coarse" in label else ""))
            print(f"{label}: {t:.2f} s {rows[-1][3]}", flush=True)
        if a.fine:
            t, peak = _cli(["mesh", "--preset", "fine", "--quiet", "--out", f"{tmp}/fine"], 1)
            rows.append(("mesh --preset fine, end to end (tiles on the local Dask cluster)", t, peak,
                         _gauges(f"{tmp}/fine")))
            print(f"fine: {t:.1f} s, peak {peak:.2f} GB {rows[-1][3]}", flush=True)
    warm = warm_rows() if a.warm else []
    y1 = yardstick(repeat=a.repeat)
    y = statistics.median([y0, y1])
    lines = [f"Measured {info['date']} on {info['cpu']} ({info['cores']} cores, Python {info['python']}), "
             f"commit {info['commit']}, load average at the start {info['load']}. Yardstick (one bare "
             f"MMG2D pass of ~46 k triangles): {y0:.2f} s before, {y1:.2f} s after.", "",
             "| what | seconds | × yardstick | peak memory | elements, β, γ (paper's metric) |",
             "|---|---:|---:|---:|---|"]
    for label, t, peak, g in rows:
        lines.append(f"| {label} | {t:.2f} | {t / y:.1f} | {peak:.2f} GB | {g} |")
    if warm:
        lines += ["", "Warm remesh of coarse (from the coarse mesh; gauges against the paper's metric of "
                  "the new values, beside a cold run of them):", "",
                  "| step | first pass s (×) | final mesh s (×) | with gauges s (×) | cold s (×) | "
                  "elements warm / cold | β warm − cold | γ warm − cold |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in warm:
            def fmt(v):
                return "—" if v is None else f"{v:.2f} ({v / y:.1f})"
            lines.append(
                f"| {r['step']} | {fmt(r['first_pass_s'])} | {fmt(r['final_mesh_s'])} | {fmt(r['gauges_s'])} | "
                f"{fmt(r.get('cold_s'))} | {r['elements']:,} / {r.get('cold_elements', 0):,} | "
                f"{r['beta'] - r.get('cold_beta', np.nan):+.4f} | {r['gamma'] - r.get('cold_gamma', np.nan):+.4f} |"
                + (f" cold fallback: {r['cold_fallback']}" if r["cold_fallback"] else ""))
    text = "\n".join(lines)
    print("\n" + text)
    if a.markdown:
        Path(a.markdown).write_text(text + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
