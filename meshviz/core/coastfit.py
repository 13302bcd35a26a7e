"""Keep a remeshed coastline on the 0 m isobath, within the Hausdorff bound.

MMG2D places the coast's vertices best when it may move them (the coast edges not required,
its Hausdorff parameter bounding how far the boundary may stray): on coarse this cuts the
elements with β < 0.5 that touch the coast from 818 to about 330. But MMG2D moves the boundary
relative to its *input* polyline, pass after pass, and cuts corners in narrow straits. So after
every pass each coast vertex is put back on the source isobath (the nearest point of its own
ring; interior vertices of elements that would invert are relaxed first), and after the last
pass every coast edge is checked against the source vertices it spans: where one strays more
than ``hausdorff × edge length`` from the chord, that vertex is inserted on the edge
(:func:`close_coast`). The bound then holds for the finished mesh, as it did for the first
discretisation, and :func:`deviation` measures it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from .domain import Domain
from .mesh import COAST, signed_areas


def boundary_loops(edges: np.ndarray) -> list[np.ndarray]:
    """The closed loops of an unordered set of boundary edges (k, 2): vertex sequences.

    Every vertex of a one-tile mesh's boundary has exactly two boundary edges, so each connected
    component is one cycle; loops come in order of their smallest vertex, each starting there.
    A tile's boundary may pinch (a vertex with four boundary edges, where two faces of one tile
    touch): the walk follows unused edges, so such a vertex simply closes one loop and opens
    another.
    """
    nbr: dict[int, list[tuple[int, int]]] = {}
    for k, (a, b) in enumerate(edges.tolist()):
        nbr.setdefault(a, []).append((b, k))
        nbr.setdefault(b, []).append((a, k))
    used = np.zeros(len(edges), bool)
    loops = []
    for start in sorted(nbr):
        for first, k0 in nbr[start]:
            if used[k0]:
                continue
            used[k0] = True
            loop = [start]
            cur = first
            while cur != start:
                loop.append(cur)
                nxt = next(((v, k) for v, k in nbr[cur] if not used[k]), None)
                if nxt is None:  # an open chain (not a valid boundary): stop here
                    break
                used[nxt[1]] = True
                cur = nxt[0]
            loops.append(np.asarray(loop, np.int64))
    return loops


def _area(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    p = points[tri]
    return signed_areas(p[:, 0], p[:, 1], p[:, 2])


@dataclass(frozen=True, eq=False)
class Isobath:
    """The source rings of a :class:`Domain` (projected metres), for snapping and deviations."""

    domain: Domain

    @cached_property
    def rings(self) -> list[np.ndarray]:
        """Closed polylines, (p + 1, 2) each (first point repeated)."""
        return [np.vstack([r.xy, r.xy[:1]]) for r in self.domain.rings]

    @cached_property
    def _segments(self):
        a = np.vstack([r[:-1] for r in self.rings])
        b = np.vstack([r[1:] for r in self.rings])
        ring = np.concatenate([np.full(len(r) - 1, i) for i, r in enumerate(self.rings)])
        index = np.concatenate([np.arange(len(r) - 1) for r in self.rings])
        tree = shapely.STRtree(shapely.linestrings(np.stack([a, b], axis=1)))
        return a, b, ring, index, tree

    @cached_property
    def _ring_trees(self) -> list:
        a, b, _, _, _ = self._segments
        out, start = [], 0
        for r in self.rings:
            stop = start + len(r) - 1
            out.append((start, shapely.STRtree(shapely.linestrings(np.stack([a[start:stop], b[start:stop]], axis=1)))))
            start = stop
        return out

    @cached_property
    def _vertices(self) -> tuple[np.ndarray, np.ndarray]:
        """All source vertices (v, 2) and each ring's offset into them (r + 1,)."""
        starts = np.concatenate([[0], np.cumsum([len(r) - 1 for r in self.rings])])
        return np.vstack([r[:-1] for r in self.rings]), starts

    def nearest(self, xy: np.ndarray, ring: np.ndarray | None = None):
        """Nearest isobath point of each point (n, 2): (xy (n, 2), ring (n,), param (n,), dist).

        ``param`` is the float vertex index along the ring. With ``ring`` (n,) given, each point
        is projected onto that ring only.
        """
        a, b, seg_ring, seg_index, tree = self._segments
        if ring is None:
            _, seg = tree.query_nearest(shapely.points(xy), all_matches=False)
        else:
            seg = np.empty(len(xy), np.int64)
            for r in np.unique(ring):
                sel = np.flatnonzero(ring == r)
                start, sub = self._ring_trees[r]
                _, s = sub.query_nearest(shapely.points(xy[sel]), all_matches=False)
                seg[sel] = start + s
        pa, pb = a[seg], b[seg]
        d = pb - pa
        t = np.clip(np.einsum("ij,ij->i", xy - pa, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
        q = pa + t[:, None] * d
        return q, seg_ring[seg], seg_index[seg] + t, np.hypot(*(xy - q).T)

    def spans(self, ring: np.ndarray, u0: np.ndarray, u1: np.ndarray):
        """The source vertices strictly between params u0 and u1 (the shorter way round) of
        ``ring``, for k chords at once: (chord (s,), ring vertex index (s,), global index (s,)),
        in order along each ring."""
        verts, starts = self._vertices
        n = starts[ring + 1] - starts[ring]
        fwd, back = (u1 - u0) % n, (u0 - u1) % n
        lo = np.where(fwd <= back, u0, u1)
        first = np.floor(lo).astype(np.int64) + 1
        count = np.maximum(np.ceil(lo + np.minimum(fwd, back)).astype(np.int64) - first, 0)
        chord = np.repeat(np.arange(len(ring)), count)
        offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        idx = (first[chord] + offset) % n[chord]
        return chord, idx, starts[ring[chord]] + idx

    def chord_deviation(self, ring, u0, u1, a, b):
        """Per chord a → b ((k, 2) each) over ``ring`` from u0 to u1 (see :meth:`spans`): the
        largest distance of a source vertex it spans, divided by its length (k,), and that
        vertex's index in its ring (−1 where the chord spans none)."""
        chord, idx, g = self.spans(ring, u0, u1)
        pts = self._vertices[0][g]
        ab = b - a
        ln2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        ap = pts - a[chord]
        t = np.clip(np.einsum("ij,ij->i", ap, ab[chord]) / ln2[chord], 0, 1)
        ratio = np.hypot(*(ap - t[:, None] * ab[chord]).T) / np.sqrt(ln2[chord])
        worst = np.zeros(len(ring))
        np.maximum.at(worst, chord, ratio)
        arg = np.full(len(ring), -1, np.int64)
        hit = (ratio == worst[chord]) & (ratio > 0)
        arg[chord[hit]] = idx[hit]
        return worst, arg

    def span_deviation(self, ring: int, u0: float, u1: float, chord_a, chord_b):
        """Distances of one chord's span vertices from the chord a → b, divided by its length:
        (ratios (s,), ring vertex indices (s,)), in order along the ring."""
        _, idx, g = self.spans(np.array([ring]), np.array([u0]), np.array([u1]))
        pts = self._vertices[0][g]
        ab = chord_b - chord_a
        ln = float(np.hypot(*ab))
        t = np.clip((pts - chord_a) @ ab / max(ln * ln, 1e-300), 0, 1)
        return np.hypot(*(pts - chord_a - t[:, None] * ab).T) / max(ln, 1e-300), idx


def snap_coast(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray, tags: np.ndarray,
               isobath: Isobath) -> tuple[np.ndarray, dict]:
    """Move every coast vertex onto its ring of the isobath, unless that inverts a triangle.

    A vertex's ring is the one most of its boundary loop is nearest to (so a vertex is never
    pulled across a narrow strait onto the other shore). Vertices shared with non-coast edges
    (the ends of the open boundary) stay. Returns the new points and figures: ``moved``,
    ``kept`` (moves refused because they would invert an element), ``max_offset`` (m, before).
    """
    coast = np.unique(edges[tags == COAST].ravel())
    fixed = np.unique(edges[tags != COAST].ravel())
    movable = np.setdiff1d(coast, fixed)
    ring_of = np.full(len(points), -1, np.int64)
    is_fixed = np.zeros(len(points), bool)
    is_fixed[fixed] = True
    for loop in boundary_loops(edges):
        # One ring per run of coast between fixed vertices: a tile's loop can join the coasts of
        # several rings (mainland and islands) through its cut edges.
        for run in _runs_between(loop, is_fixed[loop]):
            _, r, _, _ = isobath.nearest(points[run])
            ring_of[run] = np.bincount(r).argmax()
    out = points.copy()
    if not len(movable):
        return out, {"moved": 0, "kept": 0, "max_offset": 0.0}
    q, _, _, dist = isobath.nearest(points[movable], ring_of[movable])
    out[movable] = q
    on_boundary = np.zeros(len(points), bool)
    on_boundary[edges.ravel()] = True
    kept = np.zeros(len(points), bool)
    for _ in range(6):
        bad = _area(out, triangles) <= 0
        if not bad.any():
            break
        # Untangle: move the interior vertices of inverted elements to their neighbours' mean.
        inner = np.unique(triangles[bad].ravel())
        inner = inner[~on_boundary[inner]]
        if not len(inner):
            break
        out[inner] = _neighbour_mean(out, triangles, inner)
    while True:
        # Still inverted: put those elements' vertices back (the input mesh was valid).
        bad = _area(out, triangles) <= 0
        if not bad.any():
            break
        undo = np.unique(triangles[bad].ravel())
        out[undo] = points[undo]
        kept[np.intersect1d(undo, movable)] = True
    return out, {"moved": int(len(movable) - kept.sum()), "kept": int(kept.sum()),
                 "max_offset": float(dist.max(initial=0.0))}


def _runs_between(loop: np.ndarray, fixed: np.ndarray) -> list[np.ndarray]:
    """``loop`` (a closed vertex sequence) cut at its ``fixed`` vertices into runs (each fixed
    vertex ends one run and starts the next); the whole loop when none is fixed."""
    cut = np.flatnonzero(fixed)
    if not len(cut):
        return [loop]
    rolled = np.roll(loop, -int(cut[0]))
    marks = np.flatnonzero(np.roll(fixed, -int(cut[0])))
    bounds = list(marks) + [len(loop)]
    return [np.r_[rolled[a:b], rolled[b % len(loop)]] for a, b in zip(bounds[:-1], bounds[1:])]


def _neighbour_mean(points: np.ndarray, triangles: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Mean position of each vertex's neighbours (over the triangles touching it), (v, 2)."""
    sel = np.isin(triangles, vertices).any(axis=1)
    tri = triangles[sel]
    acc = np.zeros((len(points), 2))
    cnt = np.zeros(len(points))
    for i in range(3):
        for j in (1, 2):
            np.add.at(acc, tri[:, i], points[tri[:, (i + j) % 3]])
            np.add.at(cnt, tri[:, i], 1.0)
    return acc[vertices] / cnt[vertices, None]


def deviation(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, isobath: Isobath) -> dict:
    """How far the mesh coast strays from the isobath, relative to the local edge length.

    ``max_deviation``: over the coast edges whose ends lie on one ring of the isobath, the
    largest distance from a source vertex between them to their chord, divided by the chord's
    length (the Hausdorff bound's measure, as for the first discretisation); ``off_isobath``:
    coast vertices not on the isobath (moves refused because they would invert an element) and
    their largest distance, m, and its ratio to the vertex's longer coast edge.
    """
    coast = np.flatnonzero(tags == COAST)
    tol = 1e-6 * (1.0 + np.abs(points).max())
    _, ring, u, dist = isobath.nearest(points[edges[coast].ravel()])
    ring, u, dist = ring.reshape(-1, 2), u.reshape(-1, 2), dist.reshape(-1, 2)
    length = np.hypot(*(points[edges[coast, 1]] - points[edges[coast, 0]]).T)
    off_ratio = (dist / length[:, None]).max(initial=0.0)
    on = (dist < tol).all(axis=1) & (ring[:, 0] == ring[:, 1])
    e = edges[coast[on]]
    dev, _ = isobath.chord_deviation(ring[on, 0], u[on, 0], u[on, 1], points[e[:, 0]], points[e[:, 1]])
    worst = float(dev.max(initial=0.0))
    off = np.unique(edges[coast][dist >= tol])
    return {"max_deviation": worst, "off_isobath": int(len(off)),
            "off_isobath_max_m": float(dist.max(initial=0.0)), "off_isobath_max_ratio": float(off_ratio)}


def violations(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, isobath: Isobath,
               hausdorff: float) -> np.ndarray:
    """Coast edges beyond the bound — a spanned source vertex farther than ``hausdorff`` × the
    chord from it, or an end off the isobath — as their end points (k, 2, 2)."""
    coast = np.flatnonzero(tags == COAST)
    tol = 1e-6 * (1.0 + np.abs(points).max())
    _, ring, u, dist = isobath.nearest(points[edges[coast].ravel()])
    ring, u, dist = ring.reshape(-1, 2), u.reshape(-1, 2), dist.reshape(-1, 2)
    on = (dist < tol).all(axis=1) & (ring[:, 0] == ring[:, 1])
    bad = ~on
    e = edges[coast[on]]
    dev, _ = isobath.chord_deviation(ring[on, 0], u[on, 0], u[on, 1], points[e[:, 0]], points[e[:, 1]])
    bad[np.flatnonzero(on)[dev > hausdorff * (1 + 1e-9)]] = True
    return points[edges[coast[bad]]]


class CoastPins:
    """Coast edges MMG2D must keep: narrow necks, and where a pass cut off a feature anyway.

    MMG2D sometimes collapses a whole inlet in one pass (the Jade Bight, 53.3°N 8.3°E, on coarse
    and fine: a 20 km inlet behind a 5 km chord), which no local split can undo. Where the sea is
    narrower than its coast edges are long (:meth:`pin_necks`) the coast is kept from the start;
    if a pass still cuts off a feature, it is run again from its input with the coast edges near
    the cut required (:meth:`pin_near`). Edges are remembered by their end points' coordinates,
    which MMG2D keeps exactly for required edges.
    """

    def __init__(self) -> None:
        self._pairs: set[tuple] = set()

    def __len__(self) -> int:
        return len(self._pairs)

    @staticmethod
    def _keys(points: np.ndarray, edges: np.ndarray) -> list[tuple]:
        a = [tuple(r) for r in points[edges[:, 0]].tolist()]
        b = [tuple(r) for r in points[edges[:, 1]].tolist()]
        return [(x, y) if x <= y else (y, x) for x, y in zip(a, b)]

    def required(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray) -> np.ndarray:
        """(k,) bool: the edges MMG2D may not move — every non-coast edge and the pinned ones."""
        req = tags != COAST
        if self._pairs:
            req |= np.array([k in self._pairs for k in self._keys(points, edges)])
        return req

    def pin_necks(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                  factor: float = 1.0, gap: int = 4) -> int:
        """Pin coast edges closer than ``factor`` × their length to another boundary edge more
        than ``gap`` edges away along the boundary (the far shore of a neck, a strait or an
        inlet's mouth). Returns how many were pinned. On coarse: 130 of 3 351, and no pass has
        to be run again (without: the Jade Bight, once per run)."""
        pos = np.full(len(points), -1)
        loop_of = np.full(len(points), -1)
        size = []
        for k, loop in enumerate(boundary_loops(edges)):
            loop_of[loop], pos[loop] = k, np.arange(len(loop))
            size.append(len(loop))
        size = np.asarray(size)
        a, b = points[edges[:, 0]], points[edges[:, 1]]
        length = np.hypot(*(b - a).T)
        lines = shapely.linestrings(np.stack([a, b], axis=1))
        i, j = shapely.STRtree(lines).query(shapely.buffer(lines, factor * length), predicate="intersects")
        li, lj = loop_of[edges[i, 0]], loop_of[edges[j, 0]]
        d_along = np.abs(pos[edges[i, 0]] - pos[edges[j, 0]])
        d_along = np.minimum(d_along, size[li] - d_along)
        far = (li != lj) | (d_along > gap)
        i, j = i[far], j[far]
        near = shapely.distance(lines[i], lines[j]) < factor * np.minimum(length[i], length[j])
        sel = np.zeros(len(edges), bool)
        sel[i[near]] = sel[j[near]] = True
        sel &= tags == COAST
        self._pairs.update(self._keys(points, edges[sel]))
        return int(sel.sum())

    def pin_near(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                 chords: np.ndarray, factor: float = 2.0) -> None:
        """Pin the coast edges of this mesh within ``factor`` × each chord's length of it."""
        coast = np.flatnonzero(tags == COAST)
        lines = shapely.linestrings(points[edges[coast]])
        bad = shapely.linestrings(chords)
        length = np.hypot(*(chords[:, 1] - chords[:, 0]).T)
        _, hit = shapely.STRtree(lines).query(shapely.buffer(bad, factor * length), predicate="intersects")
        self._pairs.update(self._keys(points, edges[coast[np.unique(hit)]]))


def _owners(triangles: np.ndarray, edges: np.ndarray, n: int) -> dict[tuple[int, int], int]:
    """The triangle of each boundary edge (k, 2), as {(lo, hi): triangle index} (vectorised)."""
    key = np.concatenate([np.minimum(triangles[:, i], triangles[:, (i + 1) % 3]) * n
                          + np.maximum(triangles[:, i], triangles[:, (i + 1) % 3]) for i in range(3)])
    tri_of = np.tile(np.arange(len(triangles)), 3)
    want = edges.min(axis=1) * n + edges.max(axis=1)
    order = np.argsort(key)
    pos = order[np.searchsorted(key[order], want)]
    return {(int(w // n), int(w % n)): int(tri_of[p]) for w, p in zip(want, pos)}


_BUSY = "busy"


def _patch_split(points, triangles, t, a, b, p, pid, busy):
    """Insert ``p`` (id ``pid``) on boundary edge a → b of triangle ``t`` by re-triangulating a
    patch around ``t`` (constrained Delaunay of its outline with p on it): first ``t`` and its
    edge neighbours, then every triangle at its third vertex, then at any of its vertices.

    Returns (replaced triangle ids, new triangles); :data:`_BUSY` when the patch overlaps
    triangles already changed this round (``busy``: retry next round); None when no patch can
    take p validly.
    """
    c = int(next(x for x in triangles[t].tolist() if x not in (a, b)))
    touches = [(triangles == v).any(axis=1) for v in (a, b, c)]
    edge_nb = (touches[1] & touches[2]) | (touches[2] & touches[0])
    for sel in (edge_nb, touches[2], touches[0] | touches[1] | touches[2]):
        patch = sorted(set(np.flatnonzero(sel).tolist()) | {t})
        if busy.intersection(patch):
            return _BUSY
        out = _retriangulated(points, triangles[patch], a, b, p, pid)
        if out is not None:
            return patch, out
    return None


def _retriangulated(points, tris, a, b, p, pid):
    """The triangles ``tris`` (ccw) re-triangulated with ``p`` inserted on their outline edge
    a → b, or None if their outline is not one simple loop through a → b or the result would
    not be valid."""
    count: dict[tuple[int, int], int] = {}
    directed = []
    for q in tris.tolist():
        for i in range(3):
            e = (q[i], q[(i + 1) % 3])
            directed.append(e)
            count[(min(e), max(e))] = count.get((min(e), max(e)), 0) + 1
    outline = [e for e in directed if count[(min(e), max(e))] == 1]
    nxt = dict(outline)
    if len(nxt) != len(outline) or nxt.get(a) != b:
        return None  # the outline pinches at a vertex, or a → b is not on it
    loop, v = [a], b
    while v != a and len(loop) <= len(nxt):
        loop.append(v)
        v = nxt.get(v)
    if v != a or len(loop) != len(nxt):
        return None  # more than one loop (a hole in the patch)
    ids = [a, pid] + loop[1:]
    xy = np.vstack([points[a], p, points[loop[1:]]])
    poly = shapely.Polygon(xy)
    if not poly.is_valid:
        return None
    parts = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
    coords = shapely.get_coordinates(shapely.get_exterior_ring(parts)).reshape(-1, 4, 2)[:, :3]
    lookup = {tuple(q): i for i, q in enumerate(xy.tolist())}
    try:
        local = np.array([[lookup[tuple(q)] for q in tr] for tr in coords.tolist()])
    except KeyError:
        return None
    local = np.where((_area(xy, local) < 0)[:, None], local[:, [0, 2, 1]], local)
    # The patch's interior vertices (the third vertex, for a vertex star) are dropped with it.
    area = _area(xy, local)
    if (area <= 0).any() or not np.isclose(area.sum(), poly.area, rtol=1e-9):
        return None
    return [[ids[i] for i in tr] for tr in local.tolist()]


def close_coast(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                isobath: Isobath, hausdorff: float, rounds: int = 16):
    """Split coast edges that stray more than ``hausdorff`` × their length from the isobath.

    For each coast edge whose two vertices lie on the same ring, the source vertices between them
    are measured against the chord; the worst offender above the bound is inserted on the edge
    (the boundary triangle is split in two; a split that would invert an element is not made).
    Where no split of the one triangle is valid, the triangle and its neighbours are
    re-triangulated around the inserted vertex instead (:func:`_patch_split`).
    Returns (points, triangles, edges, tags, figures): ``split`` (insertions), ``refused``
    (edges no insertion could fix), the resulting ``vertices`` and ``elements``, and
    :func:`deviation` of the result.
    """
    points, triangles, edges, tags = points.copy(), triangles.copy(), edges.copy(), tags.copy()
    split = 0
    refused: set[tuple[int, int]] = set()  # edges (vertex pairs) no candidate could split
    tol = 1e-6 * (1.0 + np.abs(points).max())
    for _ in range(rounds):
        coast = np.flatnonzero(tags == COAST)
        _, ring, u, dist = isobath.nearest(points[edges[coast].ravel()])
        ring, u = ring.reshape(-1, 2), u.reshape(-1, 2)
        on = (dist.reshape(-1, 2) < tol).all(axis=1) & (ring[:, 0] == ring[:, 1])
        todo = []
        e2 = edges[coast[on]]
        dev, _ = isobath.chord_deviation(ring[on, 0], u[on, 0], u[on, 1], points[e2[:, 0]], points[e2[:, 1]])
        for k in np.flatnonzero(on)[dev > hausdorff]:
            e = coast[k]
            a, b = edges[e]
            if (min(a, b), max(a, b)) in refused:
                continue
            d, idx = isobath.span_deviation(int(ring[k, 0]), u[k, 0], u[k, 1], points[a], points[b])
            # candidates: the farthest source vertex first (one Douglas–Peucker step), then the
            # others from the middle of the span outwards
            far = int(np.argmax(d))
            mid = np.argsort(np.abs(np.arange(len(idx)) - 0.5 * (len(idx) - 1)), kind="stable")
            todo.append((e, int(ring[k, 0]), [int(idx[far])] + [int(idx[i]) for i in mid if i != far]))
        if not todo:
            break
        owner = _owners(triangles, edges[[e for e, _, _ in todo]], len(points))
        new_pts, new_tris, new_edges, dropped_t, dropped_e = [], [], [], set(), set()
        for e, r, candidates in todo:
            a, b = (int(x) for x in edges[e])
            t = owner[(min(a, b), max(a, b))]
            if t in dropped_t:
                continue  # its triangle is split already this round; next round
            tri = triangles[t].tolist()
            c = next(x for x in tri if x not in (a, b))
            i = tri.index(a)
            a_, b_ = (a, b) if tri[(i + 1) % 3] == b else (b, a)  # keep the orientation
            pid = len(points) + len(new_pts)
            for v in candidates:  # the first whose split inverts nothing
                p = isobath.rings[r][v]
                trial = np.vstack([points[[a_, b_, c]], p])
                if (_area(trial, np.array([[0, 3, 2], [3, 1, 2]])) > 0).all():
                    patch = ([t], [[a_, pid, c], [pid, b_, c]])
                    break
            else:
                # No candidate fits inside the one triangle: re-triangulate it with its
                # neighbours around the farthest vertex instead.
                p = isobath.rings[r][candidates[0]]
                patch = _patch_split(points, triangles, t, a_, b_, p, pid, dropped_t)
                if patch is _BUSY:
                    continue  # next round
                if patch is None:
                    refused.add((min(a, b), max(a, b)))
                    continue
            new_pts.append(p)
            dropped_t.update(patch[0])
            new_tris += patch[1]
            new_edges += [[a, pid], [pid, b]]
            dropped_e.add(e)
            split += 1
        if not new_pts:
            break
        points = np.vstack([points, new_pts])
        keep_t = np.setdiff1d(np.arange(len(triangles)), list(dropped_t))
        triangles = np.vstack([triangles[keep_t], np.asarray(new_tris, triangles.dtype)])
        keep_e = np.setdiff1d(np.arange(len(edges)), list(dropped_e))
        edges = np.vstack([edges[keep_e], np.asarray(new_edges, edges.dtype)])
        tags = np.concatenate([tags[keep_e], np.full(len(new_edges), COAST, tags.dtype)])
    # Vertices left in no triangle (interior vertices of re-triangulated patches) go.
    used = np.zeros(len(points), bool)
    used[triangles.ravel()] = True
    if not used.all():
        new_id = np.cumsum(used) - 1
        points, triangles, edges = points[used], new_id[triangles], new_id[edges]
    fig = {"split": split, "refused": len(refused), "vertices": len(points),
           "elements": len(triangles), **deviation(points, edges, tags, isobath)}
    return points, triangles, edges, tags, fig
