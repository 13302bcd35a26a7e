"""Local optimisation in the integrated metric after MMG2D: edge flips, then vertex moves.

MMG2D knows the metric only at its vertices and interpolates it along an edge, while the
gauges of eqs (8)–(10) integrate the metric of the bathymetry along each edge
(:func:`~meshviz.core.metric.paper.segment_lengths`). Where an element spans several cells of the
bathymetry's grid (the coarse preset: 6–38 km elements on a 5′ grid), the two disagree, and
elements that MMG2D believes well shaped have metric edge lengths that barely satisfy the
triangle inequality (β ≈ 0, eq. 8). This pass takes the elements with β < :data:`BELOW` in the
integrated metric and improves them with the lengths the gauges use:

A change must also keep the anisotropy: no new triangle may be more elongated (its realised r,
:mod:`meshviz.core.gauges.anisotropy`) than 1.2 × the metric's r at its centroid or than what it
replaces. Without that guard a change can make a triangle whose integrated edge lengths look
right while it is thinner across the slope than any h⊥ asked there (on coarse: 43 slope
elements with r > 12 instead of 7).

1. **Edge flips.** An interior edge is replaced by the other diagonal of its two triangles when
   that raises the smaller β of the pair (and both new triangles are positive and the new
   edge is not already in the mesh). Flips that touch disjoint pairs are done together.
2. **Vertex moves.** An interior vertex of a poor element is tried at six positions: all the
   way, half way and a quarter of the way (:data:`MOVE_STEPS`) to each of two targets, the mean
   of the apexes of the unit equilateral triangles, in the metric, on the edges opposite it, and
   the centroid of its neighbours. It is moved to the one that raises the worst β of its
   elements most, if it does. Vertices that share no element move together.

Boundary edges and boundary vertices are never touched: the coast stays on its isobath within
the Hausdorff bound of :mod:`meshviz.core.meshing.isobath`, the open boundary on the bbox, and after a
tiled merge the former cuts are interior and may change like any edge. Every step keeps all
triangles positive and never lowers the worst β of the elements it changes. The metric handed
in is the one MMG2D was handed (the paper's, or with the tides paper ∩ tidal); the gauges stay
what they are.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Generator

import numpy as np

from ..gauges.anisotropy import element_sizes
from ..gauges.quality import shape_gauge
from ..mesh import Mesh, edge_index, signed_areas
from ..metric.paper import Metric, segment_lengths
from ..metric.tensors import quadratic_form
from ..progress import Heartbeat, Progress

#: Elements with β below this in the integrated metric are worked on.
BELOW = 0.6
#: The region worked on: elements whose β in the metric at their centroid is below SELECT,
#: and RINGS rings of their neighbours (the rim stays fixed).
SELECT = 0.7
RINGS = 2
#: A change is kept when it raises the worst β of the elements it replaces by more than this.
MIN_GAIN = 1e-3
FLIP_ROUNDS = 6
MOVE_ROUNDS = 8
#: Slack on the metric's own r allowed to a new triangle (see :func:`_keeps_anisotropy`).
R_SLACK = 1.2
#: A new triangle's h⊥ may fall to this fraction of the metric's h⊥ at its centroid, no lower
#: (see :func:`_keeps_anisotropy`).
H_SLACK = 0.8
#: Fractions of the way from a vertex to each of its two targets that are tried.
MOVE_STEPS = (1.0, 0.5, 0.25)


def _keys(edges: np.ndarray, n: int) -> np.ndarray:
    """Sorted 1-D keys i·n + j of :func:`~meshviz.core.mesh.edge_index`'s edges (e, 2)."""
    return edges[:, 0] * n + edges[:, 1]


def _anisotropy(a: np.ndarray, b: np.ndarray, c: np.ndarray, metric: Metric):
    """Realised r and h⊥ (true metres) of triangles (a, b, c), (k, 2) each (their implied
    metric in true metres), and the metric's own r and h⊥ at their centroids: four (k,)."""
    k = len(a)
    cen = (a + b + c) / 3.0
    pts = np.stack([a, b, c], axis=1).reshape(-1, 2)
    jac = metric.grid.sample(cen)[2]
    _, h, r = element_sizes(pts, np.arange(3 * k).reshape(k, 3), jac)
    want = metric.at(cen)
    return r, h, want.anisotropy, want.h_perp


def _midpoint_lengths(a: np.ndarray, b: np.ndarray, metric: Metric) -> np.ndarray:
    """Metric lengths of segments a → b from the metric at their midpoints only, (k,)."""
    return np.sqrt(quadratic_form(metric.tensor_at(0.5 * (a + b)), b - a))


