"""Vertex moves found by a search over the star, for the worst elements.

The vertex moves of :mod:`meshviz.core.meshing.optimise` try six positions chosen from the
metric at the edges' midpoints. Where the metric changes inside an element (a steep wall
between two grid nodes, isobaths turning within one element), the position that makes the
star well shaped in the integrated metric is often none of those six. On coarse, after every
other stage, a search over the stars of the 27 elements with β < 0.3 finds for 14 of them a
position of one vertex that lifts the worst β of its star above 0.3, within the anisotropy
guard (:mod:`meshviz.core.meshing.guards`).

Each interior vertex of an element with β < :data:`TAIL` is tried at :data:`GRID` ×
:data:`GRID` positions spread over its star's bounding box, then on grids each a third as wide
as the last around the best so far, :data:`LEVELS` grids in all. A position is judged as the gauges judge: the
worst β (eq. 8) of the vertex's triangles from their integrated edge lengths (eq. 9). The best
position whose triangles are all positive and pass the guard (at :data:`~meshviz.core.meshing.guards.MEAN`,
as the other moves) is taken when it raises that worst β by more than ``gain_min``. Vertices
sharing no triangle move together. The cost is the lengths of GRID² · LEVELS positions per
vertex, which is why only the tail is searched.
"""

from __future__ import annotations

import numpy as np

from ..mesh import signed_areas
from ..metric.paper import segment_lengths
from .guards import star_keeps_anisotropy
from .workmesh import WorkMesh, beta_of, disjoint, member, star_owners

#: Elements with β below this are searched around.
TAIL = 0.5
#: Positions per side of the search grid.
GRID = 5
#: Times the grid is laid: over the star's box, then a third as wide around the best.
LEVELS = 4


def _grid() -> np.ndarray:
    """(GRID², 2) offsets on [−1, 1]², the centre among them."""
    t = np.linspace(-1.0, 1.0, GRID)
    gx, gy = np.meshgrid(t, t)
    return np.column_stack([gx.ravel(), gy.ravel()])


def search_round(s: WorkMesh, gain_min: float) -> int:
    """One round of searched moves (module docstring) over the interior vertices of elements
    with β < :data:`TAIL` that have a triangle changed since the last round; returns the
    number of vertices moved."""
    cand, worst = s.poor_vertices("search", TAIL)
    if not len(cand):
        return 0
    star = s.star(cand)
    tri, u, w, first, cnt, mate = star.tri, star.u, star.w, star.first, star.cnt, star.mate
    P, M = s.p, s.metric
    row = np.repeat(np.arange(len(cand)), cnt)
    Pu, Pw = P[u], P[w]
    luw = s.L[star.uw]
    old = s.sizes(tri)[:2]
    corners = np.concatenate([Pu, Pw])
    grp2 = np.concatenate([row, row])
    lo = np.full((len(cand), 2), np.inf)
    hi = np.full((len(cand), 2), -np.inf)
    np.minimum.at(lo, grp2, corners)
    np.maximum.at(hi, grp2, corners)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    best_pos, best_score = P[cand].copy(), worst[cand].copy()
    offsets = _grid()
    for _ in range(LEVELS):
        at = centre[None] + offsets[:, None] * half[None]  # (k, nv, 2)
        score = _scores(at, row, first, Pu, Pw, luw, mate, M)
        _take_guarded(at, score, best_pos, best_score, row, first, cnt, Pu, Pw, old, M)
        centre, half = best_pos.copy(), half / 3.0
    good = np.flatnonzero(best_score > worst[cand] + gain_min)
    if not len(good):
        return 0
    owners = star_owners(tri, first, cnt, good)
    gain = best_score[good] - worst[cand[good]]
    pick = good[disjoint(np.argsort(-gain, kind="stable"), owners, len(s.t))]
    P[cand[pick]] = best_pos[pick]
    rows = np.flatnonzero(member(row, pick, len(cand)))
    s.moved(cand[pick], (star.vu[rows], segment_lengths(P[cand[row[rows]]], Pu[rows], M)))
    return len(pick)


def _scores(at, row, first, Pu, Pw, luw, mate, M):
    """The worst β of each vertex's star with the vertex at each of positions ``at`` (k, nv, 2):
    (k, nv), −1 where a triangle is not positive."""
    k = len(at)
    c = at[:, row].reshape(-1, 2)
    Uu, Ww = np.tile(Pu, (k, 1)), np.tile(Pw, (k, 1))
    pos = (signed_areas(c, Uu, Ww) > 0).reshape(k, -1)
    lvu = segment_lengths(c, Uu, M).reshape(k, -1)
    b = beta_of(lvu, np.broadcast_to(luw, lvu.shape), lvu[:, mate])
    b = np.where(pos, b, -1.0)
    return np.minimum.reduceat(b, first, axis=1)


def _take_guarded(at, score, best_pos, best_score, row, first, cnt, Pu, Pw, old, M) -> None:
    """Each vertex's best position at this level that beats its best so far and passes the
    anisotropy guard, into ``best_pos`` and ``best_score`` (in place). The guard is asked in one
    call, of every position that beats its vertex's best."""
    kk, vv = np.nonzero(score > best_score[None])
    if not len(kk):
        return
    passed = star_keeps_anisotropy(at[kk, vv], vv, first, cnt, Pu, Pw, old, M)
    masked = np.full(score.shape, -np.inf)
    masked[kk[passed], vv[passed]] = score[kk[passed], vv[passed]]
    pick = np.argmax(masked, axis=0)
    top = masked[pick, np.arange(len(best_score))]
    won = np.flatnonzero(top > best_score)
    best_pos[won] = at[pick[won], won]
    best_score[won] = top[won]
