"""Seams and fidelity: a tiled mesh against the one-tile mesh of the same input.

Usage: python benchmarks/bench_seams.py [--preset coarse] [--bbox W E S N] [--tiles K] [--workers N]

Meshes once in one tile and once in K tiles, and prints counts, β and γ of both, and the seam
measure of :func:`meshviz.core.meshing.tiling.seam_gauges` (elements within 2h of a round-1 cut vs the
rest) for the tiled mesh **and for the one-tile mesh over the same zones**, which separates an
effect of the cuts from the kind of water the cuts run through.
"""

from __future__ import annotations

import argparse
import time

from meshviz.core.inputs.bathymetry import default_asset_path, load
from meshviz.core.meshing.tiling import TilingParams, seam_gauges
from meshviz.core.params import PRESETS
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="coarse")
    ap.add_argument("--bbox", nargs=4, type=float, default=None)
    ap.add_argument("--tiles", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    params = PRESETS[a.preset]
    prepared = prepare(load(default_asset_path(), a.bbox), params)
    t0 = time.perf_counter()
    one = drain(iter_run(prepared, params, tiling=TilingParams(tiles=1)))
    t1 = time.perf_counter()
    tiled = drain(iter_run(prepared, params, tiling=TilingParams(tiles=a.tiles, workers=a.workers)))
    t2 = time.perf_counter()
    q1, qt = one.quality.summary(), tiled.quality.summary()
    control = seam_gauges(one.mesh, one.metric, one.quality.beta, one.quality.gamma, one.quality.edges,
                          tiled.meshed.cuts)
    print(f"{a.preset} {a.bbox or 'whole box'}: one tile {t1 - t0:.1f} s, {a.tiles} tiles on {a.workers} workers "
          f"{t2 - t1:.1f} s (mesh + gauges)")
    for name, r, q in (("one tile", one, q1), ("tiled", tiled, qt)):
        print(f"  {name:>8}: {r.mesh.n_vertices:,} vertices, {r.mesh.n_elements:,} elements, "
              f"beta {q['beta']['mean']:.4f}, gamma {q['gamma']['mean']:.4f}")
    print(f"  counts tiled/one {tiled.mesh.n_elements / one.mesh.n_elements - 1:+.2%}; "
          f"beta {qt['beta']['mean'] - q1['beta']['mean']:+.4f}, gamma {qt['gamma']['mean'] - q1['gamma']['mean']:+.4f}")
    for name, s in (("tiled", tiled.seams), ("one-tile control", control)):
        print(f"  seams {name:>16}: near {s['elements_near']:,} elements: beta {s['beta_near']:.4f} vs rest "
              f"{s['beta_far']:.4f} ({s['beta_difference']:+.4f}; interior rest {s['beta_far_interior']:.4f}, "
              f"{s['beta_difference_interior']:+.4f}); gamma {s['gamma_near']:.4f} vs {s['gamma_far']:.4f} "
              f"({s['gamma_difference']:+.4f})")


if __name__ == "__main__":
    main()