def _keeps_anisotropy(new: tuple, old: tuple, metric: Metric) -> np.ndarray:
    """A new triangle may be no more elongated than the metric asks at its centroid (with
    :data:`R_SLACK`), and no thinner (with :data:`H_SLACK`), unless the triangle(s) it replaces
    already were (``old``: their largest r and smallest h⊥, (k,) each): a flip or move must not
    buy β with slivers thinner across the slope than any h⊥ asked there. Elongation alone is not
    enough: a move can shrink a triangle in both directions (on coarse, Biscay slope h⊥ min
    1.80 → 1.18 km with r kept below 1.2 × the metric's, where the metric asks ≥ 1.71 km)."""
    r, h, want_r, want_h = _anisotropy(*new, metric)
    r_old, h_old = old
    return (r <= np.maximum(R_SLACK * want_r, r_old)) & (h >= np.minimum(H_SLACK * want_h, h_old))


def _disjoint(order: np.ndarray, owners: list[np.ndarray], m: int) -> np.ndarray:
    """Greedy: of the candidates in ``order`` (best first), those whose triangles (``owners``:
    one (k,) array per triangle slot, -1 for none) no earlier pick has taken."""
    taken = np.zeros(m, bool)
    keep = []
    cols = np.column_stack(owners)
    for i in order:
        tri = cols[i][cols[i] >= 0]
        if not taken[tri].any():
            taken[tri] = True
            keep.append(i)
    return np.asarray(keep, np.int64)


class _State:
    """Triangles, edges and their integrated lengths, kept in step."""

    def __init__(self, points: np.ndarray, triangles: np.ndarray, metric: Metric):
        self.p, self.t, self.metric = points.copy(), triangles.copy(), metric
        self.n = len(points)
        self.edges, self.ee = edge_index(self.t, self.n)
        self.keys = _keys(self.edges, self.n)
        self.L = segment_lengths(self.p[self.edges[:, 0]], self.p[self.edges[:, 1]], metric)
        count = np.bincount(self.ee.ravel(), minlength=len(self.edges))
        self.boundary = np.zeros(self.n, bool)
        self.boundary[self.edges[count == 1].ravel()] = True

    def length(self, u, v):
        return self.L[np.searchsorted(self.keys, np.minimum(u, v) * self.n + np.maximum(u, v))]

    def beta(self):
        return shape_gauge(self.L[self.ee])

    def reindex(self, moved: np.ndarray | None = None):
        """Rebuild the edge index after flips (reusing known lengths), or re-integrate the edges
        at the ``moved`` vertices."""
        if moved is None:
            old_keys, old_L = self.keys, self.L
            self.edges, self.ee = edge_index(self.t, self.n)
            self.keys = _keys(self.edges, self.n)
            pos = np.clip(np.searchsorted(old_keys, self.keys), 0, len(old_keys) - 1)
            have = old_keys[pos] == self.keys
            self.L = np.empty(len(self.keys))
            self.L[have] = old_L[pos[have]]
            new = ~have
        else:
            hit = np.zeros(self.n, bool)
            hit[moved] = True
            new = hit[self.edges].any(axis=1)
        e = self.edges[new]
        self.L[new] = segment_lengths(self.p[e[:, 0]], self.p[e[:, 1]], self.metric)


