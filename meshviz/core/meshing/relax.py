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

from ..mesh import signed_areas
from ..metric.paper import segment_lengths
from ..metric.tensors import quadratic_form
from .guards import MEAN, keeps_anisotropy, old_anisotropy
from .workmesh import WorkMesh, beta_of, disjoint, member, star_owners

#: Smallest fall of Σ|b − 1| over a vertex's edges for a move to count.
GAIN = 1e-3
#: How far the worst β of a vertex's triangles may fall in a move for the edge lengths.
BETA_SLACK = 0.05
#: Fractions of the way to the target that are tried.
STEPS = (1.0, 0.5)


def relax_round(s: WorkMesh, floor: float) -> int:
    """One round of moves for the edge lengths over the interior vertices with a triangle
    changed since the last round; ``floor``: a star whose worst β is below it may not fall (the
    β the shape moves work from). Returns the number of vertices moved.

    The step and the vertices to move are chosen on estimated lengths (each integrated length
    scaled by the change of its one-sample length), then every chosen move is checked with the
    integrated lengths; a vertex passed over for a neighbour is tried again next round."""
    touched = s.touched("length")
    s.seen("length")
    cand = np.flatnonzero(touched & ~s.boundary & s.used())
    if not len(cand):
        return 0
    star = s.star(cand)
    tri, v, u, w, first, cnt, mate = star.tri, star.v, star.u, star.w, star.first, star.cnt, star.mate
    P, M = s.p, s.metric
    grp = np.repeat(np.arange(len(cand)), cnt)
    luv, luw = s.L[star.vu], s.L[star.uw]
    Pu, Pw, Pv = P[u], P[w], P[v]
    ideal = Pu + (Pv - Pu) / luv[:, None]
    here = P[cand]
    target = np.add.reduceat(ideal, first, axis=0) / cnt[:, None]
    err_old = np.add.reduceat(np.abs(luv - 1.0), first)
    worst_old = np.minimum.reduceat(beta_of(luv, luw, luv[mate]), first)
    # the estimate: each edge's length scaled by the change of its length in the mean of its
    # two end tensors (the metric sampled once per vertex position, not per edge)
    t_u = s.tensor(u)
    q_old = np.sqrt(quadratic_form(0.5 * (s.tensor(v) + t_u), Pv - Pu))

    def judged(lv):  # Σ|b − 1| and the worst β of each star with v's edges of lengths lv
        b = beta_of(lv, luw, lv[mate])
        return np.add.reduceat(np.abs(lv - 1.0), first), np.minimum.reduceat(b, first)

    def fits(err, worst):
        return ((err < err_old - GAIN) & (worst >= worst_old - BETA_SLACK)
                & (worst >= np.minimum(worst_old, floor)))

    best, best_err = np.full(len(cand), -1), err_old.copy()
    for k, f in enumerate(STEPS):
        at = here + f * (target - here)
        c = at[grp]
        pos = np.logical_and.reduceat(signed_areas(c, Pu, Pw) > 0, first)
        t_c = M.tensor_at(at)[grp]
        err, worst = judged(luv * np.sqrt(quadratic_form(0.5 * (t_c + t_u), c - Pu)) / q_old)
        better = pos & fits(err, worst) & (err < best_err)
        best[better], best_err[better] = k, err[better]
    good = np.flatnonzero(best >= 0)
    if not len(good):
        return 0
    owners = star_owners(tri, first, cnt, good)
    pick = good[disjoint(np.argsort(-(err_old - best_err)[good], kind="stable"), owners, len(s.t))]
    passed_over = good[~member(good, pick, len(cand))]
    new_pos = here + np.asarray(STEPS)[np.maximum(best, 0)][:, None] * (target - here)
    # the chosen moves, checked with the integrated lengths and the anisotropy guard
    rows = np.flatnonzero(member(grp, pick, len(cand)))
    lv = luv.copy()
    lv[rows] = segment_lengths(new_pos[grp[rows]], Pu[rows], M)
    err, worst = judged(lv)
    ok = np.zeros(len(cand), bool)
    ok[pick] = fits(err, worst)[pick]
    rows = rows[ok[grp[rows]]]
    old = old_anisotropy(*s.sizes(tri[rows])[:2], grp[rows], len(cand))
    guard = keeps_anisotropy((new_pos[grp[rows]], Pu[rows], Pw[rows]),
                             (old[0][grp[rows]], old[1][grp[rows]]), M, at=MEAN)
    np.logical_and.at(ok, grp[rows], guard)
    moved = np.flatnonzero(ok)
    if len(passed_over):  # examined, but a neighbour took the turn: try them again
        s.stale["length"][tri[member(grp, passed_over, len(cand))]] = True
    if not len(moved):
        return 0
    P[cand[moved]] = new_pos[moved]
    rows = rows[ok[grp[rows]]]
    s.moved(cand[moved], (star.vu[rows], lv[rows]))
    return len(moved)
