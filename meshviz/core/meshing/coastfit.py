"""Keep a remeshed coastline on the 0 m isobath, within the Hausdorff bound: the mesh surgery.

MMG2D places the coast's vertices best when it may move them (the coast edges not required,
its Hausdorff parameter bounding how far the boundary may stray): fewer poorly shaped elements
touch the coast, in MMG2D's mesh and after the optimiser (:mod:`meshviz.core.meshing.optimise`;
docs/performance.md, "Constants and the measurements behind them"). But MMG2D moves the
boundary relative to its *input* polyline, pass after pass, and cuts corners in narrow
straits. So after every pass each coast vertex is put back on the source isobath
(:func:`snap_coast`: the nearest point of its own ring; interior vertices of elements the move
inverts are relaxed, and a move that still inverts one is undone), and every coast edge is
checked against the source vertices it spans: where one strays more than
``hausdorff × edge length`` from the chord, that vertex is inserted on the edge
(:func:`close_coast`). The bound then holds for the finished mesh, as it did for the first
discretisation, and :func:`~meshviz.core.meshing.isobath.deviation` measures it.

The isobath and its measures are :mod:`meshviz.core.meshing.isobath`; which coast edges stay fixed,
:mod:`meshviz.core.meshing.coastpins`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from ..mesh import COAST, signed_areas
from .isobath import Isobath, deviation
from .loops import boundary_loops
from .mmg import constrained_delaunay


def _area(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    p = points[tri]
    return signed_areas(p[:, 0], p[:, 1], p[:, 2])


def snap_coast(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray, tags: np.ndarray,
               isobath: Isobath) -> tuple[np.ndarray, dict]:
    """Move every coast vertex onto its ring of the isobath, unless that inverts a triangle.

    A vertex's ring is the one most of its run of coast (between fixed vertices) is nearest to,
    so a vertex is never pulled across a narrow strait onto the other shore, nor a tile's island
    coast onto the mainland's ring. Vertices shared with non-coast edges (the ends of the open
    boundary) stay. Returns the new points and figures: ``moved``,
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


@dataclass(frozen=True, eq=False)
class _Insertion:
    """Vertex ``p`` (2,) (id ``pid``) to insert on the boundary edge a → b of triangle ``t``,
    a → b in the triangle's (ccw) orientation."""

    t: int
    a: int
    b: int
    p: np.ndarray
    pid: int


@dataclass(frozen=True, eq=False)
class _Bound:
    """What a coast edge is measured against: the ``isobath``, the bound ``hausdorff`` × edge
    length, and ``tol`` (m): how far off the isobath a vertex may lie and still count as on it."""

    isobath: Isobath
    hausdorff: float
    tol: float


@dataclass(frozen=True, eq=False)
class _Round:
    """One round's splits: the new vertices (k, 2), triangles and coast edges, the triangle and
    edge ids they replace, and the edges (vertex pairs) no insertion could fix."""

    points: list
    triangles: list
    edges: list
    dropped_triangles: set
    dropped_edges: set
    refused: set

    def applied(self, points, triangles, edges, tags):
        """(points, triangles, edges, tags) with this round's splits made."""
        points = np.vstack([points, self.points])
        keep_t = np.setdiff1d(np.arange(len(triangles)), list(self.dropped_triangles))
        triangles = np.vstack([triangles[keep_t], np.asarray(self.triangles, triangles.dtype)])
        keep_e = np.setdiff1d(np.arange(len(edges)), list(self.dropped_edges))
        edges = np.vstack([edges[keep_e], np.asarray(self.edges, edges.dtype)])
        tags = np.concatenate([tags[keep_e], np.full(len(self.edges), COAST, tags.dtype)])
        return points, triangles, edges, tags


def _patch_split(points, triangles, ins: _Insertion, busy):
    """Insert ``ins.p`` on boundary edge a → b of triangle ``ins.t`` by re-triangulating a
    patch around it (constrained Delaunay of its outline with p on it): first the triangle and
    its edge neighbours, then every triangle at its third vertex, then at any of its vertices.

    Returns (replaced triangle ids, new triangles); :data:`_BUSY` when the patch overlaps
    triangles already changed this round (``busy``: retry next round); None when no patch can
    take p validly.
    """
    t, a, b = ins.t, ins.a, ins.b
    c = int(next(x for x in triangles[t].tolist() if x not in (a, b)))
    touches = [(triangles == v).any(axis=1) for v in (a, b, c)]
    edge_nb = (touches[1] & touches[2]) | (touches[2] & touches[0])
    for sel in (edge_nb, touches[2], touches[0] | touches[1] | touches[2]):
        patch = sorted(set(np.flatnonzero(sel).tolist()) | {t})
        if busy.intersection(patch):
            return _BUSY
        out = _retriangulated(points, triangles[patch], ins)
        if out is not None:
            return patch, out
    return None


