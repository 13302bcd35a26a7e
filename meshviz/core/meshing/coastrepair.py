"""Coast vertices closer together than the metric allows, merged within the Hausdorff bound.

The coast fit (:mod:`meshviz.core.meshing.coastfit`) puts every coast vertex back on the 0 m
isobath and inserts isobath vertices where a coast edge strays beyond the bound; MMG2D keeps the
vertices of sharp coastal corners. Where the isobath is jagged at a scale below the metric's
size (flat coasts, the Wadden Sea, fjord mouths), coast vertices end up a small fraction of h⊥
from each other or from an interior vertex, and the elements between them are slivers that set
an explicit model's time step.

After the pass loop, each coast vertex c with an edge shorter than :data:`SHORT` in the metric
is merged into one of its two coast neighbours t (an edge collapse along the coast): the new
coast edge from t to c's other neighbour must stay within ``hausdorff`` × its length of the
isobath it spans (the measure of :func:`~meshviz.core.meshing.isobath.deviation`), cross no
other boundary edge, every new triangle must be positive and the mesh must not fold (t joined
twice to one vertex), and the worst β (eq. 8, integrated lengths) of the elements changed must
rise. Vertices shared with an open or interface edge never go. Merges that share no triangle are
made together, in rounds, until none is left.

Where a merge would break the bound, the vertex slides along the isobath instead
(:mod:`meshviz.core.meshing.coastslide`); where no place on the isobath mends a sliver below
β 0.3, it moves off it within the bound (:mod:`meshviz.core.meshing.coastshift`).
"""

from __future__ import annotations

import numpy as np

from ..gauges.quality import shape_gauge
from ..mesh import COAST, signed_areas
from ..metric.paper import Metric, segment_lengths
from .coastshift import ROUNDS as SHIFT_ROUNDS
from .coastshift import shift_round
from .coastslide import ROUNDS as SLIDE_ROUNDS
from .coastslide import slide_round
from .isobath import Isobath, crosses_boundary, deviation, within_bound
from .workmesh import WorkMesh, disjoint, star_owners

#: A coast vertex with an edge shorter than this in the metric is merged, where it may be.
SHORT = 0.5
#: Smallest rise of the worst β of the elements a merge changes.
GAIN = 1e-3
ROUNDS = 8


def _coast_links(edges: np.ndarray, tags: np.ndarray, n: int):
    """Each vertex's two coast neighbours (n, 2) (-1 where it has not two coast edges), and the
    vertices that may go: on two coast edges and no other boundary edge."""
    coast = edges[tags == COAST]
    nb = np.full((n, 2), -1, np.int64)
    deg = np.zeros(n, np.int64)
    for a, b in ((coast[:, 0], coast[:, 1]), (coast[:, 1], coast[:, 0])):
        for x, y in zip(a.tolist(), b.tolist()):
            if deg[x] < 2:
                nb[x, deg[x]] = y
            deg[x] += 1
    other = np.zeros(n, bool)
    other[edges[tags != COAST].ravel()] = True
    return nb, (deg == 2) & ~other


