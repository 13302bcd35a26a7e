"""How far a metric-conforming mesh's elements spread about the anisotropy asked, on a uniform metric.

Usage::

    .venv/bin/python benchmarks/uniform_spread.py

MMG2D meshes the unit square to a *constant* tensor (h∥ along 0.5 rad, h⊥ = h∥ / r) with no
gradation, from a 60 × 60 grid; each element's implied metric (the tensor in which its three
edges have unit length, :func:`meshviz.core.gauges.anisotropy.implied_metric`) gives its realised
r and h⊥. Since the metric asked is the same everywhere, every departure from it is the mesher's
spread: an element that is not equilateral in the metric has an implied r up to √3 × off the
asked one (a right isosceles triangle in the metric: √3). The elements with centroids more than
0.1 from the square's sides count. Prints, for r = 3, 5, 10 and three sizes, β (eq. 8) in the
constant metric, and the realised r ÷ the asked r (p1, p50, p90, p99, max), h⊥ min ÷ the asked
h⊥, and the share of elements beyond 1.2 × the asked r, stamped with the machine, date and commit.

This is the scale against which the slope's "anisotropy exceeded" figures are read: the
acceptance bound r p99 ≤ 1.2 × the metric's r p99 (tests/core/test_acceptance.py) holds on
coarse, whose elements straddle a slope narrower than they are and average its anisotropy down;
on fine the elements resolve the slope and their r spreads about the cap as here.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.figures import machine  # noqa: E402
from meshviz.core.gauges.anisotropy import element_sizes  # noqa: E402
from meshviz.core.gauges.quality import shape_gauge  # noqa: E402
from tests.machine import square  # noqa: E402  (the yardstick's unit square, two triangles a cell)

THETA = 0.5  # rad, the direction of h∥


def tensor(h_par: float, h_perp: float) -> np.ndarray:
    """(2, 2) SPD tensor with sizes h_par along THETA and h_perp across."""
    v = np.array([np.cos(THETA), np.sin(THETA)])
    n = np.array([-v[1], v[0]])
    return np.outer(v, v) / h_par**2 + np.outer(n, n) / h_perp**2


def mmg(P, T, M):
    import mmgpy

    m = mmgpy.MmgMesh2D()
    m.set_mesh_size(vertices=len(P), triangles=len(T), edges=0)
    m.set_vertices(np.ascontiguousarray(P, np.float64))
    m.set_triangles(np.ascontiguousarray(T, np.int32))
    m["tensor"] = np.ascontiguousarray(np.tile([M[0, 0], M[0, 1], M[1, 1]], (len(P), 1)), np.float64)
    m.remesh(verbose=-1, hgrad=-1.0)
    T = np.asarray(m.get_triangles())
    return np.asarray(m.get_vertices()), T - T.min()  # mmgpy's triangles may come 1-based


def one(r: float, h_par: float) -> dict:
    M = tensor(h_par, h_par / r)
    P, T = mmg(*square(60), M)
    c = P[T].mean(axis=1)
    inner = (c.min(axis=1) > 0.1) & (c.max(axis=1) < 0.9)
    T = T[inner]
    L = np.linalg.cholesky(M).T  # lengths in the constant metric: |L (q − p)|
    Q = P @ L.T
    b = np.stack([np.linalg.norm(Q[T[:, (k + 1) % 3]] - Q[T[:, k]], axis=1) for k in range(3)], axis=1)
    _, h_perp, rr = element_sizes(P, T)
    q = np.percentile(rr, [1, 50, 90, 99]) / r
    return {"elements": len(T), "beta": float(shape_gauge(b).mean()), "r_ratio_p1_p50_p90_p99": q.tolist(),
            "r_ratio_max": float(rr.max() / r), "h_perp_min_ratio": float(h_perp.min() / (h_par / r)),
            "beyond_1.2": float((rr > 1.2 * r).mean())}


def main() -> int:
    info = machine()
    print(f"uniform_spread: {info['date']}, commit {info['commit']}; {info['cpu']}, {info['cores']} cores; "
          f"mmgpy {info['mmgpy']}")
    print("  r  h∥    elements  β      realised r ÷ asked: p1   p50  p90  p99  max   h⊥ min ÷ asked  > 1.2 × r")
    for r in (3.0, 5.0, 10.0):
        for h_par in (0.05, 0.03, 0.02):
            x = one(r, h_par)
            p1, p50, p90, p99 = x["r_ratio_p1_p50_p90_p99"]
            print(f"  {r:>2g}  {h_par:<5g} {x['elements']:>8,}  {x['beta']:.3f}  {p1:20.2f} {p50:4.2f} {p90:4.2f} "
                  f"{p99:4.2f} {x['r_ratio_max']:4.2f}   {x['h_perp_min_ratio']:.2f}            {x['beyond_1.2']:.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