def _retriangulated(points, tris, ins: _Insertion):
    """The triangles ``tris`` (ccw) re-triangulated with ``ins.p`` inserted on their outline
    edge a → b, or None if their outline is not one simple loop through a → b or the result
    would not be valid."""
    a, b = ins.a, ins.b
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
    ids = [a, ins.pid] + loop[1:]
    xy = np.vstack([points[a], ins.p, points[loop[1:]]])
    poly = shapely.Polygon(xy)
    if not poly.is_valid:
        return None
    local = constrained_delaunay(poly, xy)
    if local is None:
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
    bound = _Bound(isobath, hausdorff, 1e-6 * (1.0 + np.abs(points).max()))
    for _ in range(rounds):
        todo = _straying(points, edges, tags, bound, refused)
        if not todo:
            break
        step = _split_round(points, triangles, edges, todo, isobath)
        refused |= step.refused
        if not step.points:
            break
        split += len(step.points)
        points, triangles, edges, tags = step.applied(points, triangles, edges, tags)
    points, triangles, edges = _without_unused(points, triangles, edges)
    fig = {"split": split, "refused": len(refused), "vertices": len(points),
           "elements": len(triangles), **deviation(points, edges, tags, isobath)}
    return points, triangles, edges, tags, fig


def _straying(points, edges, tags, bound: _Bound, refused) -> list[tuple[int, int, list[int]]]:
    """The coast edges on one ring that stray beyond the bound, except the ``refused`` vertex
    pairs, as (edge id, ring, candidate source vertices of that ring): the farthest first (one
    Douglas–Peucker step), then the others from the middle of the span outwards."""
    isobath = bound.isobath
    coast = np.flatnonzero(tags == COAST)
    _, ring, u, dist = isobath.nearest(points[edges[coast].ravel()])
    ring, u = ring.reshape(-1, 2), u.reshape(-1, 2)
    on = (dist.reshape(-1, 2) < bound.tol).all(axis=1) & (ring[:, 0] == ring[:, 1])
    todo = []
    e2 = edges[coast[on]]
    dev, _ = isobath.chord_deviation(ring[on, 0], u[on, 0], u[on, 1], points[e2[:, 0]], points[e2[:, 1]])
    for k in np.flatnonzero(on)[dev > bound.hausdorff]:
        e = coast[k]
        a, b = edges[e]
        if (min(a, b), max(a, b)) in refused:
            continue
        d, idx = isobath.span_deviation(int(ring[k, 0]), u[k, 0], u[k, 1], points[a], points[b])
        far = int(np.argmax(d))
        mid = np.argsort(np.abs(np.arange(len(idx)) - 0.5 * (len(idx) - 1)), kind="stable")
        todo.append((e, int(ring[k, 0]), [int(idx[far])] + [int(idx[i]) for i in mid if i != far]))
    return todo


def _split_round(points, triangles, edges, todo, isobath: Isobath) -> _Round:
    """One insertion on each edge of ``todo`` (as :func:`_straying` gives them) whose triangle
    no earlier insertion of this round has changed."""
    owner = _owners(triangles, edges[[e for e, _, _ in todo]], len(points))
    new_pts, new_tris, new_edges, dropped_t, dropped_e = [], [], [], set(), set()
    refused: set[tuple[int, int]] = set()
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
        p = _inside(points[[a_, b_, c]], isobath.rings[r], candidates)
        if p is not None:
            patch = ([t], [[a_, pid, c], [pid, b_, c]])
        else:
            # No candidate fits inside the one triangle: re-triangulate it with its
            # neighbours around the farthest vertex instead.
            p = isobath.rings[r][candidates[0]]
            patch = _patch_split(points, triangles, _Insertion(t, a_, b_, p, pid), dropped_t)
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
    return _Round(new_pts, new_tris, new_edges, dropped_t, dropped_e, refused)


def _inside(corners: np.ndarray, ring: np.ndarray, candidates: list[int]):
    """The first of the ring's ``candidates`` whose insertion on edge a → b of the triangle
    ``corners`` (a, b, c) (3, 2) splits it into two ccw triangles, or None."""
    for v in candidates:
        p = ring[v]
        trial = np.vstack([corners, p])
        if (_area(trial, np.array([[0, 3, 2], [3, 1, 2]])) > 0).all():
            return p
    return None


def _without_unused(points, triangles, edges):
    """(points, triangles, edges) without the vertices left in no triangle (interior vertices
    of re-triangulated patches), renumbered."""
    used = np.zeros(len(points), bool)
    used[triangles.ravel()] = True
    if used.all():
        return points, triangles, edges
    new_id = np.cumsum(used) - 1
    return points[used], new_id[triangles], new_id[edges]