def _merge_round(s: WorkMesh, nb: np.ndarray, movable: np.ndarray, edges: np.ndarray,
                 isobath: Isobath, hausdorff: float) -> tuple[np.ndarray, list]:
    """One round of merges; returns the removed vertices and the (t, o) coast edges made."""
    cand = np.flatnonzero(movable & s.on_short_edge(SHORT) & s.touched("collapse"))
    s.seen("collapse")
    if not len(cand):
        return np.empty(0, np.int64), []
    tri, v, u, w, first, cnt = s.rows(cand)
    grp = np.repeat(np.arange(len(cand)), cnt)
    worst_old = np.minimum.reduceat(s.beta()[tri], first)
    P = s.p
    best_gain = np.full(len(cand), -np.inf)
    best_side = np.full(len(cand), -1)
    for side in (0, 1):
        tgt, oth = nb[cand, side], nb[cand, 1 - side]
        T = tgt[grp]
        gone = (u == T) | (w == T)
        stays = ~gone
        ok = np.ones(len(v), bool)
        ok[stays] = signed_areas(P[T[stays]], P[u[stays]], P[w[stays]]) > 0
        # the target may meet no vertex of c's link it does not meet already (it would fold):
        # all but the third vertex of the triangle that goes
        third = np.full(len(cand), -1, np.int64)
        third[grp[gone]] = np.where(u == T, w, u)[gone]
        for x in (u, w):
            new_edge = stays & (x != T) & (x != third[grp])
            ok[new_edge] &= s.find(T[new_edge], x[new_edge]) < 0
        valid = np.logical_and.reduceat(ok, first) & (np.add.reduceat(gone.astype(np.int64), first) == 1)
        valid &= within_bound(isobath, P[tgt], P[oth], hausdorff)
        # the coast edge made must be new: an island of three coast vertices would fold shut
        valid &= s.find(tgt, oth) < 0
        if valid.any():
            ends = np.column_stack([tgt, oth, cand])
            valid[valid] &= ~crosses_boundary(P, edges, P[tgt[valid]], P[oth[valid]], ends[valid])
        need = stays & valid[grp]
        lt = np.zeros(len(v))
        lt[need] = segment_lengths(P[T[need]], P[u[need]], s.metric)
        lw = np.zeros(len(v))
        lw[need] = segment_lengths(P[T[need]], P[w[need]], s.metric)
        b = np.full(len(v), np.inf)
        b[need] = shape_gauge(np.column_stack([lt[need], s.length(u[need], w[need]), lw[need]]))
        gain = np.where(valid, np.minimum.reduceat(b, first) - worst_old, -np.inf)
        better = gain > best_gain
        best_gain[better], best_side[better] = gain[better], side
    good = np.flatnonzero(best_gain > GAIN)
    if not len(good):
        return np.empty(0, np.int64), []
    owners = star_owners(tri, first, cnt, good)
    # merges that share no triangle are apart along the coast too: their links stay apart
    pick = np.sort(good[disjoint(np.argsort(-best_gain[good], kind="stable"), owners, len(s.t))])
    side = best_side[pick]
    tgt, oth = nb[cand[pick], side], nb[cand[pick], 1 - side]
    # two merges of one round may not make the same coast edge (a four-vertex island would fold)
    key = np.minimum(tgt, oth) * s.n + np.maximum(tgt, oth)
    _, first_of = np.unique(key, return_index=True)
    if len(first_of) < len(pick):
        once = np.sort(first_of)
        pick, side, tgt, oth = pick[once], side[once], tgt[once], oth[once]
    chosen = np.isin(grp, pick)
    T = np.zeros(len(v), np.int64)
    T[chosen] = tgt[np.searchsorted(pick, grp[chosen])]
    gone = chosen & ((u == T) | (w == T))
    keep_rows = chosen & ~gone
    drop = np.zeros(len(s.t), bool)
    drop[tri[chosen]] = True
    s.rebuilt(np.flatnonzero(~drop), np.column_stack([T[keep_rows], u[keep_rows], w[keep_rows]]))
    return cand[pick], list(zip(tgt.tolist(), oth.tolist()))


def repair_coast(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                 isobath: Isobath, metric: Metric, hausdorff: float):
    """Merge coast vertices closer than the metric allows (module docstring).

    Returns (points, triangles, edges, tags, figures): the mesh without the merged vertices, and
    ``merged`` (vertices removed), ``slid`` (along the isobath), ``shifted`` (off it, within the
    bound) with :func:`~meshviz.core.meshing.isobath.deviation` of the result."""
    n = len(points)
    nb, movable = _coast_links(edges, tags, n)
    if not movable.any():  # no coast that may change (a tile of open sea)
        none = {"merged": 0, "slid": 0, "shifted": 0}
        return points, triangles, edges, tags, {**none, **deviation(points, edges, tags, isobath)}
    # the coastal band: the triangles of every coast vertex that may go, and one ring more
    hit = np.zeros(n, bool)
    hit[np.flatnonzero(movable)] = True
    band = hit[triangles].any(axis=1)
    hit[triangles[band].ravel()] = True
    band = hit[triangles].any(axis=1)
    s = WorkMesh(points, triangles[band], metric)
    edges, tags = edges.copy(), tags.copy()
    removed = []
    for _ in range(ROUNDS):
        gone, made = _merge_round(s, nb, movable, edges, isobath, hausdorff)
        if not len(gone):
            break
        removed.extend(gone.tolist())
        drop_e = np.isin(edges, gone).any(axis=1)
        edges = np.vstack([edges[~drop_e], np.asarray(made, edges.dtype).reshape(-1, 2)])
        tags = np.concatenate([tags[~drop_e], np.full(len(made), COAST, tags.dtype)])
        for c, (t, o) in zip(gone.tolist(), made):
            nb[t, nb[t] == c] = o
            nb[o, nb[o] == c] = t
            nb[c] = -1
            movable[c] = False
    slid = np.zeros(n, bool)  # where a merge would break the bound, along the isobath instead
    for _ in range(SLIDE_ROUNDS):
        moved = slide_round(s, nb, movable, edges, isobath, hausdorff, SHORT, GAIN)
        if not len(moved):
            break
        slid[moved] = True
    shifted = np.zeros(n, bool)  # where no place on the isobath helps, off it within the bound
    for _ in range(SHIFT_ROUNDS):
        moved = shift_round(s, nb, movable, edges, isobath, hausdorff)
        if not len(moved):
            break
        shifted[moved] = True
    tri = np.vstack([triangles[~band], s.t])
    used = np.zeros(n, bool)
    used[tri.ravel()] = True
    new_id = np.cumsum(used) - 1
    pts, tri, edges = s.p[used], new_id[tri], new_id[edges]
    fig = {"merged": len(removed), "slid": int(slid.sum()), "shifted": int(shifted.sum()),
           **deviation(pts, edges, tags, isobath)}
    return pts, tri, edges, tags, fig
