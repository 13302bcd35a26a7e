"""Round 1's tiles: the sea cut into K tiles of equal predicted work along straight cuts, each cut
clipped to the discrete boundary and discretised once to the metric (see :mod:`meshviz.core.meshing.tiling`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from ...errors import MeshingError
from ...mesh import INTERFACE
from ...metric.paper import Metric, segment_lengths
from ..boundary import Boundary
from ..partition import bisect


def _discretise_span(a: np.ndarray, b: np.ndarray, metric: Metric) -> np.ndarray:
    """Points strictly between a and b (2,) that cut the straight span into pieces of equal
    metric length close to 1 (eq. 9): (n − 1, 2) for n = max(1, round(length))."""
    m = 32
    t = np.linspace(0.0, 1.0, m + 1)
    pts = a[None] + t[:, None] * (b - a)[None]
    seg = segment_lengths(pts[:-1], pts[1:], metric)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(1, int(round(cum[-1])))
    if n == 1:
        return np.empty((0, 2))
    u = np.interp(np.linspace(0.0, cum[-1], n + 1)[1:-1], cum, t)
    return a[None] + u[:, None] * (b - a)[None]


@dataclass(frozen=True, eq=False)
class Layout:
    """Round-1 tiles: the boundary with the cuts' nodes, and each tile's faces.

    Attributes
    ----------
    points : (p, 2) float64
        Boundary vertices (``Boundary.points`` first, then split points), then cut nodes.
    edges, tags : (e, 2) int64, (e,) int8
        Every boundary (COAST / OPEN) and cut (INTERFACE) edge.
    tiles : list of list of (list of (r,) int64)
        Per tile, per face, its rings (exterior first, then holes) as indices into ``points``.
    boxes : list of (x0, x1, y0, y1)
    predicted : (k,) float
        Predicted elements per tile (the density integral over the tile's grid nodes).
    snapped, split : int
        Cut ends moved to a boundary vertex, and boundary edges split by a cut end.
    """

    points: np.ndarray
    edges: np.ndarray
    tags: np.ndarray
    tiles: list
    boxes: list
    predicted: np.ndarray
    snapped: int = 0
    split: int = 0

    @property
    def interface_edges(self) -> np.ndarray:
        return self.edges[self.tags == INTERFACE]


def layout(bnd: Boundary, metric: Metric, k: int) -> Layout:
    """Partition the sea bounded by ``bnd`` into ``k`` tiles of equal predicted work (round 1)."""
    g = metric.grid
    poly = bnd.polygon()
    shapely.prepare(poly)
    X, Y = np.meshgrid(g.x, g.y)
    inside = shapely.contains_xy(poly, X, Y)
    dens = metric.density_on_grid()
    xy = np.column_stack([X[inside], Y[inside]])
    w = dens[inside]
    # a cut through a cell of predicted density ρ crosses about √ρ edges per cell width
    boxes, cuts, _ = bisect(xy, w, k, _bounds(poly, g), cost=np.sqrt(w))
    scale = max(g.dx, g.dy)
    pieces = _pieces(cuts, poly)
    ends, stops = _junctions(pieces, cuts, poly, scale)
    bedges = {tuple(e): int(t) for e, t in zip(bnd.edges.tolist(), bnd.tags.tolist())}
    end_id, split_at, snapped = _snap_ends(bnd, poly, pieces, ends, list(bedges))
    new_pts = _split_boundary(bedges, split_at, end_id, len(bnd.points))
    fixed = np.vstack([bnd.points, np.asarray(new_pts).reshape(-1, 2)])
    cut_pts, cut_edges = _discretise_cuts(pieces, cuts, stops, end_id, fixed, bedges, metric)
    points = np.vstack([fixed, np.asarray(cut_pts).reshape(-1, 2)])
    be = np.asarray(list(bedges), np.int64).reshape(-1, 2)
    bt = np.asarray(list(bedges.values()), np.int8)
    ce = np.asarray(cut_edges, np.int64).reshape(-1, 2)
    edges = np.vstack([be, ce])
    tags = np.concatenate([bt, np.full(len(ce), INTERFACE, np.int8)])
    tiles = _faces(points, edges, poly, boxes)
    predicted = np.zeros(len(boxes))
    for ti, box in enumerate(boxes):
        x0, x1, y0, y1 = box
        m = (xy[:, 0] >= x0) & (xy[:, 0] < x1) & (xy[:, 1] >= y0) & (xy[:, 1] < y1)
        predicted[ti] = w[m].sum()
    return Layout(points, edges, tags, tiles, boxes, predicted, snapped, sum(len(v) for v in split_at.values()))


def _pieces(cuts, poly) -> list:
    """1. The raw pieces: each cut ∩ sea as straight segments, ``[cut index, a (2,), b (2,)]``."""
    pieces = []
    for ci, cut in enumerate(cuts):
        seg = shapely.LineString(cut.segment())
        inter = shapely.intersection(seg, poly)
        for part in shapely.get_parts(shapely.line_merge(inter) if inter.geom_type == "MultiLineString" else inter):
            if part.geom_type != "LineString" or part.length <= 0:
                continue
            c = np.asarray(part.coords)
            pieces.append([ci, c[0].copy(), c[-1].copy()])
    return pieces


def _junctions(pieces: list, cuts, poly, scale: float):
    """2. Per piece, per end, "coast" (on the sea's boundary) or "junction" (inside the sea, on
    an earlier cut: its sub-box edge); and per piece the junctions other pieces end at on it."""
    stops = [[] for _ in pieces]
    bdist = shapely.distance(shapely.points(np.array([p[1] for p in pieces] + [p[2] for p in pieces])),
                             poly.boundary) if pieces else np.empty(0)
    ends = [["coast" if bdist[i + j * len(pieces)] < 1e-6 * scale else "junction" for j in range(2)]
            for i in range(len(pieces))]
    for i, (ci, a, b) in enumerate(pieces):
        for j, pnt in enumerate((a, b)):
            if ends[i][j] != "junction":
                continue
            host = _host_piece(pieces, cuts, ci, pnt, scale)
            if host is None:
                raise MeshingError("a tile cut ends inside the sea away from any other cut")
            stops[host].append(pnt.copy())
    return ends, stops


def _snap_ends(bnd: Boundary, poly, pieces: list, ends: list, edge_ids: list):
    """3. Cut ends on the boundary: snapped to the nearer vertex of the crossed edge (or the
    farther one at a reflex vertex), or, where neither keeps the cut inside the sea, the edge is
    to be split there. Returns ({(piece, end): vertex id}, {edge: [(t, piece, end, point)]},
    the number snapped)."""
    lines = shapely.linestrings(np.stack([bnd.points[bnd.edges[:, 0]], bnd.points[bnd.edges[:, 1]]], 1))
    tree = shapely.STRtree(lines)
    split_at: dict[tuple, list] = {}
    end_id = {}
    snapped = 0
    for i, (_ci, a, b) in enumerate(pieces):
        for j, pnt in enumerate((a, b)):
            if ends[i][j] != "coast":
                continue
            e = int(tree.nearest(shapely.Point(pnt)))
            va, vb = edge_ids[e]
            pa, pb = bnd.points[va], bnd.points[vb]
            ln = float(np.hypot(*(pb - pa)))
            t = float(np.dot(pnt - pa, pb - pa) / max(ln * ln, 1e-300))
            other = b if j == 0 else a
            # the nearer vertex first; at a reflex vertex the moved cut may leave the sea, then
            # the farther one (still within one boundary edge), and only then split the edge
            for near in ((va, vb) if t < 0.5 else (vb, va)):
                # the far end is on the boundary only to round-off: test the chord a hair short
                pv = bnd.points[near]
                chord = shapely.LineString([pv, other + 1e-6 * (pv - other)])
                if poly.covers(chord) and not np.allclose(pv, other):
                    end_id[(i, j)] = near
                    snapped += 1
                    break
            else:
                split_at.setdefault((va, vb), []).append((t, i, j, pnt.copy()))
    return end_id, split_at, snapped


def _split_boundary(bedges: dict, split_at: dict, end_id: dict, n_pts: int) -> list:
    """Split the boundary edges of ``split_at`` (rare) in ``bedges`` in place, the new vertices
    numbered after the boundary's ``n_pts``; records their ids in ``end_id``; returns them."""
    new_pts = []
    for (va, vb), hits in sorted(split_at.items()):
        hits.sort()
        chain = [va]
        for _t, i, j, pnt in hits:
            nid = n_pts + len(new_pts)
            new_pts.append(pnt)
            end_id[(i, j)] = nid
            chain.append(nid)
        chain.append(vb)
        tag = bedges.pop((va, vb))
        for u, v in zip(chain[:-1], chain[1:]):
            bedges[(u, v)] = tag
    return new_pts


def _discretise_cuts(pieces: list, cuts, stops: list, end_id: dict, fixed: np.ndarray, bedges: dict,
                     metric: Metric):
    """4. Every piece discretised span by span to the metric, the junctions nodes shared by both
    cuts; the new nodes numbered after ``fixed`` (the boundary's). Returns (new points, edges)."""
    base = len(fixed)
    bkeys = {(min(a, b), max(a, b)) for a, b in bedges}
    node_of = {}  # exact junction coordinates -> id
    cut_pts = []
    cut_edges = []

    def node(p):
        key = (float(p[0]), float(p[1]))
        if key not in node_of:
            node_of[key] = base + len(cut_pts)
            cut_pts.append(p)
        return node_of[key]

    for i, (ci, a, b) in enumerate(pieces):
        ida = end_id[(i, 0)] if (i, 0) in end_id else node(a)
        idb = end_id[(i, 1)] if (i, 1) in end_id else node(b)
        axis = cuts[ci].axis
        inner = sorted(stops[i], key=lambda p: p[1 - axis] * (1 if b[1 - axis] >= a[1 - axis] else -1))
        chain = [ida] + [node(p) for p in inner] + [idb]
        seq = [chain[0]]
        for u, v in zip(chain[:-1], chain[1:]):
            pu = fixed[u] if u < base else cut_pts[u - base]
            pv = fixed[v] if v < base else cut_pts[v - base]
            for q in _discretise_span(np.asarray(pu), np.asarray(pv), metric):
                seq.append(base + len(cut_pts))
                cut_pts.append(q)
            seq.append(v)
        if len(seq) == 2 and (min(seq), max(seq)) in bkeys:
            continue  # a cut reduced to an existing boundary edge
        if seq[0] == seq[-1] and len(seq) <= 2:
            continue
        cut_edges.extend(zip(seq[:-1], seq[1:]))
    return cut_pts, cut_edges


def _bounds(poly, g) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = poly.bounds
    pad = 2.0 * max(g.dx, g.dy)
    return x0 - pad, x1 + pad, y0 - pad, y1 + pad


def _host_piece(pieces, cuts, ci, pnt, scale) -> int | None:
    """Index of the piece of an earlier cut on whose line ``pnt`` lies."""
    best = None
    for h, (hc, a, b) in enumerate(pieces):
        if hc >= ci:
            continue
        cut = cuts[hc]
        if abs(pnt[cut.axis] - cut.at) > 1e-6 * scale:
            continue
        o = 1 - cut.axis
        lo, hi = sorted((a[o], b[o]))
        if lo - 1e-6 * scale <= pnt[o] <= hi + 1e-6 * scale:
            best = h
    return best


def _faces(points, edges, poly, boxes) -> list:
    """Per tile, its faces' rings (indices) from the planar graph of boundary and cut edges."""
    lines = shapely.linestrings(np.stack([points[edges[:, 0]], points[edges[:, 1]]], axis=1))
    faces = shapely.get_parts(shapely.polygonize(lines))
    lookup = {(float(x), float(y)): i for i, (x, y) in enumerate(points.tolist())}
    reps = shapely.point_on_surface(faces)
    in_sea = shapely.contains(poly, reps)
    rxy = shapely.get_coordinates(reps)
    tiles = [[] for _ in boxes]
    for f, ok, (x, y) in zip(faces, in_sea, rxy):
        if not ok:
            continue  # an island's interior
        t = next((i for i, (x0, x1, y0, y1) in enumerate(boxes) if x0 <= x < x1 and y0 <= y < y1), None)
        if t is None:
            raise MeshingError("a tile face lies outside every tile box")
        rings = [f.exterior, *f.interiors]
        try:
            tiles[t].append([np.array([lookup[(float(a), float(b))] for a, b in np.asarray(r.coords)[:-1]], np.int64)
                             for r in rings])
        except KeyError:
            raise MeshingError("tile faces introduced a vertex that is not a boundary or cut node") from None
    return tiles