def _flip_round(s: _State) -> int:
    t, m = s.t, len(s.t)
    beta = s.beta()
    flat = s.ee.ravel()
    order = np.argsort(flat, kind="stable")
    count = np.bincount(flat, minlength=len(s.edges))
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    interior = np.flatnonzero(count == 2)
    h1, h2 = order[start[interior]], order[start[interior] + 1]
    t1, k1, t2, k2 = h1 // 3, h1 % 3, h2 // 3, h2 % 3
    sel = np.minimum(beta[t1], beta[t2]) < BELOW
    t1, k1, t2, k2 = t1[sel], k1[sel], t2[sel], k2[sel]
    # t1 = (p, q, a) and t2 = (q, p, b), both counter-clockwise; the flip gives (a, p, b), (b, q, a)
    p, q, a = t[t1, k1], t[t1, (k1 + 1) % 3], t[t1, (k1 + 2) % 3]
    b = t[t2, (k2 + 2) % 3]
    P = s.p
    old = np.minimum(beta[t1], beta[t2])
    ok = (signed_areas(P[a], P[p], P[b]) > 0) & (signed_areas(P[b], P[q], P[a]) > 0)
    nk = np.minimum(a, b) * s.n + np.maximum(a, b)
    pos = np.clip(np.searchsorted(s.keys, nk), 0, len(s.keys) - 1)
    ok &= s.keys[pos] != nk
    i = np.flatnonzero(ok)
    if not len(i):
        return 0
    ab = segment_lengths(P[a[i]], P[b[i]], s.metric)
    b1 = shape_gauge(np.column_stack([s.length(a[i], p[i]), s.length(p[i], b[i]), ab]))
    b2 = shape_gauge(np.column_stack([s.length(b[i], q[i]), s.length(q[i], a[i]), ab]))
    gain = np.minimum(b1, b2) - old[i]
    good = gain > MIN_GAIN
    i, gain = i[good], gain[good]
    if len(i):
        o1 = _anisotropy(P[p[i]], P[q[i]], P[a[i]], s.metric)
        o2 = _anisotropy(P[q[i]], P[p[i]], P[b[i]], s.metric)
        old = (np.maximum(o1[0], o2[0]), np.minimum(o1[1], o2[1]))
        keep = (_keeps_anisotropy((P[a[i]], P[p[i]], P[b[i]]), old, s.metric)
                & _keeps_anisotropy((P[b[i]], P[q[i]], P[a[i]]), old, s.metric))
        i, gain = i[keep], gain[keep]
    if not len(i):
        return 0
    pick = i[_disjoint(np.argsort(-gain, kind="stable"), [t1[i], t2[i]], m)]
    # two flips of disjoint pairs could still make the same new edge: keep the first of each
    pick = pick[np.sort(np.unique(nk[pick], return_index=True)[1])]
    t[t1[pick]] = np.column_stack([a[pick], p[pick], b[pick]])
    t[t2[pick]] = np.column_stack([b[pick], q[pick], a[pick]])
    s.reindex()
    return len(pick)


def _move_round(s: _State) -> int:
    t, P, M = s.t, s.p, s.metric
    beta = s.beta()
    worst = np.full(s.n, np.inf)
    np.minimum.at(worst, t.ravel(), np.repeat(beta, 3))
    cand = np.flatnonzero((worst < BELOW) & ~s.boundary)
    if not len(cand):
        return 0
    # incidence rows: (candidate vertex, one of its triangles) with the opposite edge (u, w)
    is_c = np.zeros(s.n, bool)
    is_c[cand] = True
    tri_i, slot = np.nonzero(is_c[t])
    v = t[tri_i, slot]
    u, w = t[tri_i, (slot + 1) % 3], t[tri_i, (slot + 2) % 3]
    order = np.argsort(v, kind="stable")
    tri_i, v, u, w = tri_i[order], v[order], u[order], w[order]
    verts, first = np.unique(v, return_index=True)
    # target 1: mean apex of the metric-equilateral triangle on each opposite edge
    mid = 0.5 * (P[u] + P[w])
    g = M.tensor_at(mid)  # (r, 3) [m11, m12, m22]
    e = P[w] - P[u]
    nx, ny = -e[:, 1], e[:, 0]  # v lies to the left of u → w
    det = g[:, 0] * g[:, 2] - g[:, 1] ** 2
    d = np.column_stack([(g[:, 2] * nx - g[:, 1] * ny) / det, (g[:, 0] * ny - g[:, 1] * nx) / det])
    dl, el = np.sqrt(quadratic_form(g, d)), np.sqrt(quadratic_form(g, e))
    apex = mid + d * (0.5 * np.sqrt(3.0) * el / dl)[:, None]
    cnt = np.diff(np.append(first, len(v)))
    ideal = np.add.reduceat(apex, first, axis=0) / cnt[:, None]
    # target 2: centroid of the neighbours (each counted twice: as u and as w)
    centre = np.add.reduceat(0.5 * (P[u] + P[w]), first, axis=0) / cnt[:, None]
    here = P[verts]
    targets = np.stack([here + f * (tgt - here) for tgt in (ideal, centre) for f in MOVE_STEPS])
    k = len(targets)  # (k, nv, 2)
    row_vertex = np.repeat(np.arange(len(verts)), cnt)
    c = targets[:, row_vertex]  # (k, r, 2)
    cu = c.reshape(-1, 2)
    Uu = np.tile(P[u], (k, 1))
    Ww = np.tile(P[w], (k, 1))
    pos_ok = (signed_areas(cu, Uu, Ww) > 0).reshape(k, -1)
    luw = s.length(u, w)
    # choose each vertex's target on lengths from one metric sample per new edge (a sixth of
    # the cost of the integrated rule), then judge the chosen one with the integrated lengths
    quick = shape_gauge(np.column_stack([_midpoint_lengths(cu, Uu, M), np.tile(luw, k),
                                         _midpoint_lengths(cu, Ww, M)])).reshape(k, -1)
    # Each vertex takes its best target (by the worst quick β of its triangles) among those
    # that keep every triangle positive and within the anisotropy guard. The guard costs a
    # metric sample and an implied metric per triangle, so it is asked only of each vertex's
    # best remaining target, then of the next where that fails: the same choice as guarding
    # every target first, at a fraction of the samples.
    score = np.minimum.reduceat(np.where(pos_ok, quick, -1.0), first, axis=1)  # (k, nv)
    score[~np.logical_and.reduceat(pos_ok, first, axis=1)] = -1.0
    ranked = np.argsort(-score, axis=0, kind="stable")  # (k, nv) targets, best first
    old = _anisotropy(P[v], P[u], P[w], M)[:2]  # each row's triangle: its r and h⊥
    best = np.full(len(verts), -1, np.int64)
    for rank in range(k):
        undecided = np.flatnonzero((best < 0) & (score[ranked[rank], np.arange(len(verts))] > -1.0))
        if not len(undecided):
            break
        cand_t = ranked[rank, undecided]
        rows = np.flatnonzero(np.isin(row_vertex, undecided))
        pick_t = np.zeros(len(verts), np.int64)
        pick_t[undecided] = cand_t
        cr = targets[pick_t[row_vertex[rows]], row_vertex[rows]]
        guard = _keeps_anisotropy((cr, P[u[rows]], P[w[rows]]), (old[0][rows], old[1][rows]), M)
        passed = np.ones(len(verts), bool)
        np.logical_and.at(passed, row_vertex[rows], guard)
        best[undecided[passed[undecided]]] = cand_t[passed[undecided]]
    valid = np.repeat(best >= 0, cnt)
    best = np.maximum(best, 0)
    cb = targets[best, np.arange(len(verts))][row_vertex]  # (r, 2) the chosen target per row
    b = shape_gauge(np.column_stack([segment_lengths(cb, P[u], M), luw, segment_lengths(cb, P[w], M)]))
    ball = np.minimum.reduceat(np.where(valid, b, -1.0), first)
    gain = ball - worst[verts]
    good = np.flatnonzero(gain > MIN_GAIN)
    if not len(good):
        return 0
    # vertices that share no triangle move together: mark each good vertex's triangles
    owners = [np.full(len(good), -1, np.int64) for _ in range(int(cnt.max()))]
    for j in range(int(cnt.max())):
        has = cnt[good] > j
        owners[j][has] = tri_i[first[good[has]] + j]
    pick = good[_disjoint(np.argsort(-gain[good], kind="stable"), owners, len(t))]
    P[verts[pick]] = targets[best[pick], pick]
    s.reindex(moved=verts[pick])
    return len(pick)


