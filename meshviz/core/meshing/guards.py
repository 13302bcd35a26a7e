"""What every local change after MMG2D must keep: the slope's anisotropy, and a gain in β.

:mod:`meshviz.core.meshing.optimise` (flips, vertex moves) and
:mod:`meshviz.core.meshing.refine` (splits, collapses) propose new triangles; a proposal is kept
only if its new triangles pass :func:`keeps_anisotropy`, so that β (eq. 8) is never bought with
slivers thinner across the slope, or longer along it, than the metric asks there.
"""

from __future__ import annotations

import numpy as np

from ..gauges.anisotropy import element_sizes
from ..metric.paper import Metric
from ..metric.tensors import quadratic_form

#: Slack on the metric's own r allowed to a new triangle (see :func:`keeps_anisotropy`).
R_SLACK = 1.2
#: A new triangle's h⊥ may fall to this fraction of the metric's h⊥ at its centroid, no lower
#: (see :func:`keeps_anisotropy`).
H_SLACK = 0.8


def anisotropy(a: np.ndarray, b: np.ndarray, c: np.ndarray, metric: Metric):
    """Realised r and h⊥ (true metres) of triangles (a, b, c), (k, 2) each (their implied
    metric in true metres), and the metric's own r and h⊥ at their centroids: four (k,)."""
    k = len(a)
    cen = (a + b + c) / 3.0
    pts = np.stack([a, b, c], axis=1).reshape(-1, 2)
    sizes_at = getattr(metric, "sizes_at", None)
    if sizes_at is not None:  # one sample of the grid for the metric's sizes and J
        want_par, want_h, jac = sizes_at(cen)
        want_r = want_par / want_h
    else:
        jac = metric.grid.sample(cen)[2]
        want = metric.at(cen)
        want_r, want_h = want.anisotropy, want.h_perp
    _, h, r = element_sizes(pts, np.arange(3 * k).reshape(k, 3), jac)
    return r, h, want_r, want_h


def _sizes(xy: np.ndarray, metric: Metric) -> tuple[np.ndarray, np.ndarray]:
    """The metric's h∥ and h⊥ at points (k, 2), true metres."""
    sizes_at = getattr(metric, "sizes_at", None)
    if sizes_at is not None:
        return sizes_at(xy)[:2]
    sample = metric.at(xy)
    return sample.h_par, sample.h_perp


def midpoint_lengths(a: np.ndarray, b: np.ndarray, metric: Metric) -> np.ndarray:
    """Metric lengths of segments a → b from the metric at their midpoints only, (k,)."""
    return np.sqrt(quadratic_form(metric.tensor_at(0.5 * (a + b)), b - a))


#: How :func:`keeps_anisotropy` reads the metric at a new triangle's vertices beside its centroid.
CENTROID, MEAN, EXTREME = "centroid", "mean", "extreme"


def keeps_anisotropy(new: tuple, old: tuple, metric: Metric, at: str = CENTROID) -> np.ndarray:
    """A new triangle may be no more elongated than the metric asks (with :data:`R_SLACK`), and
    no thinner (with :data:`H_SLACK`), unless the triangle(s) it replaces already were (``old``:
    their largest r and smallest h⊥, (k,) each): a change must not buy β with slivers thinner
    across the slope than any h⊥ asked there. Elongation alone is not enough: a move can shrink
    a triangle in both directions, r kept, h⊥ far below the metric's.

    ``new`` is (a, b, c), (k, 2) each; returns (k,) bool. What the metric asks is read at the
    centroid (``at`` :data:`CENTROID`) or, where the metric changes within a triangle (a slope
    passing through it, its centroid beside it), at the centroid and the three vertices: with
    :data:`MEAN` (flips and moves) the mean of their r and the smallest of their h⊥; with
    :data:`EXTREME` (splits and collapses, whose new triangles are made to resolve that change)
    the largest r and the smallest h⊥."""
    if at not in (CENTROID, MEAN, EXTREME):
        raise ValueError(f"keeps_anisotropy: at={at!r} is not one of {CENTROID!r}, {MEAN!r}, {EXTREME!r}")
    r, h, want_r, want_h = anisotropy(*new, metric)
    if at != CENTROID:
        rs = [want_r]
        for corner in new:
            par, perp = _sizes(corner, metric)
            rs.append(par / perp)
            want_h = np.minimum(want_h, perp)
        want_r = np.mean(rs, axis=0) if at == MEAN else np.max(rs, axis=0)
    r_old, h_old = old
    return (r <= np.maximum(R_SLACK * want_r, r_old)) & (h >= np.minimum(H_SLACK * want_h, h_old))


def star_keeps_anisotropy(places: np.ndarray, group: np.ndarray, first: np.ndarray, cnt: np.ndarray,
                          Pu: np.ndarray, Pw: np.ndarray, old: tuple, metric: Metric) -> np.ndarray:
    """(k,) bool: trial i puts the vertex of star group ``group[i]`` at ``places[i]`` ((k, 2));
    it passes when every triangle (place, u, w) of that group's rows (``first[g]`` to
    ``first[g] + cnt[g]`` of ``Pu``, ``Pw`` and ``old``, the rows' own realised r and h⊥) keeps
    the anisotropy (:func:`keeps_anisotropy` at :data:`MEAN`, as the vertex moves do)."""
    if not len(group):
        return np.zeros(0, bool)
    n = cnt[group]
    starts = np.concatenate([[0], np.cumsum(n)[:-1]]).astype(np.int64)
    pair = np.repeat(np.arange(len(group)), n)
    rows = np.repeat(first[group], n) + np.arange(len(pair)) - np.repeat(starts, n)
    keep = keeps_anisotropy((places[pair], Pu[rows], Pw[rows]), (old[0][rows], old[1][rows]), metric, at=MEAN)
    return np.logical_and.reduceat(keep, starts)


def old_anisotropy(r: np.ndarray, h: np.ndarray, group: np.ndarray, groups: int) -> tuple[np.ndarray, np.ndarray]:
    """The largest realised r and smallest h⊥ (``r``, ``h``: :func:`anisotropy`'s, (k,) each)
    over the triangles replaced together, triangle i belonging to replacement ``group[i]`` of
    ``groups``: ``old`` for :func:`keeps_anisotropy`, (groups,) each."""
    r_max = np.full(groups, -np.inf)
    h_min = np.full(groups, np.inf)
    np.maximum.at(r_max, group, r)
    np.minimum.at(h_min, group, h)
    return r_max, h_min
