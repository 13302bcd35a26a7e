"""Time the whole job on the bundled asset and compare it with one bare MMG2D pass.

Usage: python benchmarks/bench_pipeline.py [--preset coarse|fine] [--repeat N]

Prints each step's wall time, the end-to-end time (load → mesh → gauges → three files), the
time of one bare MMG2D pass over the final mesh with its metric (the least any MMG-based
pipeline can spend at that size), their ratio, and the peak resident memory of this process.
Run each preset in its own process so peak memory is the preset's own.
"""

from __future__ import annotations

import argparse
import platform
import resource
import statistics
import tempfile
import time
from pathlib import Path

import mmgpy
import numpy as np

from meshviz.core.inputs.bathymetry import default_asset_path, load
from meshviz.core.io import write_mesh
from meshviz.core.mesh import MeshArrays
from meshviz.core.meshing.mmg import mmg_pass
from meshviz.core.params import PRESETS
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


def one_run(preset: str, out: Path) -> dict:
    params = PRESETS[preset]
    t = {}
    t0 = time.perf_counter()
    bathy = load(default_asset_path())
    t["load"] = time.perf_counter() - t0
    prepared = prepare(bathy, params)
    t["prepare"] = time.perf_counter() - t0 - t["load"]
    result = drain(iter_run(prepared, params))
    t1 = time.perf_counter()
    m = result.mesh
    tensor = result.metric.tensor_at(m.points)
    for suffix in (".nc", ".msh", ".vtu"):
        write_mesh(out / f"mesh{suffix}", m, node_data={"metric": tensor}, face_data={"beta": result.quality.beta})
    t2 = time.perf_counter()
    t["write"] = t2 - t1
    t["end_to_end"] = t2 - t0
    ms = result.meshed.seconds
    t["boundary"] = ms["boundary"]
    t["passes"] = [round(p["mmg_seconds"], 3) for p in result.meshed.passes]
    t["quality"] = result.seconds["quality"]
    # one bare MMG2D pass at the final size: remesh the final mesh with its own metric
    tb = time.perf_counter()
    mmg_pass(MeshArrays.of(m), tensor, params.mesher.hgrad)
    t["bare_mmg_pass"] = time.perf_counter() - tb
    t["vertices"], t["elements"] = m.n_vertices, m.n_elements
    s = result.quality.summary()
    t["beta"], t["gamma"] = s["beta"]["mean"], s["gamma"]["mean"]
    return t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse", choices=sorted(PRESETS))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
          f"{platform.python_version()}, numpy {np.__version__}, mmgpy {mmgpy.__version__}")
    runs = []
    with tempfile.TemporaryDirectory() as d:
        for i in range(a.repeat):
            r = one_run(a.preset, Path(d))
            runs.append(r)
            print(f"run {i + 1}: " + ", ".join(
                f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()))
    e2e = statistics.median(r["end_to_end"] for r in runs)
    bare = statistics.median(r["bare_mmg_pass"] for r in runs)
    print(f"\n{a.preset}: {runs[-1]['vertices']} vertices, {runs[-1]['elements']} elements; "
          f"end-to-end median {e2e:.2f} s; one bare MMG2D pass {bare:.2f} s; ratio {e2e / bare:.2f}×; "
          f"peak RSS {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
