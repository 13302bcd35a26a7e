"""Coast vertices moved off the isobath, within the Hausdorff bound, where no merge or slide helps.

A merge (:mod:`meshviz.core.meshing.coastrepair`) and a slide along the isobath
(:mod:`meshviz.core.meshing.coastslide`) keep every coast vertex on the 0 m isobath. Where the sea
is narrower than a small fraction of h⊥ — a neck between a peninsula's tip and the opposite shore
(Kerry, 9.75°W 51.67°N on coarse: 0.2 km against h 6 km), the head of a fjord whose sides meet at
25° (Hardangerfjord, 6.3°E 60.4°N) — every place on the isobath leaves a sliver (β 0.02–0.3),
and that sliver sets an explicit model's time step.

The bound does not ask the vertex to lie on the isobath: it asks the coast to stay within
``hausdorff`` × its edges' length of it (:func:`~meshviz.core.meshing.isobath.bound_ratio`). So
each coast vertex c that may move, with an element of β < :data:`BELOW` (eq. 8, integrated
lengths of eq. 9), is tried at places around it: :data:`ANGLES` directions × :data:`RADII`
distances up to :data:`REACH` × its longer coast edge, then on a square grid one spacing around
the best. A place c' is taken when

- the nearest isobath point of c' lies on the arc from t to o through c, and both new coast
  edges t → c' and c' → o stay within the bound: the source vertices they span and c' itself
  no farther from them, or from the isobath, than ``hausdorff`` × their length;
- they cross no other boundary edge, every triangle of c is positive at c' and the angles at c'
  sum to less than a turn;
- every triangle passes the anisotropy guard (:mod:`meshviz.core.meshing.guards`);
- the worst β of c's triangles rises by more than :data:`MIN_GAIN`. A vertex off the isobath
  costs the coast some of its fit, so a shift must buy more than a merge or a slide
  (:data:`~meshviz.core.meshing.coastrepair.GAIN`).

At a neck the peninsula's tip moves back along it (the coast edges then cut across the tip's last
kilometre of land), at a fjord's head the corner moves out into the sea: the neck widens, the
corner opens. The report counts the vertices moved off (``boundary.coast_fit.off_isobath``) and
its ``max_deviation`` includes their distance. The triangulation is unchanged. Shifts that share
no triangle are made together, in rounds.
"""

from __future__ import annotations

import numpy as np

from .coastslide import apart, best_places, fan_scores, fans
from .isobath import Isobath
from .workmesh import WorkMesh

#: Coast vertices with an element of β below this (issue 25's bound for the worst element) are
#: tried. At 0.5 (the paper's worst) four to five times as many vertices leave the isobath on
#: coarse (112–118 of 3 131 against 22–25, three runs) for 6–9 fewer elements below 0.5 and the
#: same count below 0.3 (docs/method.md).
BELOW = 0.3
#: Smallest rise of the worst β of the vertex's elements a shift must bring.
MIN_GAIN = 0.02
#: The farthest place tried, as a fraction of the vertex's longer coast edge. The bound keeps a
#: shift within ``hausdorff`` × the edges of the isobath, but along a narrow spit or a fjord's
#: axis the isobath stays near, so places beyond ``hausdorff`` are worth trying.
REACH = 0.5
#: Directions and distances of the first level's places.
ANGLES = 24
RADII = 8
#: The second level: a GRID × GRID square of places, one first-level spacing wide, around the best.
GRID = 5
ROUNDS = 4


def _places(P: np.ndarray, cand: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """The first level's places around each vertex (nc, ANGLES · RADII, 2)."""
    ang = 2 * np.pi * (np.arange(ANGLES) + 0.5) / ANGLES
    rad = (np.arange(RADII) + 1.0) / RADII
    d = (rad[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], axis=-1)[None]).reshape(-1, 2)
    return P[cand][:, None] + reach[:, None, None] * d[None]


def _square(centre: np.ndarray, spacing: np.ndarray) -> np.ndarray:
    """The second level's places (nc, GRID², 2), ``spacing`` (nc,) apart, centred on ``centre``."""
    g = (np.arange(GRID) - (GRID - 1) / 2) / (GRID - 1)
    d = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    return centre[:, None] + spacing[:, None, None] * d[None]


def _on_arc(isobath: Isobath, xy: np.ndarray, ring: np.ndarray, start: np.ndarray, span: np.ndarray) -> np.ndarray:
    """(k,) bool: the nearest isobath point of each place ``xy`` (k, 2) lies on its vertex's arc
    (``ring``, ``start``, ``span``: :func:`~meshviz.core.meshing.coastslide.arcs`'s, (k,) each).
    Else the two new coast edges would span the isobath from elsewhere and skip part of the arc
    between t and o (a fjord behind a peninsula), which no measure of them would see."""
    _, r, u, _ = isobath.nearest(xy)
    n = isobath.ring_sizes[ring]
    ahead = np.where(span > 0, (u - start) % n, (start - u) % n)
    return (r == ring) & (ahead <= np.abs(span))


def shift_round(s: WorkMesh, nb: np.ndarray, movable: np.ndarray, edges: np.ndarray,
                isobath: Isobath, hausdorff: float) -> np.ndarray:
    """One round of shifts (module docstring) over the coast vertices that may move (``nb``,
    ``movable``: :func:`~meshviz.core.meshing.coastrepair._coast_links`'s) with a triangle
    changed since the last round; returns the vertices moved. ``edges``: the boundary edges."""
    cand = np.flatnonzero(movable & (s.worst() < BELOW) & s.touched("shift"))
    s.seen("shift")
    if not len(cand):
        return cand
    P, M = s.p, s.metric
    fan, ring, start, span = fans(s, nb, cand, isobath, on=False)
    if fan is None:
        return np.empty(0, np.int64)
    cand, t, o, tri, first, cnt = fan.cand, fan.t, fan.o, fan.tri, fan.first, fan.cnt
    base = np.minimum.reduceat(s.beta()[tri], first)
    best = base + MIN_GAIN
    best_at = np.full((len(cand), 2), np.nan)
    reach = REACH * np.maximum(np.hypot(*(P[t] - P[cand]).T), np.hypot(*(P[o] - P[cand]).T))

    def on_arc(ci, c2):
        return _on_arc(isobath, c2, ring[ci], start[ci], span[ci])

    at = _places(P, cand, reach)
    for level in range(2):
        score = fan_scores(at, fan.row, first, P[fan.u], P[fan.w], fan.luw, M)
        top, pick = best_places(s, fan, at, score, best, edges, isobath, hausdorff, allowed=on_arc)
        won = np.flatnonzero(top > best)
        best[won], best_at[won] = top[won], at[won, pick[won]]
        if level == 0:
            centre = np.where(np.isnan(best_at), P[cand], best_at)
            at = _square(centre, reach / RADII)
    pick = apart(s, tri, first, cnt, np.flatnonzero(~np.isnan(best_at[:, 0])), best - base)
    if not len(pick):
        return pick
    P[cand[pick]] = best_at[pick]
    s.moved(cand[pick])
    return cand[pick]
