"""Vertex moves towards unit edge lengths in the integrated metric: the edge gauge γ (eq. 10).

MMG2D accepts any edge between about 0.7 and 1.4 in its own view of the metric (the vertex
samples); the gauges integrate the metric along the edge (eq. 9). Each interior vertex v is
tried at the mean of the points that would make each of its edges v–n unit long, n + (v − n) /
b_vn (b_vn the edge's integrated length), and half way there. It moves where the sum of
|b − 1| over its edges falls most, by more than :data:`GAIN`, checked with the integrated
lengths, if every triangle stays positive, the worst β of its triangles (eq. 8) falls by at
most :data:`BETA_SLACK` and not below the β the shape moves work from, and the new triangles
pass the anisotropy guard (:mod:`meshviz.core.meshing.guards`). Vertices sharing no triangle
move together.
"""

from __future__ import annotations

import numpy as np

from ..gauges.quality import shape_gauge
from ..mesh import signed_areas
from ..metric.paper import segment_lengths
from ..metric.tensors import quadratic_form
from .guards import keeps_anisotropy, old_anisotropy
from .workmesh import WorkMesh, disjoint, keys_of, partner

#: Smallest fall of Σ|b − 1| over a vertex's edges for a move to count.
GAIN = 1e-3
#: How far the worst β of a vertex's triangles may fall in a move for the edge lengths.
BETA_SLACK = 0.05
#: Fractions of the way to the target that are tried.
STEPS = (1.0, 0.5)


def relax_round(s: WorkMesh, floor: float) -> int:
    """One round of moves for the edge lengths over the interior vertices with a triangle
    changed since the last round; ``floor``: a star whose worst β is below it may not fall
    (the β the shape moves work from). Returns the number of vertices moved.

    The step and the vertices to move are chosen on estimated lengths (each integrated length
    scaled by the change of its one-sample length), then every chosen move is checked with the
    integrated lengths; a vertex passed over for a neighbour is tried again next round."""
    touched = s.touched("length")
    s.seen("length")
    cand = np.flatnonzero(touched & ~s.boundary & s.used())
    if not len(cand):
        return 0
    tri, v, u, w, first, cnt = s.rows(cand)
    P, M = s.p, s.metric
    grp = np.repeat(np.arange(len(cand)), cnt)
    mate = partner(v, u, w, s.n)
    luv, luw = s.length(v, u), s.length(u, w)
    ideal = P[u] + (P[v] - P[u]) / luv[:, None]
    here = P[cand]
    target = np.add.reduceat(ideal, first, axis=0) / cnt[:, None]
    err_old = np.add.reduceat(np.abs(luv - 1.0), first)
    worst_old = np.minimum.reduceat(shape_gauge(np.column_stack([luv, luw, luv[mate]])), first)
    # the estimate: each edge's length scaled by the change of its length in the mean of its
    # two end tensors (the metric sampled once per vertex position, not per edge)
    t_u = s.tensor(u)
    q_old = np.sqrt(quadratic_form(0.5 * (s.tensor(v) + t_u), P[v] - P[u]))

    def judged(lv):  # Σ|b − 1| and the worst β of each star with v's edges of lengths lv
        b = shape_gauge(np.column_stack([lv, luw, lv[mate]]))
        return np.add.reduceat(np.abs(lv - 1.0), first), np.minimum.reduceat(b, first)

    def fits(err, worst):
        return ((err < err_old - GAIN) & (worst >= worst_old - BETA_SLACK)
                & (worst >= np.minimum(worst_old, floor)))

    best, best_err = np.full(len(cand), -1), err_old.copy()
    for k, f in enumerate(STEPS):
        c = (here + f * (target - here))[grp]
        pos = np.logical_and.reduceat(signed_areas(c, P[u], P[w]) > 0, first)
        t_c = M.tensor_at(here + f * (target - here))[grp]
        err, worst = judged(luv * np.sqrt(quadratic_form(0.5 * (t_c + t_u), c - P[u])) / q_old)
        better = pos & fits(err, worst) & (err < best_err)
        best[better], best_err[better] = k, err[better]
    good = np.flatnonzero(best >= 0)
    if not len(good):
        return 0
    owners = [np.full(len(good), -1, np.int64) for _ in range(int(cnt.max()))]
    for j, col in enumerate(owners):
        has = cnt[good] > j
        col[has] = tri[first[good[has]] + j]
    pick = good[disjoint(np.argsort(-(err_old - best_err)[good], kind="stable"), owners, len(s.t))]
    passed_over = np.setdiff1d(good, pick)
    new_pos = here + np.asarray(STEPS)[np.maximum(best, 0)][:, None] * (target - here)
    # the chosen moves, checked with the integrated lengths and the anisotropy guard
    rows = np.flatnonzero(np.isin(grp, pick))
    lv = luv.copy()
    lv[rows] = segment_lengths(new_pos[grp[rows]], P[u[rows]], M)
    err, worst = judged(lv)
    ok = np.zeros(len(cand), bool)
    ok[pick] = fits(err, worst)[pick]
    rows = rows[ok[grp[rows]]]
    old = old_anisotropy(P[v[rows]], P[u[rows]], P[w[rows]], M, grp[rows], len(cand))
    guard = keeps_anisotropy((new_pos[grp[rows]], P[u[rows]], P[w[rows]]),
                             (old[0][grp[rows]], old[1][grp[rows]]), M)
    np.logical_and.at(ok, grp[rows], guard)
    moved = np.flatnonzero(ok)
    if len(passed_over):  # examined, but a neighbour took the turn: try them again
        s.stale["length"][tri[np.isin(grp, passed_over)]] = True
    if not len(moved):
        return 0
    P[cand[moved]] = new_pos[moved]
    rows = rows[ok[grp[rows]]]
    s.moved(cand[moved], (keys_of(v[rows], u[rows], s.n), lv[rows]))
    return len(moved)
