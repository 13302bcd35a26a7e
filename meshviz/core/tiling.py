"""Tiled meshing: ParMmg's scheme of frozen, then migrated, interfaces, in 2-D.

Round 1 — frozen cuts.
    1. The sea is split into K tiles of equal predicted work by recursive coordinate bisection
       of the density integral (4/√3)∫dA/(h_par h_perp) on the metric's grid (section 4's
       prediction): each cut is a straight line at the weighted quantile, moved within ±0.5 % of
       the work to where the cut crosses the fewest predicted edges (large, isotropic elements).
    2. Each cut is clipped to the discrete sea boundary and discretised **once** to the metric
       (unit metric length, T-junctions kept as nodes); its ends are snapped to the nearest
       boundary vertex, or split into the boundary edge where snapping would leave the sea. Both
       neighbours receive the same nodes. The faces of boundary + cuts are the tiles' polygons.
    3. Every tile is meshed by the one pass loop (:func:`meshviz.core.mesher.iter_passes`, after
       the seeding pass), its COAST / OPEN / INTERFACE edges required, as independent tasks on an
       executor (:mod:`meshviz.core.executor`): serially in killable children, or on Dask.
    4. The tiles are merged by their shared boundary nodes (exact coordinates: MMG2D keeps the
       vertices of required edges bit for bit).
Round 2 — migration.
    The elements within ``band_layers`` element layers of a round-1 cut form bands whose
    interiors contain the cuts; the bands are split into pieces of equal element count and
    remeshed (pass loop only), so every round-1 cut edge is free once.
Round 3 — crossings.
    Where a round-2 piece boundary crosses a round-1 cut, one round-1 cut vertex stays fixed in
    round 2. A small disc of elements around each such vertex is remeshed, so no vertex of a
    round-1 cut (other than its ends on the coast, which are coast vertices) was never free.

A task carries its tile's boundary (or sub-mesh) and only the bathymetry sub-grid it needs
(``metric.restricted(bbox)``), and returns plain arrays. Results are merged in tile order, so
they depend neither on the order in which tasks finish nor on the number of workers.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Generator

import numpy as np
import shapely
from scipy.spatial import cKDTree

from .boundary import Boundary
from .errors import MeshingError, ParameterError
from .mesh import INTERFACE
from .metric import Metric, segment_lengths
from .params import MesherParams
from .progress import Progress

#: Predicted elements above which a mesh is tiled automatically. From the fine runs on this
#: machine kind (benchmarks/bench_tiling.py; README "Parallel meshing"): tiling pays from
#: ≈ 200 k elements on 2 workers (Dask start-up 2–5 s, partition, migration rounds ≈ 1.5 % of
#: the work); 400 k keeps the explorer's interactive meshes (auto-remeshed below 400 k) off a
#: cluster that would first have to start.
AUTO_THRESHOLD = 400_000

#: Target predicted elements per tile: MMG2D's throughput falls a little with size (a 100 k fine
#: tile ≈ 23 k elements per CPU second and pass, one 4.4 M fine pass 15–21 k/s), and the fine
#: preset gives 54 tiles: enough to balance up to ~16 workers, while the round-2 bands around
#: the cuts stay ≈ 6 % of the mesh.
TILE_ELEMENTS = 100_000


@dataclass(frozen=True)
class TilingParams:
    """How (and whether) to tile.

    Attributes
    ----------
    tiles : int or None
        Number of round-1 tiles; None = automatic (one tile below ``threshold`` predicted
        elements, else about ``tile_elements`` per tile, at least two per worker).
    workers : int or None
        Worker processes (None = the cores of this machine); 1 runs serially without dask.
    scheduler : str or None
        Address of an existing Dask scheduler, ``tcp://HOST:PORT``.
    threshold : int
        Predicted elements above which tiles are used automatically.
    tile_elements : int
        Target predicted elements per round-1 tile.
    band_layers : int
        Width of the round-2 bands on each side of a round-1 cut, in element layers.
    """

    tiles: int | None = None
    workers: int | None = None
    scheduler: str | None = None
    threshold: int = AUTO_THRESHOLD
    tile_elements: int = TILE_ELEMENTS
    band_layers: int = 4

    def __post_init__(self) -> None:
        if self.tiles is not None and not (isinstance(self.tiles, int) and 1 <= self.tiles <= 4096):
            raise ParameterError(f"tiles must be an integer in 1..4096, got {self.tiles!r}")
        if self.workers is not None and not (isinstance(self.workers, int) and self.workers >= 1):
            raise ParameterError(f"workers must be a positive integer, got {self.workers!r}")
        if self.scheduler is not None and "://" not in self.scheduler:
            raise ParameterError(f"scheduler must be an address such as tcp://HOST:PORT, got {self.scheduler!r}")
        for name in ("threshold", "tile_elements", "band_layers"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ParameterError(f"{name} must be a positive integer, got {v!r}")


def tile_count(metric: Metric, tp: TilingParams) -> int:
    """K, the number of round-1 tiles for ``metric`` (1 = no tiling)."""
    if tp.tiles is not None:
        return tp.tiles
    predicted = metric.density(metric.grid.depth > 0)
    if predicted < tp.threshold:
        return 1
    return max(2, int(round(predicted / tp.tile_elements)))


# --------------------------------------------------------------------------------------------
# Round 1: partition of the density integral by recursive coordinate bisection


@dataclass(frozen=True)
class Cut:
    """A straight cut ``axis`` = ``at`` (0: x, 1: y) spanning [lo, hi] on the other axis."""

    axis: int
    at: float
    lo: float
    hi: float

    def segment(self) -> np.ndarray:
        a = [[self.at, self.lo], [self.at, self.hi]] if self.axis == 0 else [[self.lo, self.at], [self.hi, self.at]]
        return np.asarray(a, float)


def bisect(xy: np.ndarray, w: np.ndarray, k: int, box, tol: float = 0.005, cost=None):
    """Recursive coordinate bisection of weighted points into ``k`` boxes of equal weight.

    Parameters
    ----------
    xy : (n, 2) float, w : (n,) float
        Points (grid nodes) and their weights (predicted elements).
    box : (x0, x1, y0, y1)
    tol : float
        Each split may move within ±tol of its weight fraction to a cheaper cut. The errors
        compound over the log2(k) levels: ±2 % gave tiles within −17 %…+15 % of the mean for
        54 tiles on fine, so the window is kept small.
    cost : (n,) float or None
        Per point, the predicted edges a cut through it crosses (√ density); the split minimises
        the sum over the points nearest the cut line.

    Returns (boxes [(x0, x1, y0, y1)] in depth-first order, cuts [Cut] parents first,
    weights (k,)).
    """
    boxes, cuts, weights = [], [], []

    def rec(idx, k, box):
        if k == 1:
            boxes.append(box)
            weights.append(float(w[idx].sum()))
            return
        x0, x1, y0, y1 = box
        axis = 0 if (x1 - x0) >= (y1 - y0) else 1
        k1 = k // 2
        v = xy[idx, axis]
        order = np.argsort(v, kind="stable")
        cw = np.cumsum(w[idx][order])
        total = cw[-1] if len(cw) else 0.0
        f = k1 / k
        lo_i = int(np.searchsorted(cw, (f - tol) * total))
        hi_i = int(np.searchsorted(cw, (f + tol) * total))
        lo_i, hi_i = max(lo_i, 1), min(max(hi_i, lo_i + 1), len(order) - 1)
        vs = v[order]
        # candidate positions: midway between distinct consecutive coordinates in the window
        cand = np.unique(0.5 * (vs[lo_i - 1:hi_i] + vs[lo_i:hi_i + 1]))
        cand = cand[(cand > vs[0]) & (cand < vs[-1])] if len(vs) > 1 else cand
        if not len(cand):
            at = 0.5 * ((x0 + x1) if axis == 0 else (y0 + y1))
        elif cost is None or len(cand) == 1:
            at = float(cand[len(cand) // 2])
        else:
            step = np.min(np.diff(np.unique(vs))) if len(np.unique(vs)) > 1 else 1.0
            c = cost[idx]
            scores = [float(c[np.abs(v - a) <= 0.5 * step + 1e-9].sum()) for a in cand]
            at = float(cand[int(np.argmin(scores))])
        lo, hi = (y0, y1) if axis == 0 else (x0, x1)
        cuts.append(Cut(axis, at, lo, hi))
        left = idx[v < at]
        right = idx[v >= at]
        if axis == 0:
            rec(left, k1, (x0, at, y0, y1))
            rec(right, k - k1, (at, x1, y0, y1))
        else:
            rec(left, k1, (x0, x1, y0, at))
            rec(right, k - k1, (x0, x1, at, y1))

    rec(np.arange(len(xy)), k, tuple(float(b) for b in box))
    return boxes, cuts, np.asarray(weights)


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
    pts = [bnd.points]
    n_pts = len(bnd.points)
    bedges = {tuple(e): int(t) for e, t in zip(bnd.edges.tolist(), bnd.tags.tolist())}
    lines = shapely.linestrings(np.stack([bnd.points[bnd.edges[:, 0]], bnd.points[bnd.edges[:, 1]]], 1))
    tree = shapely.STRtree(lines)
    edge_ids = list(bedges)

    # 1. raw pieces: each cut ∩ sea, straight segments
    pieces = []  # [cut index, a (2,), b (2,)]
    for ci, cut in enumerate(cuts):
        seg = shapely.LineString(cut.segment())
        inter = shapely.intersection(seg, poly)
        for part in shapely.get_parts(shapely.line_merge(inter) if inter.geom_type == "MultiLineString" else inter):
            if part.geom_type != "LineString" or part.length <= 0:
                continue
            c = np.asarray(part.coords)
            pieces.append([ci, c[0].copy(), c[-1].copy()])
    # 2. junctions: a piece end inside the sea lies on an earlier cut (its sub-box edge)
    stops = [[] for _ in pieces]
    bdist = shapely.distance(shapely.points(np.array([p[1] for p in pieces] + [p[2] for p in pieces])),
                             poly.boundary) if pieces else np.empty(0)
    scale = max(g.dx, g.dy)
    ends = []  # per piece, per end: ("coast", point) or ("junction", point)
    for i, (ci, a, b) in enumerate(pieces):
        kinds = []
        for j, pnt in enumerate((a, b)):
            d = bdist[i + j * len(pieces)]
            kinds.append("coast" if d < 1e-6 * scale else "junction")
        ends.append(kinds)
    for i, (ci, a, b) in enumerate(pieces):
        for j, pnt in enumerate((a, b)):
            if ends[i][j] != "junction":
                continue
            host = _host_piece(pieces, cuts, ci, pnt, scale)
            if host is None:
                raise MeshingError("a tile cut ends inside the sea away from any other cut")
            stops[host].append(pnt.copy())
    # 3. cut ends on the boundary: snap to the nearer vertex of the crossed edge, or split it
    split_at: dict[tuple, list] = {}
    end_id = {}
    snapped = 0
    for i, (ci, a, b) in enumerate(pieces):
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
    # split boundary edges (rare): new vertices appended after the boundary's
    new_pts = []
    for (va, vb), hits in sorted(split_at.items()):
        hits.sort()
        chain = [va]
        for t, i, j, pnt in hits:
            nid = n_pts + len(new_pts)
            new_pts.append(pnt)
            end_id[(i, j)] = nid
            chain.append(nid)
        chain.append(vb)
        tag = bedges.pop((va, vb))
        for u, v in zip(chain[:-1], chain[1:]):
            bedges[(u, v)] = tag
    base = n_pts + len(new_pts)
    pts.append(np.asarray(new_pts).reshape(-1, 2))
    bkeys = {(min(a, b), max(a, b)) for a, b in bedges}
    fixed_pts = np.vstack(pts)
    # 4. discretise every piece span by span, junctions as nodes shared by both cuts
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
            pu = fixed_pts[u] if u < base else cut_pts[u - base]
            pv = fixed_pts[v] if v < base else cut_pts[v - base]
            for q in _discretise_span(np.asarray(pu), np.asarray(pv), metric):
                seq.append(base + len(cut_pts))
                cut_pts.append(q)
            seq.append(v)
        if len(seq) == 2 and (min(seq), max(seq)) in bkeys:
            continue  # a cut reduced to an existing boundary edge
        if seq[0] == seq[-1] and len(seq) <= 2:
            continue
        cut_edges.extend(zip(seq[:-1], seq[1:]))
    points = np.vstack(pts + [np.asarray(cut_pts).reshape(-1, 2)])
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


# --------------------------------------------------------------------------------------------
# Tasks (module level, so they pickle) and the one pass loop they all call


def _cpu() -> float:
    """CPU seconds of this process and its reaped children (the MMG2D passes), user + system."""
    import resource

    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def _runner(cancel_name):
    """Passes inside a task: in a killable child with a Dask cancel event; inline when the
    task itself already runs in a child (serial executor)."""
    from .executor import call, cancel_from_event, run_inline

    if cancel_name:
        return call, cancel_from_event(cancel_name)
    return run_inline, None


def mesh_tile(task: dict, cancel_name: str | None = None) -> dict:
    """Round-1 task: triangulate the tile's faces, seed, and run the pass loop.

    ``task`` holds ``points`` (p, 2), ``rings`` (per face, index arrays), ``edges`` (e, 2),
    ``tags`` (e,), ``metric`` (a sub-grid metric), ``params`` (MesherParams), ``h0`` (seeding
    size, projected m) and ``predicted``. Returns plain arrays: ``points``, ``triangles``,
    ``edges``, ``tags``, plus ``passes`` and ``seconds``.
    """
    from .mesher import initial_triangulation, iter_passes, iter_seed
    from .progress import drain

    t0, c0 = time.perf_counter(), _cpu()
    run, cancel = _runner(cancel_name)
    pts = task["points"]
    tri = []
    for rings in task["rings"]:
        ids = np.concatenate(rings)
        offsets = np.cumsum([0] + [len(r) for r in rings])
        ring_edges = np.concatenate([np.column_stack([np.arange(a, b), np.r_[np.arange(a + 1, b), a]])
                                     for a, b in zip(offsets[:-1], offsets[1:])])
        face = Boundary(pts[ids], ring_edges, np.zeros(len(ring_edges), np.int8), offsets, 0.0)
        _, t = initial_triangulation(face)
        tri.append(ids[t])
    tri = np.vstack(tri)
    p = task["params"]
    out = drain(iter_seed(pts, tri, task["edges"], task["tags"], task["h0"], cancel, run))
    res = drain(iter_passes(*out, task["metric"], p, cancel, run, predicted=task["predicted"],
                            isobath=task.get("isobath")))
    return {"points": res.points, "triangles": res.triangles, "edges": res.edges, "tags": res.tags,
            "passes": res.passes, "seconds": time.perf_counter() - t0, "cpu_seconds": _cpu() - c0}


def remesh_region(task: dict, cancel_name: str | None = None) -> dict:
    """Round-2/3 task: the pass loop on a sub-mesh (``points``, ``triangles``, ``edges``,
    ``tags``, ``metric``, ``params``); its boundary edges stay required."""
    from .mesher import iter_passes
    from .progress import drain

    t0, c0 = time.perf_counter(), _cpu()
    run, cancel = _runner(cancel_name)
    res = drain(iter_passes(task["points"], task["triangles"], task["edges"], task["tags"],
                            task["metric"], task["params"], cancel, run))
    return {"points": res.points, "triangles": res.triangles, "edges": res.edges, "tags": res.tags,
            "passes": res.passes, "seconds": time.perf_counter() - t0, "cpu_seconds": _cpu() - c0}


def _sub_metric(metric: Metric, xy: np.ndarray) -> Metric:
    """The metric on the sub-grid covering ``xy`` (the whole metric if it cannot be restricted)."""
    restricted = getattr(metric, "restricted", None)
    if restricted is None:
        return metric
    return restricted((float(xy[:, 0].min()), float(xy[:, 0].max()),
                       float(xy[:, 1].min()), float(xy[:, 1].max())))


# --------------------------------------------------------------------------------------------
# Merging by shared nodes, and sub-meshes for the migration rounds


class _Global:
    """The growing global mesh: points, triangles, boundary edges (COAST / OPEN only)."""

    def __init__(self, points, triangles, bedges, btags):
        self.points = points
        self.triangles = triangles
        self.bedges = bedges
        self.btags = btags


def merge(base_points: np.ndarray, keep_triangles: np.ndarray, results: list[dict], fixed: list[np.ndarray],
          shared_only_on_cuts: bool = False):
    """Merge task results (in task order) into one mesh by shared nodes.

    ``base_points`` (p, 2) are the nodes results may share; ``fixed[i]`` are the global ids of
    task i's required boundary nodes: its output vertices on required edges, at exactly those
    coordinates (to round-off), take those ids and coordinates; its other vertices are new.
    Returns (points, triangles, remap, used): unused nodes dropped, numbered deterministically
    (base nodes first in their order, then each task's new nodes in task order); ``remap[i]``
    is the new id of base node i where ``used[i]``, and the results' COAST / OPEN edges (new
    ids) and tags. With ``shared_only_on_cuts`` only vertices of INTERFACE edges are matched
    (round 1, where the coast may have moved inside each tile).
    """
    new_pts = []
    tris = [keep_triangles]
    bed, btg = [], []
    n = len(base_points)
    for res, ids in zip(results, fixed):
        rp = res["points"]
        out = np.full(len(rp), -1, np.int64)
        shared = res["edges"][res["tags"] == INTERFACE] if shared_only_on_cuts else res["edges"]
        on_edges = np.unique(shared)
        fx = base_points[ids]
        # MMG2D rescales coordinates internally, so required vertices come back within
        # round-off (~1e-9 relative), not bit for bit: match them to the nearest fixed node
        tol = 1e-7 * max(float(np.ptp(fx[:, 0])), float(np.ptp(fx[:, 1])), 1.0)
        d, j = cKDTree(fx).query(rp[on_edges])
        if len(d) and d.max() > tol:
            raise MeshingError(f"a tile moved a required boundary vertex by {d.max():.3g} m")
        out[on_edges] = ids[j]
        free = np.flatnonzero(out < 0)
        out[free] = n + np.arange(len(free))
        n += len(free)
        new_pts.append(rp[free])
        tris.append(out[res["triangles"]])
        outer = res["tags"] != INTERFACE
        bed.append(out[res["edges"][outer]])
        btg.append(res["tags"][outer])
    points = np.vstack([base_points, *new_pts])
    tri = np.vstack(tris)
    used = np.zeros(len(points), bool)
    used[tri.ravel()] = True
    remap = np.cumsum(used) - 1
    bed = remap[np.vstack(bed)] if bed else np.empty((0, 2), np.int64)
    btg = np.concatenate(btg) if btg else np.empty(0, np.int8)
    return points[used], remap[tri], remap, used, bed, btg


def _edge_keys(e: np.ndarray, n: int) -> np.ndarray:
    return np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])


def sub_mesh(points, triangles, bkeys: dict, elements: np.ndarray):
    """The sub-mesh of ``elements``: local points, triangles, boundary edges and tags, and the
    global ids of the local points. Edges on the global boundary keep their tag (``bkeys``: key →
    tag); the others are INTERFACE."""
    n = len(points)
    t = triangles[elements]
    ids, local = np.unique(t, return_inverse=True)
    local = local.reshape(t.shape)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    k = _edge_keys(e, n)
    uk, first, cnt = np.unique(k, return_index=True, return_counts=True)
    bd = e[first[cnt == 1]]
    tags = np.array([bkeys.get(int(x), INTERFACE) for x in uk[cnt == 1]], np.int8)
    le = np.searchsorted(ids, bd)
    return points[ids], local, le, tags, ids


def layers_from(triangles: np.ndarray, n: int, seeds: np.ndarray, layers: int) -> np.ndarray:
    """(m,) bool: elements within ``layers`` element layers of the vertices ``seeds``."""
    on = np.zeros(n, bool)
    on[seeds] = True
    hit = np.zeros(len(triangles), bool)
    for _ in range(layers):
        hit = on[triangles].any(axis=1)
        on[triangles[hit].ravel()] = True
    return hit


def split_elements(points, triangles, elements: np.ndarray, k: int) -> np.ndarray:
    """Labels 0..k−1 for ``elements`` by coordinate bisection of their centroids (equal counts)."""
    c = points[triangles[elements]].mean(axis=1)
    if k <= 1 or len(elements) < 2 * k:
        return np.zeros(len(elements), np.int64)
    box = (c[:, 0].min() - 1, c[:, 0].max() + 1, c[:, 1].min() - 1, c[:, 1].max() + 1)
    boxes, _, _ = bisect(c, np.ones(len(c)), k, box, tol=0.0)
    lab = np.full(len(c), -1, np.int64)
    for i, (x0, x1, y0, y1) in enumerate(boxes):
        lab[(c[:, 0] >= x0) & (c[:, 0] < x1) & (c[:, 1] >= y0) & (c[:, 1] < y1) & (lab < 0)] = i
    lab[lab < 0] = 0
    return lab


# --------------------------------------------------------------------------------------------
# The tiled run


@dataclass(frozen=True, eq=False)
class TiledResult:
    """Arrays of the merged mesh and the records of every tile."""

    points: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    tags: np.ndarray
    passes: list
    tiles: list
    seconds: dict
    cut_segments: np.ndarray  # (c, 2, 2) round-1 cut edges, projected metres
    frozen_vertices: int      # round-1 cut vertices (off the coast) never free in a later round
    summary: dict = field(default_factory=dict)


def iter_tiled(domain, metric: Metric, bnd: Boundary, params: MesherParams, tp: TilingParams, k: int,
               cancel: Callable[[], bool] | None = None, t0: float | None = None,
               executor=None, isobath=None) -> Generator[Progress, None, TiledResult]:
    """Mesh in ``k`` tiles (three rounds, see the module docstring); yields Progress ("tile"
    carries each finished tile's points and triangles), returns :class:`TiledResult`."""
    from .executor import make_executor
    from .mesher import mmg_rate, seed_size

    t0 = time.perf_counter() if t0 is None else t0
    seconds = {}
    ts = time.perf_counter()
    own = executor is None
    if own:  # start the cluster (worker processes import numpy, mmgpy: seconds) while we partition
        import concurrent.futures

        pool = concurrent.futures.ThreadPoolExecutor(1)
        starting = pool.submit(make_executor, tp.workers, tp.scheduler)
        pool.shutdown(wait=False)
    try:
        lay = layout(bnd, metric, k)
        seconds["partition"] = time.perf_counter() - ts
        yield Progress("partition", 0, k, len(lay.points), 0, time.perf_counter() - t0,
                       f"{k} tiles, {len(lay.interface_edges)} cut edges "
                       f"(work {lay.predicted.min():,.0f}–{lay.predicted.max():,.0f} predicted elements)")
        tasks, fixed = round1_tasks(lay, metric, params, seed_size(metric), isobath)
        ex = starting.result() if own else executor
        results, records = yield from _round(ex, mesh_tile, tasks, 1, cancel, t0, mmg_rate)
        pts, tri, remap, _, bed, btg = merge(lay.points, np.empty((0, 3), np.int64), results, fixed,
                                             shared_only_on_cuts=True)
        outer = lay.tags != INTERFACE
        # round-1 cut vertices off the coast: every one must be interior to a later region
        todo = remap[np.setdiff1d(np.unique(lay.interface_edges), np.unique(lay.edges[outer]))]
        passes = [(1, r["passes"]) for r in results]
        band = layers_from(tri, len(pts), todo, tp.band_layers)
        # Migration rounds: one pass each (the sub-meshes are already adapted).
        # The coast stays where round 1 fitted it: only the cut regions move.
        mig = dataclasses.replace(params, max_passes=1, move_coast=False)
        for rnd in (2, 3):
            elements = np.flatnonzero(band)
            if not len(elements):
                break
            if rnd == 2:  # bands split into pieces of equal element count
                labels = split_elements(pts, tri, elements, max(1, min(k, math.ceil(len(elements) / 20_000))))
            else:  # small discs around the round-1 cut vertices a round-2 piece boundary kept
                labels = _components(tri, elements)
            bkeys = dict(zip(_edge_keys(bed, len(pts)).tolist(), btg.tolist()))
            freed = np.zeros(len(pts), bool)
            tasks, fixed = [], []
            for g in np.unique(labels):
                lp, lt, le, ltag, ids = sub_mesh(pts, tri, bkeys, elements[labels == g])
                boundary_ids = ids[np.unique(le)]
                freed[ids] = True
                freed[boundary_ids] = False
                tasks.append(({"points": lp, "triangles": lt, "edges": le, "tags": ltag,
                               "metric": _sub_metric(metric, lp), "params": mig},))
                fixed.append(boundary_ids)
            results, recs = yield from _round(ex, remesh_region, tasks, rnd, cancel, t0, mmg_rate)
            records += recs
            passes.extend((rnd, r["passes"]) for r in results)
            still = todo[~freed[todo]]
            keep = np.ones(len(tri), bool)
            keep[elements] = False
            pts, tri, remap, _, _, _ = merge(pts, tri[keep], results, fixed)
            bed = remap[bed]  # global boundary edges are required in every region: unchanged
            todo = remap[still]
            band = layers_from(tri, len(pts), todo, 2)
        seconds["rounds"] = time.perf_counter() - ts - seconds["partition"]
    finally:
        if own:
            try:
                starting.result().close()
            except Exception:  # noqa: BLE001 — it never started: its error was raised above
                pass
    rounds = sorted({r["round"] for r in records})
    summary = {"tiles": {str(r): sum(1 for x in records if x["round"] == r) for r in rounds},
               "cut_edges": int(len(lay.interface_edges)), "cut_ends_snapped": lay.snapped,
               "coast_edges_split": lay.split, "cut_vertices_never_free": int(len(todo)),
               "predicted_per_tile": [float(lay.predicted.min()), float(lay.predicted.max())]}
    return TiledResult(pts, tri, bed, btg, _pass_totals(passes), records, seconds,
                       lay.points[lay.interface_edges], int(len(todo)), summary)


def round1_tasks(lay: Layout, metric: Metric, params: MesherParams, h0: float, isobath=None):
    """One :func:`mesh_tile` task per non-empty tile, and the global ids of its boundary nodes."""
    tasks, fixed = [], []
    tag_of = {(min(a, b), max(a, b)): int(t) for (a, b), t in zip(lay.edges.tolist(), lay.tags.tolist())}
    for ti, faces in enumerate(lay.tiles):
        if not faces:
            continue
        ids = np.unique(np.concatenate([r for f in faces for r in f]))
        rings = [[np.searchsorted(ids, r) for r in f] for f in faces]
        pairs = [(a, b) for f in faces for r in f for a, b in zip(r.tolist(), np.roll(r, -1).tolist())]
        e = np.searchsorted(ids, np.asarray(pairs, np.int64).reshape(-1, 2))
        tags = np.array([tag_of[(min(a, b), max(a, b))] for a, b in pairs], np.int8)
        pts = lay.points[ids]
        tasks.append(({"points": pts, "rings": rings, "edges": e, "tags": tags,
                       "metric": _sub_metric(metric, pts), "params": params, "h0": h0,
                       "predicted": float(lay.predicted[ti]), "tile": ti,
                       "isobath": isobath if params.move_coast else None},))
        fixed.append(ids)
    return tasks, fixed


def _pass_totals(passes: list) -> list[dict]:
    """One record per (round, pass number), summed over the tiles that ran it."""
    out: dict[tuple, dict] = {}
    for rnd, plist in passes:
        for q in plist:
            r = out.setdefault((rnd, q["pass"]), {"round": rnd, "pass": q["pass"], "tiles": 0, "vertices": 0,
                                                  "elements": 0, "metric_seconds": 0.0, "mmg_seconds": 0.0})
            r["tiles"] += 1
            for key in ("vertices", "elements", "metric_seconds", "mmg_seconds"):
                r[key] += q[key]
    return [out[k] for k in sorted(out)]


def _components(tri: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Labels of the connected (through vertices) components of ``elements``, ordered by their
    lowest element index."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    t = tri[elements]
    m = len(elements)
    rows = np.repeat(np.arange(m), 3)
    n = int(t.max()) + 1
    a = coo_matrix((np.ones(3 * m), (rows, t.ravel())), shape=(m, n)).tocsr()
    adj = a @ a.T
    _, lab = connected_components(adj, directed=False)
    return lab


def _round(ex, fn, tasks, rnd, cancel, t0, rate):
    """Run one round's tasks; yields Progress (heartbeats and finished tiles); returns
    (results in task order, records)."""
    from .executor import Tick

    total = len(tasks)
    results = [None] * total
    records = []
    done = 0
    elements = 0
    tr = time.perf_counter()
    work = [float(t[0].get("predicted", len(t[0].get("triangles", ())))) for t in tasks]
    est = sum(w / rate(w) for w in work) / max(getattr(ex, "workers", 1), 1)
    for item in ex.run(fn, tasks, cancel):
        if isinstance(item, Tick):
            left = max(est - item.seconds, 0.0)
            yield Progress("tile", done, total, 0, elements, time.perf_counter() - t0,
                           f"round {rnd}: {done}/{total} tiles, {elements:,} elements, about {left:.0f} s left",
                           data={"heartbeat": item.seconds, "eta": left, "round": rnd})
            continue
        i, res = item
        results[i] = res
        done += 1
        elements += len(res["triangles"])
        el = time.perf_counter() - tr
        eta = el / done * (total - done) if done else 0.0
        records.append({"round": rnd, "tile": i, "predicted": work[i], "elements": int(len(res["triangles"])),
                        "seconds": float(res["seconds"]), "cpu_seconds": float(res.get("cpu_seconds", 0.0)),
                        "passes": [round(p["mmg_seconds"], 3) for p in res["passes"]]})
        yield Progress("tile", done, total, len(res["points"]), elements, time.perf_counter() - t0,
                       f"round {rnd}: {done}/{total} tiles, {elements:,} elements, about {eta:.0f} s left",
                       data={"points": res["points"], "triangles": res["triangles"], "round": rnd,
                             "tile": i, "eta": eta})
    records.sort(key=lambda r: r["tile"])
    return results, records


def seam_gauges(mesh, metric: Metric, beta: np.ndarray, gamma: np.ndarray, edges: np.ndarray,
                cuts: np.ndarray, reach: float = 2.0) -> dict:
    """β and γ near the round-1 cuts against the rest ("no visible seams").

    An element (edge) is near when its centroid (midpoint) lies within ``reach`` local sizes h
    of a round-1 cut, h = (det M)^(-1/4) of the metric there (projected metres). ``cuts`` is
    (c, 2, 2); ``beta`` (m,) per element and ``gamma`` (e,) per edge of ``edges`` (e, 2).
    """
    if not len(cuts):
        return {}
    sub = 8  # cut edges have unit metric length: points every h/8 bound the distance error by h/16
    t = (np.arange(sub + 1) / sub)[None, :, None]
    dense = (cuts[:, :1] + t * (cuts[:, 1:] - cuts[:, :1])).reshape(-1, 2)
    tree = cKDTree(dense)

    def near(centre, n, chunk=65_536):  # chunked: bounded memory and cache-sized temporaries
        out = np.empty(n, bool)
        for s in range(0, n, chunk):
            xy = centre(slice(s, min(s + chunk, n)))
            m = metric.tensor_at(xy)
            h = (m[:, 0] * m[:, 2] - m[:, 1] ** 2) ** -0.25
            d, _ = tree.query(xy, distance_upper_bound=float(reach * h.max()))
            out[s:s + len(xy)] = d < reach * h
        return out

    p, t = mesh.points, mesh.triangles
    ne = near(lambda s: (p[t[s, 0]] + p[t[s, 1]] + p[t[s, 2]]) / 3.0, len(t))
    nf = near(lambda s: 0.5 * (p[edges[s, 0]] + p[edges[s, 1]]), len(edges))
    out = {"reach_h": reach, "elements_near": int(ne.sum()), "edges_near": int(nf.sum()),
           "beta_near": float(beta[ne].mean()), "beta_far": float(beta[~ne].mean()),
           "gamma_near": float(gamma[nf].mean()), "gamma_far": float(gamma[~nf].mean())}
    out["beta_difference"] = out["beta_near"] - out["beta_far"]
    out["gamma_difference"] = out["gamma_near"] - out["gamma_far"]
    # The cuts avoid the coast, where β is lowest (the 5′ isobath's cusps): also compare with
    # the elements that touch no boundary vertex, a fairer "rest".
    on_b = np.zeros(mesh.n_vertices, bool)
    on_b[mesh.boundary_edges.ravel()] = True
    inner = ~on_b[mesh.triangles].any(axis=1)
    out["beta_far_interior"] = float(beta[~ne & inner].mean())
    out["beta_difference_interior"] = out["beta_near"] - out["beta_far_interior"]
    return out
