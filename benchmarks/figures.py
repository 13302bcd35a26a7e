"""Every figure docs/reproducing-table1.md quotes, regenerated from one run, stamped.

Usage::

    .venv/bin/python benchmarks/figures.py [--preset coarse|fine] [--no-tiled] [--tiles 8] [--json figures.json]

Runs Table 1's coarse column (or with ``--preset fine`` its fine column, in one piece as
``meshviz mesh --preset fine --tiles 1`` meshes it) on the bundled asset in process, as
``meshviz mesh --preset coarse`` does (one MMG2D mesh, then the flips and moves; both are measured, so the
"MMG2D's mesh / after flips and moves" columns come from the same MMG2D mesh), and a tiled
run of the same input (8 tiles on one worker), and prints:

- Table 1: vertices, elements, edges; β, γ (mean / median), worst β, β p1 / p5 / median,
  elements with β < 0.5, edges in [1/√2, √2], islands, sea area, uniform squares, the density
  integral's prediction, the coast's max deviation / bound;
- the optimisation: β / γ, β < 0.5 / < 0.3 / = 0 (triangle inequality broken), band share,
  slope elements with r > 12, slope h⊥ / the metric's h⊥ at the centroid (p1 / p5 / median),
  Hebridean slope h⊥ min / r p99, flips / moves / vertices moved;
- the slope regions: elements, h⊥ min and p5, r p90 and p99, with the metric's own;
- hydrostatic consistency per depth band: elements, HC ≤ s, ≤ 2s, HC p99 / max, rx0 p99 / max;
- the tiled run: elements against one tile, β, γ, and the seam gauges near the cuts.

Each block is stamped with the CPU model, cores, numpy's SIMD dispatch (MMG2D's mesh depends
on the last bits of the metric: see docs/testing.md, "Figures that depend on the machine"),
the date and the commit. Wall time on a quiet 2-core machine: about a minute (fine, without
the tiled run: about half an hour and 10 GB).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import subprocess
import time
from pathlib import Path

import numpy as np

from meshviz.core.gauges import hydrostatic
from meshviz.core.gauges.anisotropy import element_sizes, region_table
from meshviz.core.gauges.quality import assess
from meshviz.core.inputs.bathymetry import default_asset_path, load
from meshviz.core.meshing.mesher import iter_mesh
from meshviz.core.meshing.tiling import TilingParams, seam_gauges
from meshviz.core.params import COARSE, FINE, TABLE1
from meshviz.core.pipeline import iter_optimised, prepare, targets
from meshviz.core.progress import drain

ROOT = Path(__file__).resolve().parents[1]


def machine() -> dict:
    """CPU model, cores, numpy and its SIMD dispatch, MMG's version, date, commit, load."""
    cpu = platform.processor()
    if Path("/proc/cpuinfo").exists():
        cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                    if ln.startswith("model name")), cpu)
    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
        simd = {"found": [f for f in __cpu_dispatch__ if __cpu_features__.get(f)],
                "disabled_by_env": os.environ.get("NPY_DISABLE_CPU_FEATURES", "")}
    except ImportError:  # numpy < 2
        simd = {}

    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True).stdout.strip()

    import mmgpy

    return {"cpu": cpu, "cores": os.cpu_count(), "numpy": np.__version__, "simd": simd,
            "mmgpy": getattr(mmgpy, "__version__", "?"),
            "date": dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "commit": git("rev-parse", "--short", "HEAD") + ("-dirty" if git("status", "--porcelain", "meshviz") else ""),
            "load_average": [round(x, 1) for x in os.getloadavg()]}


