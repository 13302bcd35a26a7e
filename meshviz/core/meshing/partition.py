"""Recursive coordinate bisection: weighted points into boxes of equal weight, elements into parts.

Tiling cuts the sea along these boxes (:mod:`meshviz.core.meshing.tiling.tiles`); a split pass and the
migration rounds cut a mesh's elements into parts of equal count (:func:`split_elements`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Cut:
    """A straight cut ``axis`` = ``at`` (0: x, 1: y) spanning [lo, hi] on the other axis."""

    axis: int
    at: float
    lo: float
    hi: float

    def segment(self) -> np.ndarray:
        a = [[self.at, self.lo], [self.at, self.hi]] if self.axis == 0 else [[self.lo, self.at], [self.hi, self.at]]
        return np.asarray(a, float)


def bisect(xy: np.ndarray, w: np.ndarray, k: int, box, tol: float = 0.005, cost=None):
    """Recursive coordinate bisection of weighted points into ``k`` boxes of equal weight.

    Parameters
    ----------
    xy : (n, 2) float, w : (n,) float
        Points (grid nodes) and their weights (predicted elements).
    box : (x0, x1, y0, y1)
    tol : float
        Each split may move within ±tol of its weight fraction to a cheaper cut. The errors
        compound over the log2(k) levels, so the window is kept small (docs/performance.md,
        "Constants and the measurements behind them").
    cost : (n,) float or None
        Per point, the predicted edges a cut through it crosses (√ density); the split minimises
        the sum over the points nearest the cut line.

    Returns (boxes [(x0, x1, y0, y1)] in depth-first order, cuts [Cut] parents first,
    weights (k,)).
    """
    boxes, cuts, weights = [], [], []

    def rec(idx, k, box):
        if k == 1:
            boxes.append(box)
            weights.append(float(w[idx].sum()))
            return
        x0, x1, y0, y1 = box
        axis = 0 if (x1 - x0) >= (y1 - y0) else 1
        k1 = k // 2
        v = xy[idx, axis]
        order = np.argsort(v, kind="stable")
        cw = np.cumsum(w[idx][order])
        total = cw[-1] if len(cw) else 0.0
        f = k1 / k
        lo_i = int(np.searchsorted(cw, (f - tol) * total))
        hi_i = int(np.searchsorted(cw, (f + tol) * total))
        lo_i, hi_i = max(lo_i, 1), min(max(hi_i, lo_i + 1), len(order) - 1)
        vs = v[order]
        # candidate positions: midway between distinct consecutive coordinates in the window
        cand = np.unique(0.5 * (vs[lo_i - 1:hi_i] + vs[lo_i:hi_i + 1]))
        cand = cand[(cand > vs[0]) & (cand < vs[-1])] if len(vs) > 1 else cand
        if not len(cand):
            at = 0.5 * ((x0 + x1) if axis == 0 else (y0 + y1))
        elif cost is None or len(cand) == 1:
            at = float(cand[len(cand) // 2])
        else:
            step = np.min(np.diff(np.unique(vs))) if len(np.unique(vs)) > 1 else 1.0
            c = cost[idx]
            scores = [float(c[np.abs(v - a) <= 0.5 * step + 1e-9].sum()) for a in cand]
            at = float(cand[int(np.argmin(scores))])
        lo, hi = (y0, y1) if axis == 0 else (x0, x1)
        cuts.append(Cut(axis, at, lo, hi))
        left = idx[v < at]
        right = idx[v >= at]
        if axis == 0:
            rec(left, k1, (x0, at, y0, y1))
            rec(right, k - k1, (at, x1, y0, y1))
        else:
            rec(left, k1, (x0, x1, y0, at))
            rec(right, k - k1, (x0, x1, at, y1))

    rec(np.arange(len(xy)), k, tuple(float(b) for b in box))
    return boxes, cuts, np.asarray(weights)


def split_elements(points, triangles, elements: np.ndarray, k: int) -> np.ndarray:
    """Labels 0..k−1 for ``elements`` by coordinate bisection of their centroids (equal counts)."""
    c = points[triangles[elements]].mean(axis=1)
    if k <= 1 or len(elements) < 2 * k:
        return np.zeros(len(elements), np.int64)
    box = (c[:, 0].min() - 1, c[:, 0].max() + 1, c[:, 1].min() - 1, c[:, 1].max() + 1)
    boxes, _, _ = bisect(c, np.ones(len(c)), k, box, tol=0.0)
    lab = np.full(len(c), -1, np.int64)
    for i, (x0, x1, y0, y1) in enumerate(boxes):
        lab[(c[:, 0] >= x0) & (c[:, 0] < x1) & (c[:, 1] >= y0) & (c[:, 1] < y1) & (lab < 0)] = i
    lab[lab < 0] = 0
    return lab
