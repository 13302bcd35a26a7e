"""Coast vertices slid along the isobath, where merging them would break the Hausdorff bound.

The merges of :mod:`meshviz.core.meshing.coastrepair` remove a coast vertex too close to a
neighbour only where the chord that replaces its two coast edges stays within the bound. At a
narrow feature (a spit, an inlet's mouth, a fjord's corner: the Jade Bight, the Kerry
peninsulas, the Gironde on coarse) it does not, and the vertex stays 0.1–0.3 h⊥ from its
neighbour, its elements slivers (β 0.03–0.3) that set an explicit model's time step.

Such a vertex c need not go: it may move along the isobath it lies on, between its two coast
neighbours t and o. Each coast vertex that may move (on two coast edges and no other boundary
edge) whose triangles hold an element with β < :data:`BELOW` or an edge shorter than
:data:`~meshviz.core.meshing.coastrepair.SHORT` in the metric is tried at :data:`PLACES` places
spread evenly (in the ring's vertex parameter) over the isobath from t to o through c, then at
as many again within one spacing of the best. A place is taken when

- the two new coast edges t → c' and c' → o stay within ``hausdorff`` × their length of the
  isobath they span (:func:`~meshviz.core.meshing.isobath.deviation`'s measure) and cross no
  other boundary edge;
- every triangle of c is positive at c' and their angles at c' sum to less than a turn;
- every triangle passes the anisotropy guard (:mod:`meshviz.core.meshing.guards`, at
  :data:`~meshviz.core.meshing.guards.MEAN`, as the vertex moves);
- the worst β (eq. 8, integrated lengths of eq. 9) of c's triangles rises by more than
  :data:`~meshviz.core.meshing.coastrepair.GAIN`.

c stays on the isobath, so the coast keeps its fit; the triangulation is unchanged. Slides that
share no triangle are made together, in rounds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mesh import signed_areas
from ..metric.paper import segment_lengths
from .guards import star_keeps_anisotropy
from .isobath import Isobath, crosses_boundary, within_bound
from .workmesh import WorkMesh, beta_of, disjoint, star_owners

#: Coast vertices with an element of β below this (or a short edge) are tried.
BELOW = 0.5
#: Places tried per level along the isobath between the two coast neighbours.
PLACES = 32
#: Levels: evenly over the arc, then within one spacing of the best.
LEVELS = 2
ROUNDS = 6


def arcs(isobath: Isobath, P: np.ndarray, t: np.ndarray, c: np.ndarray, o: np.ndarray, on: bool = True):
    """The isobath from t through c to o, for k vertices at once: (ok (k,), ring (k,), start
    param (k,), signed span (k,)): the param of a place at fraction f is start + f·span (mod the
    ring's vertex count). ``ok`` is False where the three are not on one ring (to round-off);
    with ``on`` False, the three's nearest isobath points stand for them (vertices moved off it)."""
    k = len(c)
    tol = 1e-6 * (1.0 + np.abs(P).max(initial=0.0)) if on else np.inf
    _, ring, u, dist = isobath.nearest(np.vstack([P[t], P[c], P[o]]))
    ring, u, dist = ring.reshape(3, k), u.reshape(3, k), dist.reshape(3, k)
    ok = (dist < tol).all(axis=0) & (ring[0] == ring[1]) & (ring[1] == ring[2])
    n = isobath.ring_sizes[ring[1]]
    d1, d2 = (u[1] - u[0]) % n, (u[2] - u[1]) % n
    fwd = d1 + d2
    back = 2 * n - fwd  # the other way round: (n − d1) + (n − d2)
    span = np.where(fwd <= back, fwd, -back)
    ok &= (np.abs(span) < n) & (span != 0)
    return ok, ring[1], u[0], span


def slide_round(s: WorkMesh, nb: np.ndarray, movable: np.ndarray, edges: np.ndarray,
                isobath: Isobath, hausdorff: float, short: float, gain_min: float) -> np.ndarray:
    """One round of slides (module docstring) over the coast vertices that may move (``nb``,
    ``movable``: :func:`~meshviz.core.meshing.coastrepair._coast_links`'s) with a triangle
    changed since the last round; returns the vertices moved. ``edges``: the boundary edges."""
    cand = np.flatnonzero(movable & ((s.worst() < BELOW) | s.on_short_edge(short)) & s.touched("slide"))
    s.seen("slide")
    if not len(cand):
        return cand
    P, M = s.p, s.metric
    fan, ring, start, span = fans(s, nb, cand, isobath)
    if fan is None:
        return np.empty(0, np.int64)
    cand, tri, first, cnt = fan.cand, fan.tri, fan.first, fan.cnt
    best_f = np.full(len(cand), np.nan)
    best = np.minimum.reduceat(s.beta()[tri], first)
    base = best.copy()
    lo, width = np.zeros(len(cand)), np.ones(len(cand))
    for _ in range(LEVELS):
        f = lo[:, None] + width[:, None] * (np.arange(PLACES) + 0.5)[None] / PLACES  # (nc, k)
        f = np.clip(f, 1e-3, 1 - 1e-3)
        at = isobath.point_at(np.broadcast_to(ring[:, None], f.shape), start[:, None] + f * span[:, None])
        score = fan_scores(at, fan.row, first, P[fan.u], P[fan.w], fan.luw, M)
        top, pick = best_places(s, fan, at, score, best + gain_min, edges, isobath, hausdorff)
        won = np.flatnonzero(top > best)
        best[won], best_f[won] = top[won], f[won, pick[won]]
        # the next level: one spacing either side of the best place so far
        here = np.where(np.isnan(best_f), lo + 0.5 * width, best_f)
        width = 2.0 * width / PLACES
        lo = here - 0.5 * width
    pick = apart(s, tri, first, cnt, np.flatnonzero(~np.isnan(best_f)), best - base)
    if not len(pick):
        return pick
    P[cand[pick]] = isobath.point_at(ring[pick], start[pick] + best_f[pick] * span[pick])
    s.moved(cand[pick])
    return cand[pick]


@dataclass(frozen=True, eq=False)
class Fan:
    """The coast vertices tried in a round and their triangles: ``cand`` (nc,), their coast
    neighbours ``t``, ``o`` (nc,), and their star rows (``tri``, ``first``, ``cnt``, ``u``, ``w``:
    :meth:`~meshviz.core.meshing.workmesh.WorkMesh.rows`'s) with each row's own realised r and
    h⊥ (``old``), for the anisotropy guard, its vertex and its edge u–w's length."""

    cand: np.ndarray
    t: np.ndarray
    o: np.ndarray
    tri: np.ndarray
    first: np.ndarray
    cnt: np.ndarray
    u: np.ndarray
    w: np.ndarray
    old: tuple
    #: each star row's vertex (its index in ``cand``) and the length of its edge u–w (eq. 9)
    row: np.ndarray
    luw: np.ndarray


def fans(s: WorkMesh, nb: np.ndarray, cand: np.ndarray, isobath: Isobath, on: bool = True):
    """The :class:`Fan` of the vertices ``cand`` whose coast neighbours (``nb``) and they lie on
    one ring (:func:`arcs`, ``on`` as there), with their arcs: (fan, ring, start, span); fan is
    None where no vertex is left."""
    t, o = nb[cand, 0], nb[cand, 1]
    ok, ring, start, span = arcs(isobath, s.p, t, cand, o, on=on)
    cand, t, o = cand[ok], t[ok], o[ok]
    if not len(cand):
        return None, None, None, None
    tri, _, u, w, first, cnt = s.rows(cand)
    fan = Fan(cand, t, o, tri, first, cnt, u, w, s.sizes(tri)[:2],
              np.repeat(np.arange(len(cand)), cnt), s.length(u, w))
    return fan, ring[ok], start[ok], span[ok]


def best_places(s: WorkMesh, fan: Fan, at: np.ndarray, score: np.ndarray, floor: np.ndarray,
                edges: np.ndarray, isobath: Isobath, hausdorff: float, allowed=None):
    """The best place of each vertex among ``at`` (nc, k, 2), scored ``score`` (nc, k)
    (:func:`fan_scores`), that beats ``floor`` (nc,) and may be taken: both new coast edges
    t → c' and c' → o within the bound, crossing no other boundary edge, every triangle through
    the anisotropy guard, and ``allowed(vertex rows, places)`` where given (a further test of
    the caller's). Returns (its score (nc,), −inf where none; its index in ``at`` (nc,)).
    Shared by the slides along the isobath and the shifts off it
    (:mod:`meshviz.core.meshing.coastshift`)."""
    P, M = s.p, s.metric
    t, o = fan.t, fan.o
    masked = np.full(score.shape, -np.inf)
    ci, ki = np.nonzero(score > floor[:, None])
    if len(ci):
        c2 = at[ci, ki]
        fine = np.ones(len(ci), bool) if allowed is None else allowed(ci, c2)
        fine &= within_bound(isobath, P[t[ci]], c2, hausdorff) & within_bound(isobath, c2, P[o[ci]], hausdorff)
        ends = np.column_stack([t[ci], o[ci], fan.cand[ci]])
        for a, b in ((P[t[ci]], c2), (c2, P[o[ci]])):
            j = np.flatnonzero(fine)
            fine[j] &= ~crosses_boundary(P, edges, a[j], b[j], ends[j])
        j = np.flatnonzero(fine)
        fine[j] &= star_keeps_anisotropy(c2[j], ci[j], fan.first, fan.cnt, P[fan.u], P[fan.w], fan.old, M)
        masked[ci[fine], ki[fine]] = score[ci[fine], ki[fine]]
    pick = np.argmax(masked, axis=1)
    return masked[np.arange(len(masked)), pick], pick


def apart(s: WorkMesh, tri: np.ndarray, first: np.ndarray, cnt: np.ndarray, good: np.ndarray,
          gain: np.ndarray) -> np.ndarray:
    """Of the vertices ``good`` (indices into a round's candidates, whose star rows are ``tri``,
    ``first``, ``cnt``), those that share no triangle, the largest ``gain`` (per candidate) first."""
    if not len(good):
        return good
    owners = star_owners(tri, first, cnt, good)
    return good[disjoint(np.argsort(-gain[good], kind="stable"), owners, len(s.t))]


def fan_scores(at, row, first, Pu, Pw, luw, M):
    """The worst β of each vertex's triangles with the vertex at ``at`` (nc, k, 2): (nc, k), −1
    where a triangle is not positive or the angles at the vertex sum to a turn or more."""
    k = at.shape[1]
    c = at[row]  # (r, k, 2)
    U = np.broadcast_to(Pu[:, None], c.shape)
    W = np.broadcast_to(Pw[:, None], c.shape)
    cu, uu, ww = c.reshape(-1, 2), U.reshape(-1, 2), W.reshape(-1, 2)
    pos = (signed_areas(cu, uu, ww) > 0).reshape(-1, k)
    a, b = uu - cu, ww - cu
    ang = np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(axis=1)).reshape(-1, k)
    lcu = segment_lengths(cu, uu, M).reshape(-1, k)
    lcw = segment_lengths(cu, ww, M).reshape(-1, k)
    beta = np.where(pos, beta_of(lcu, np.broadcast_to(luw[:, None], lcu.shape), lcw), -1.0)
    score = np.minimum.reduceat(beta, first, axis=0)
    turn = np.add.reduceat(np.where(pos, ang, 0.0), first, axis=0)
    return np.where(turn < 2 * np.pi - 1e-9, score, -1.0)