def slope_ratio(mesh, metric, grid) -> dict:
    """Slope elements (centroid depth 200–2500 m): r > 12, and h⊥ / the metric's h⊥ there."""
    c = mesh.points[mesh.triangles].mean(axis=1)
    want = metric.at(c)
    slope = (want.depth >= 200) & (want.depth < 2500)
    _, h, r = element_sizes(mesh.points, mesh.triangles, grid.sample(c)[2])
    ratio = h[slope] / want.h_perp[slope]
    return {"slope_elements": int(slope.sum()), "r_above_12": int((r[slope] > 12).sum()),
            "h_perp_ratio_p1_p5_p50": [float(x) for x in np.percentile(ratio, [1, 5, 50])]}


def gauges(mesh, metric, prepared, params) -> dict:
    q = assess(mesh, metric, "paper")
    s = q.summary()
    depth = prepared.grid.sample(mesh.points)[0]
    return {"vertices": mesh.n_vertices, "elements": mesh.n_elements, "edges": len(q.edges),
            "beta": s["beta"], "gamma": s["gamma"], "band": s["edges_in_unit_band"],
            "beta_below": {"0.5": int((q.beta < 0.5).sum()), "0.3": int((q.beta < 0.3).sum()),
                           "0 (triangle inequality)": int((q.beta == 0).sum())},
            "regions": region_table(mesh, metric), "slope": slope_ratio(mesh, metric, prepared.grid),
            "hydrostatic": hydrostatic.summary(mesh.triangles, depth, params.metric.s, params.metric.depth_min),
            "_quality": q}


def one_tile(prepared, params) -> dict:
    metric = prepared.metric(params.metric)
    domain = prepared.domain(params.metric)
    t0 = time.perf_counter()
    meshed = drain(iter_mesh(domain, metric, params.mesher))
    t1 = time.perf_counter()
    # the optimiser and the patches meshed again, as meshviz mesh runs them
    final = drain(iter_optimised(prepared, params, targets(prepared, params), meshed))
    opt, info = final.mesh, final.optimised
    t2 = time.perf_counter()
    return {"metric": metric, "domain": domain, "meshed": final, "optimised_mesh": opt,
            "mmg": gauges(meshed.mesh, metric, prepared, params),
            "opt": gauges(opt, metric, prepared, params), "work": info,
            "seconds": {"mmg2d": t1 - t0, "optimise": t2 - t1},
            "predicted": prepared.predicted_elements(params.metric)}


def tiled(prepared, params, tiles: int, one: dict) -> dict:
    metric = one["metric"]
    from meshviz.core.meshing.tiling.run import iter_tiled_mesh

    meshed = drain(iter_tiled_mesh(one["domain"], metric, params.mesher, TilingParams(tiles=tiles, workers=1),
                                   tiles))
    final = drain(iter_optimised(prepared, params, targets(prepared, params), meshed))
    opt, info = final.mesh, final.optimised
    g = gauges(opt, metric, prepared, params)
    q = g.pop("_quality")
    seams = seam_gauges(opt, metric, q.beta, q.gamma, q.edges, meshed.cuts)
    q1 = one["opt"]["_quality"]
    control = seam_gauges(one["optimised_mesh"], metric, q1.beta, q1.gamma, q1.edges, meshed.cuts)
    return {"tiles": tiles, "gauges": g, "seams": seams, "one_tile_control": control, "work": info,
            "tiling": meshed.tiling}


def fmt_table1(r: dict, prepared, name: str, params) -> list[str]:
    o = r["opt"]
    b, gm = o["beta"], o["gamma"]
    t = TABLE1[name]
    fit = r["meshed"].coast_fit or {}
    dom = r["domain"]
    return [
        f"Table 1, {name} (Table 1 / meshviz):",
        *(f"  {k:<9} {t[k]:>7,} / {o[k]:>7,} ({o[k] / t[k] - 1:+.1%})" for k in ("vertices", "elements", "edges")),
        f"  beta      {t['beta']} / {b['mean']:.3f};  gamma {t['gamma']} / {gm['mean']:.3f} (median {gm['p50']:.3f})",
        f"  worst beta {b['min']:.3f}; p1 / p5 / median {b['p1']:.2f} / {b['p5']:.2f} / {b['p50']:.2f}",
        f"  beta < 0.5: {o['beta_below']['0.5']:,} ({o['beta_below']['0.5'] / o['elements']:.1%}); "
        f"edges in [1/√2, √2]: {o['band']:.1%}",
        f"  islands {len(dom.islands)}; sea area {dom.area / 1e12:.3f}·10⁶ km²; uniform squares of side h_min "
        f"{dom.area / params.metric.h_min ** 2:,.0f}; predicted {r['predicted']:,} elements",
        f"  coast: max deviation {fit.get('max_deviation', float('nan')):.3f} / {params.mesher.hausdorff} "
        f"(off the isobath: {fit.get('off_isobath', '?')})",
    ]