def _centroid_beta(points: np.ndarray, triangles: np.ndarray, metric: Metric) -> np.ndarray:
    """β (eq. 8) of each triangle in the metric at its centroid, (m,): one sample per element."""
    p = points[triangles]
    g = metric.tensor_at(p.mean(axis=1))
    e = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 1], p[:, 0] - p[:, 2]], axis=1)  # (m, 3, 2)
    return shape_gauge(np.sqrt(quadratic_form(g[:, None, :], e)))


def _region(mesh: Mesh, metric: Metric, workers: int | None = None) -> np.ndarray:
    """Indices of the triangles worked on: those with β below :data:`SELECT` in the metric at
    their centroid (a cheap screen, one sample per element, spread over ``workers`` forked
    processes on big meshes), grown by :data:`RINGS` rings of neighbours through shared
    vertices."""
    from ..executor import parallel_ranges

    t = mesh.triangles

    def screen(start: int, stop: int) -> np.ndarray:
        return _centroid_beta(mesh.points, t[start:stop], metric) < SELECT

    take = np.concatenate(parallel_ranges(screen, len(t), workers))
    for _ in range(RINGS):
        hit = np.zeros(mesh.n_vertices, bool)
        hit[t[take].ravel()] = True
        take = hit[t].any(axis=1)
    return np.flatnonzero(take)


#: A region of at least this many elements is worked on in :data:`PARTS` parts at once (forked
#: children, each part's rim fixed), then along the seams between them; below it, in one piece.
#: The split depends on the region only, never on the machine's cores.
SPLIT_ABOVE = 8_000
PARTS = 2
#: Element layers around the parts' shared vertices worked on after the parts.
SEAM_LAYERS = 3


