"""Why two machines give two coarse meshes, and how far apart they can be.

Usage::

    .venv/bin/python benchmarks/spread.py [--ulps 6] [--json spread.json]

Runs Table 1's coarse column (in fresh processes, so that environment variables apply) and
compares, bit for bit, the metric handed to MMG2D (a SHA-1 of the tensor at every node of the
projected grid) and the mesh (a SHA-1 of points and triangles), under:

1. the defaults, twice (a run is repeatable on one machine);
2. ``NPY_DISABLE_CPU_FEATURES=X86_V3``: numpy's AVX2 / FMA kernels switched off (what a CPU
   without them would dispatch; numpy dispatches AVX-512 kernels where a CPU has them, as the
   other machine may);
3. ``OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1`` and ``OPENBLAS_NUM_THREADS=2``;
4. MMG2D on bit-identical input, twice in two fresh processes (the first metric pass's input
   recorded from run 1);
5. the metric handed to MMG2D multiplied by (1 + k·2⁻⁵²), k = 1 … ``--ulps``: a change in the
   last bit, as a different libm, PROJ build or SIMD kernel makes. The spread of the figures
   over these runs is the spread to expect between machines.

Prints one line per run (counts, β, γ, poor elements: β < 0.5, < 0.3 and the worst β; elements
with an edge under 0.3 × the smallest h⊥ asked at their vertices and with an aspect above 20;
flips / moves, Hebridean h⊥ min, HC max,
rx0 max, the two hashes) and the spread, stamped with the machine, date and commit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import pickle
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one_run(ulps: int, record: str | None) -> dict:
    """Table 1's coarse run in this process (the metric perturbed by ``ulps`` last bits);
    figures and hashes as a dict."""
    import numpy as np

    from meshviz.core.inputs.bathymetry import default_asset_path, load
    from meshviz.core.meshing import passes
    from meshviz.core.metric.paper import MetricField
    from meshviz.core.params import COARSE
    from meshviz.core.pipeline import iter_run, prepare
    from meshviz.core.progress import drain

    if ulps:
        plain = MetricField.tensor_at
        factor = 1.0 + ulps * 2.0**-52
        MetricField.tensor_at = lambda self, xy: plain(self, xy) * factor
    if record:
        real = passes.mmg_pass

        def recording(*args, **kw):
            # each pass runs in a forked child: the file, not a counter, says whether the first
            # metric pass (the seeding pass's tensor is one constant, isotropic) was recorded
            if len(args) > 1 and np.ptp(args[1][:, 0]) > 0 and not Path(record).exists():
                Path(record).write_bytes(pickle.dumps((args, kw)))
            return real(*args, **kw)

        passes.mmg_pass = recording
    prepared = prepare(load(default_asset_path()), COARSE)
    metric = prepared.metric(COARSE.metric)
    g = metric.grid
    X, Y = np.meshgrid(g.x, g.y)
    tensor = metric.tensor_at(np.column_stack([X.ravel(), Y.ravel()]))
    r = drain(iter_run(prepared, COARSE))
    m, q = r.mesh, r.quality.summary()
    heb = next(a for a in r.anisotropy if a["name"] == "hebridean-slope")["mesh"]
    # tests/core/test_acceptance.py's two-sided bounds, per region (the seamount alone excluded)
    regions = [a for a in r.anisotropy if a["name"] != "anton-dohrn-seamount" and a["mesh"].get("count")]
    r_over = max(a["mesh"]["r_p99"] / a["metric"]["r_p99"] for a in regions)
    h_under = min(a["mesh"]["h_perp_min_km"] / a["metric"]["h_perp_min_km"] for a in regions)
    # issue 25's tail figures: worst β, elements with an edge under 0.3 × the smallest h⊥ asked
    # at their vertices (pyproj's geodesic lengths), Euclidean aspect above 20 (true metres)
    import pyproj

    from meshviz.core.gauges.anisotropy import element_sizes

    t = m.triangles
    a, b = t.ravel(), np.roll(t, -1, axis=1).ravel()
    ll = m.lonlat
    edge = pyproj.Geod(ellps="WGS84").inv(ll[a, 0], ll[a, 1], ll[b, 0], ll[b, 1])[2].reshape(-1, 3)
    short = edge.min(axis=1) < 0.3 * metric.at(m.points).h_perp[t].min(axis=1)
    aspect = element_sizes(m.points, t, g.sample(m.points[t].mean(axis=1))[2])[2]
    beta = r.quality.beta
    return {"vertices": m.n_vertices, "elements": m.n_elements, "edges": len(r.quality.edges),
            "beta": q["beta"]["mean"], "gamma": q["gamma"]["mean"], "beta_below_0.5": q["beta"]["below_0.5"],
            "worst_beta": float(beta.min()), "beta_below_0.3": int((beta < 0.3).sum()),
            "short_edge_elements": int(short.sum()), "aspect_above_20": int((aspect > 20).sum()),
            "flips": r.meshed.optimised["flips"], "moves": r.meshed.optimised["moves"],
            "hebridean_h_perp_min_km": heb["h_perp_min_km"], "hebridean_r_p99": heb["r_p99"],
            "hc_max": r.hydrostatic["hc_max"], "rx0_max": r.hydrostatic["rx0_max"],
            "worst_r_p99_over_metric": r_over, "worst_h_perp_min_over_metric": h_under,
            "coast_max_deviation": r.meshed.coast_fit["max_deviation"],
            "metric_sha1": hashlib.sha1(np.ascontiguousarray(tensor).tobytes()).hexdigest()[:12],
            "mesh_sha1": hashlib.sha1(m.points.tobytes() + m.triangles.tobytes()).hexdigest()[:12]}


def mmg_once(path: str) -> str:
    """MMG2D on the recorded input; SHA-1 of its output."""
    import numpy as np

    from meshviz.core.meshing.mmg import mmg_pass

    args, kw = pickle.loads(Path(path).read_bytes())
    out = mmg_pass(*args, **kw)
    arrays = (out.points, out.triangles, out.edges, out.tags)
    return hashlib.sha1(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest()[:12]


def child(argv: list[str], env: dict | None = None) -> dict:
    e = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    e.update(env or {})
    out = subprocess.run([sys.executable, __file__, *argv], cwd=ROOT, env=e, capture_output=True,
                         text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


FIGURES = ("vertices", "elements", "edges", "beta", "gamma", "beta_below_0.5", "beta_below_0.3", "worst_beta",
           "short_edge_elements", "aspect_above_20", "flips", "moves",
           "hebridean_h_perp_min_km", "hebridean_r_p99", "hc_max", "rx0_max",
           "worst_r_p99_over_metric", "worst_h_perp_min_over_metric", "coast_max_deviation")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ulps", type=int, default=6, help="perturbed runs (k = 1 … ULPS)")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--_run", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--_record", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--_mmg", default=None, help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a._run is not None:
        print(json.dumps(one_run(a._run, a._record)))
        return 0
    if a._mmg:
        print(json.dumps({"sha1": mmg_once(a._mmg)}))
        return 0

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from figures import machine

    info = machine()
    print(f"spread: {info['date']}, commit {info['commit']}; {info['cpu']}, {info['cores']} cores; numpy "
          f"{info['numpy']} SIMD {','.join(info['simd'].get('found', []))}; mmgpy {info['mmgpy']}; "
          f"load {info['load_average'][0]}", flush=True)
    rec = Path(tempfile.mkdtemp(prefix="meshviz-spread-")) / "pass1.pickle"
    runs = [("defaults", {}, 0, str(rec)), ("defaults again", {}, 0, None),
            ("NPY_DISABLE_CPU_FEATURES=X86_V3", {"NPY_DISABLE_CPU_FEATURES": "X86_V3"}, 0, None),
            ("OMP/OPENBLAS_NUM_THREADS=1", {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}, 0, None),
            ("OPENBLAS_NUM_THREADS=2", {"OPENBLAS_NUM_THREADS": "2"}, 0, None)]
    runs += [(f"metric × (1 + {k}·2⁻⁵²)", {}, k, None) for k in range(1, a.ulps + 1)]
    rows = []
    for label, env, k, record in runs:
        argv = ["--_run", str(k)] + (["--_record", record] if record else [])
        r = child(argv, env)
        rows.append({"run": label, **r})
        print(f"  {label:<34} {r['vertices']:,} / {r['elements']:,} / {r['edges']:,}  beta {r['beta']:.4f}  "
              f"gamma {r['gamma']:.4f}  <0.5 {r['beta_below_0.5']}  <0.3 {r['beta_below_0.3']}  "
              f"worst {r['worst_beta']:.3f}  short {r['short_edge_elements']}  r>20 {r['aspect_above_20']}  "
              f"flips/moves {r['flips']}/{r['moves']}  "
              f"Heb h⊥ {r['hebridean_h_perp_min_km']:.2f} km r99 {r['hebridean_r_p99']:.1f}  "
              f"HC max {r['hc_max']:.2f}  rx0 max {r['rx0_max']:.2f}  regions r99/metric ≤ "
              f"{r['worst_r_p99_over_metric']:.2f}, h⊥min/metric ≥ {r['worst_h_perp_min_over_metric']:.2f}  "
              f"metric {r['metric_sha1']}  mesh {r['mesh_sha1']}",
              flush=True)
    mmg = [child(["--_mmg", str(rec)])["sha1"] for _ in range(2)]
    print(f"  MMG2D on the recorded input of pass 1, two fresh processes: {mmg[0]} / {mmg[1]} "
          f"({'identical' if mmg[0] == mmg[1] else 'DIFFERENT'})")
    base = rows[0]
    same = [r["run"] for r in rows[1:5] if r["mesh_sha1"] == base["mesh_sha1"]]
    print(f"  same mesh as the defaults: {', '.join(same) or 'none'}")
    pert = [r for r in rows if r["run"].startswith("metric ×")] + [base]
    print(f"spread over the defaults and {len(pert) - 1} last-bit perturbations of the metric:")
    for f in FIGURES:
        v = [r[f] for r in pert]
        fmt = "{:,.0f}" if isinstance(v[0], int) else "{:.4f}"
        print(f"  {f:<24} {fmt.format(min(v))} – {fmt.format(max(v))}")
    if a.json:
        a.json.write_text(json.dumps({"machine": info, "runs": rows, "mmg_repeat": mmg}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