def fmt_optimise(r: dict) -> list[str]:
    rows = []
    for label, g in (("MMG2D's mesh", r["mmg"]), ("after flips and moves", r["opt"])):
        heb = next(x for x in g["regions"] if x["name"] == "hebridean-slope")["mesh"]
        s = g["slope"]
        rows.append(f"  {label:<22} beta {g['beta']['mean']:.3f} gamma {g['gamma']['mean']:.3f}; beta < 0.5 / 0.3 / = 0: "
                    f"{g['beta_below']['0.5']:,} / {g['beta_below']['0.3']:,} / {g['beta_below']['0 (triangle inequality)']:,}; "
                    f"band {g['band']:.1%}; slope ({s['slope_elements']:,}) r > 12: {s['r_above_12']}; "
                    "h⊥/metric p1/p5/p50 " + " / ".join(f"{x:.2f}" for x in s["h_perp_ratio_p1_p5_p50"])
                    + f"; Hebridean h⊥ min {heb['h_perp_min_km']:.2f} km, r p99 {heb['r_p99']:.1f}")
    w = r["work"]
    rows.append(f"  work: {w['flips']:,} flips, {w['moves']:,} moves of {w['vertices_moved']:,} vertices; "
                f"{r['seconds']['optimise']:.1f} s (MMG2D and its passes {r['seconds']['mmg2d']:.1f} s)")
    rw = w.get("rework") or {}
    pairs = ", ".join(f"{a:.3f} -> {b:.3f}" for a, b in zip(rw.get("worst_before", []), rw.get("worst_after", [])))
    rows.append(f"  patches meshed again around elements below beta 0.3: {rw.get('patches', 0)} tried, "
                f"{rw.get('kept', 0)} kept ({rw.get('coast_free', 0)} with the coast moved), "
                f"{rw.get('refused_anisotropy', 0)} tries refused for the slope's anisotropy"
                + (f"; {rw['elements_replaced']} elements -> {rw['elements_new']}, their worst beta {pairs}"
                   if rw.get("kept") else ""))
    return ["After MMG2D, flips and vertex moves:", *rows]


def fmt_regions(g: dict, label: str) -> list[str]:
    out = [f"Slope anisotropy, {label} (mesh, the metric's own in brackets):"]
    for x in g["regions"]:
        m, w = x["mesh"], x["metric"]
        if not m.get("count"):
            out.append(f"  {x['name']:<22} no elements")
            continue
        out.append(f"  {x['name']:<22} {m['count']:>4}  h⊥ min {m['h_perp_min_km']:.2f} km ({w['h_perp_min_km']:.2f})  "
                   f"p5 {m['h_perp_p5_km']:.2f} ({w['h_perp_p5_km']:.2f})  r p90 {m['r_p90']:.1f} ({w['r_p90']:.1f})  "
                   f"p99 {m['r_p99']:.1f} ({w['r_p99']:.1f})")
    return out