def _iter_work(points: np.ndarray, triangles: np.ndarray, region: np.ndarray, metric: Metric):
    """Flip and move inside ``region`` (element indices); its rim vertices stay and its rim edges
    are not flipped. Yields (round, total, flips, moves) after every round; returns
    (local vertex ids (l,), their new points (l, 2), the region's new triangles (r, 3) in global
    ids, flips, moves)."""
    local, sub_t = np.unique(triangles[region], return_inverse=True)
    s = _State(points[local], sub_t.reshape(-1, 3), metric)
    total = FLIP_ROUNDS + MOVE_ROUNDS
    flips = moves = 0
    for r in range(FLIP_ROUNDS):
        k = _flip_round(s)
        flips += k
        yield r + 1, total, flips, moves
        if not k:
            break
    for r in range(MOVE_ROUNDS):
        k = _move_round(s)
        moves += k
        flips += _flip_round(s) if k else 0  # a move can make a flip worth it again
        yield FLIP_ROUNDS + r + 1, total, flips, moves
        if not k:
            break
    return local, s.p, local[s.t], flips, moves


def _work(points, triangles, region, metric):
    """:func:`_iter_work` to the end (in a forked child for one part)."""
    gen = _iter_work(points, triangles, region, metric)
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            return stop.value


def iter_optimise(mesh: Mesh, metric: Metric, projector,
                  t0: float | None = None) -> Generator[Progress, None, tuple[Mesh, dict]]:
    """Flip and move where β < :data:`BELOW` in ``metric``; yields Progress.

    Only a region around the poor elements is worked on (:func:`_region`); the vertices on its
    rim stay where they are and its rim edges are not flipped, so the rest of the mesh is
    untouched and the cost follows the number of poor elements, not the mesh size. A big region
    is worked on in :data:`PARTS` parts at once, then along their seams (:data:`SPLIT_ABOVE`).
    ``projector`` (:class:`~meshviz.core.geo.projection.Projector`) gives the moved vertices'
    lon/lat. Returns (mesh, {"flips", "moves", "vertices_moved", "region_elements"}). The mesh has
    the same vertices (interior ones possibly moved), the same boundary edges and tags and the
    same number of triangles; ``mesh`` is not modified.
    """
    from ..executor import fork_map
    from .passes import split_labels
    from .submesh import layers_from

    t0 = time.perf_counter() if t0 is None else t0
    region = _region(mesh, metric)
    points, triangles = mesh.points.copy(), mesh.triangles.copy()
    flips = moves = 0

    def apply(out):
        local, p, t, f, m = out
        points[local] = p
        return t, f, m

    pieces = [region]
    if len(region) >= SPLIT_ABOVE:
        labels = split_labels(points, triangles[region], 0, PARTS)
        parts = [region[labels == g] for g in range(PARTS)]
        gen = fork_map(_work, [(points, triangles, part, metric) for part in parts])
        while True:
            try:
                tick = next(gen)
            except StopIteration as stop:
                outs = stop.value
                break
            yield Heartbeat("optimise", 0, 1, mesh.n_vertices, mesh.n_elements, time.perf_counter() - t0,
                            f"flips and vertex moves in {PARTS} parts: {tick.seconds:.0f} s", running=tick.seconds)
        for part, out in zip(parts, outs):
            t, f, m = apply(out)
            triangles[part] = t
            flips += f
            moves += m
        # the seams: elements near the vertices the parts share, which stayed put
        count = [np.bincount(triangles[part].ravel(), minlength=len(points)) > 0 for part in parts]
        shared = np.flatnonzero(np.sum(count, axis=0) > 1)
        in_region = np.zeros(len(triangles), bool)
        in_region[region] = True
        near = layers_from(triangles, len(points), shared, SEAM_LAYERS) & in_region
        pieces = [np.flatnonzero(near)] if near.any() else []
    for piece in pieces:
        gen = _iter_work(points, triangles, piece, metric)
        base_f, base_m = flips, moves
        while True:
            try:
                rnd, total, f, m = next(gen)
            except StopIteration as stop:
                t, f, m = apply(stop.value)
                triangles[piece] = t
                flips, moves = base_f + f, base_m + m
                break
            yield Progress("optimise", rnd, total, mesh.n_vertices, mesh.n_elements, time.perf_counter() - t0,
                           f"{base_m + m:,} vertex moves, {base_f + f:,} edge flips in the integrated metric")
    moved = np.flatnonzero((points != mesh.points).any(axis=1))
    lonlat = mesh.lonlat.copy()
    if len(moved):
        lon, lat = projector.inverse(points[moved, 0], points[moved, 1])
        lonlat[moved] = np.column_stack([lon, lat])
    out = dataclasses.replace(mesh, points=points, triangles=triangles, lonlat=lonlat)
    return out, {"flips": flips, "moves": moves, "vertices_moved": int(len(moved)),
                 "region_elements": int(len(region))}