def fmt_hydro(h: dict) -> list[str]:
    out = ["Hydrostatic consistency (eq. 4), by mean node depth:"]
    for b in [*h["bands"], {**h, "depth_m": ["all", None]}]:
        lo, hi = b["depth_m"]
        name = "all" if lo == "all" else (f"> {lo:g} m" if hi is None else f"{lo:g}–{hi:g} m")
        if not b.get("elements"):
            continue
        out.append(f"  {name:<12} {b['elements']:>6,}  HC ≤ s {b['share_le_s']:.1%}  ≤ 2s {b['share_le_2s']:.1%}  "
                   f"HC p99 / max {b['hc_p99']:.2f} / {b['hc_max']:.2f}  rx0 p99 / max {b['rx0_p99']:.2f} / {b['rx0_max']:.2f}")
    return out


def fmt_tiled(t: dict, one: dict) -> list[str]:
    g, o = t["gauges"], one["opt"]
    s, c = t["seams"], t["one_tile_control"]
    return [
        f"Tiled, {t['tiles']} tiles on one worker (against one tile):",
        f"  {g['elements']:,} elements ({g['elements'] / o['elements'] - 1:+.2%}), beta {g['beta']['mean']:.4f} "
        f"({g['beta']['mean'] - o['beta']['mean']:+.4f}), gamma {g['gamma']['mean']:.4f} "
        f"({g['gamma']['mean'] - o['gamma']['mean']:+.4f}); round-1 cut vertices never free: "
        f"{t['tiling'].get('cut_vertices_never_free')}",
        *(f"  seams {n:<18} near {x['elements_near']:,}: beta {x['beta_near']:.4f} vs rest {x['beta_far']:.4f} "
          f"({x['beta_difference']:+.4f}), not touching the coast {x['beta_far_interior']:.4f}; "
          f"gamma near / rest {x['gamma_near']:.4f} / {x['gamma_far']:.4f}" for n, x in (("tiled", s), ("one-tile control", c))),
    ]


def plain(x):
    """JSON-able copy (drops meshes and reports)."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items() if not k.startswith("_")}
    if isinstance(x, (list, tuple)):
        return [plain(v) for v in x]
    if isinstance(x, (np.generic,)):
        return x.item()
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", choices=("coarse", "fine"), default="coarse", help="Table 1's column")
    ap.add_argument("--no-tiled", action="store_true", help="skip the tiled run")
    ap.add_argument("--tiles", type=int, default=8)
    ap.add_argument("--json", type=Path, help="write every figure here")
    a = ap.parse_args(argv)
    info = machine()
    print(f"figures: {info['date']}, commit {info['commit']}; {info['cpu']}, {info['cores']} cores; numpy "
          f"{info['numpy']} SIMD {','.join(info['simd'].get('found', [])) or 'baseline only'}"
          f"{' (NPY_DISABLE_CPU_FEATURES=' + info['simd']['disabled_by_env'] + ')' if info['simd'].get('disabled_by_env') else ''}; "
          f"mmgpy {info['mmgpy']}; load {info['load_average'][0]}", flush=True)
    t0 = time.perf_counter()
    params = {"coarse": COARSE, "fine": FINE}[a.preset]
    prepared = prepare(load(default_asset_path()), params)
    one = one_tile(prepared, params)
    lines = fmt_table1(one, prepared, a.preset, params) + fmt_optimise(one) + fmt_regions(one["opt"], "after flips and moves")
    lines += fmt_regions(one["mmg"], "MMG2D's mesh (--no-optimise)") + fmt_hydro(one["opt"]["hydrostatic"])
    out = {"machine": info, "one_tile": {k: one[k] for k in ("mmg", "opt", "work", "seconds", "predicted")},
           "coast_fit": one["meshed"].coast_fit}
    if not a.no_tiled:
        t = tiled(prepared, params, a.tiles, one)
        lines += fmt_tiled(t, one)
        out["tiled"] = {k: t[k] for k in ("tiles", "gauges", "seams", "one_tile_control", "work", "tiling")}
    print("\n".join(lines))
    print(f"({time.perf_counter() - t0:.0f} s; load at the end {os.getloadavg()[0]:.1f})")
    if a.json:
        a.json.write_text(json.dumps(plain(out), indent=1, default=float), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
