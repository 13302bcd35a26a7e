"""Anisotropic triangulation of the sea with MMG2D (through mmgpy), as a generator of progress.

1. The boundary is discretised to the metric (:mod:`meshviz.core.boundary`) and triangulated
   without interior points (constrained Delaunay, GEOS via shapely).
2. Repeat: evaluate the metric **from the bathymetry** at the current vertices, remesh with MMG2D
   keeping the boundary edges required (so the coastline is exactly the discrete boundary), until
   the vertex count changes by less than ``tolerance`` or ``max_passes`` is reached.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Generator

import mmgpy
import numpy as np
import shapely

from .boundary import Boundary, discretise
from .coastfit import CoastPins, Isobath, close_coast, snap_coast, violations
from .domain import Domain
from .errors import BudgetError, Cancelled, MeshingError
from .mesh import COAST, Mesh
from .metric import Metric
from .params import MesherParams
from .progress import Progress, drain

#: Density of the seeding pass relative to the predicted final density (see iter_mesh).
SEED_FRACTION = 1.0 / 16.0


@dataclass(frozen=True, eq=False)
class MeshResult:
    """What :func:`iter_mesh` returns: the mesh and how it was made."""

    mesh: Mesh
    boundary: Boundary
    passes: list[dict] = field(default_factory=list)
    seconds: dict = field(default_factory=dict)
    coast_fit: dict | None = None


def initial_triangulation(boundary: Boundary) -> tuple[np.ndarray, np.ndarray]:
    """Constrained Delaunay triangulation of the boundary polygon, no Steiner points.

    Returns points (p, 2) — exactly ``boundary.points`` — and triangles (t, 3) int32.
    """
    poly = boundary.polygon()
    if not poly.is_valid:
        raise MeshingError(f"the discrete boundary is not a valid polygon: {shapely.is_valid_reason(poly)}")
    tris = shapely.constrained_delaunay_triangles(poly)
    coords = shapely.get_coordinates(shapely.get_exterior_ring(shapely.get_parts(tris)))
    coords = coords.reshape(-1, 4, 2)[:, :3]
    lookup = {tuple(p): i for i, p in enumerate(boundary.points.tolist())}
    try:
        tri = np.array([[lookup[tuple(c)] for c in t] for t in coords.tolist()], np.int32)
    except KeyError:
        raise MeshingError("the constrained triangulation introduced a vertex off the boundary") from None
    return boundary.points, _ccw(boundary.points, tri)


def _ccw(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    p = points[tri]
    d = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
    tri = tri.copy()
    flip = d < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def mmg_pass(points, triangles, edges, tags, tensor, hgrad=None, hausd=None, required=None):
    """One MMG2D remeshing pass; returns (points, triangles, edges, tags).

    ``required`` (k,) bool marks the boundary edges MMG2D may not touch (default: all); the
    others it may split, collapse and move within ``hausd`` (projected metres) of their input
    polyline. ``tensor`` is (n, 3) [m11, m12, m22] per vertex; it is made C-contiguous here
    because mmgpy silently misreads a Fortran-ordered array.
    """
    m = mmgpy.MmgMesh2D()
    m.set_mesh_size(vertices=len(points), triangles=len(triangles), edges=len(edges))
    m.set_vertices(np.ascontiguousarray(points, np.float64))
    m.set_triangles(np.ascontiguousarray(triangles, np.int32))
    m.set_edges(np.ascontiguousarray(edges, np.int32), np.ascontiguousarray(tags, np.int64))
    req = np.arange(len(edges)) if required is None else np.flatnonzero(required)
    if len(req):
        m.set_required_edges(np.ascontiguousarray(req, np.int32))
    m["tensor"] = np.ascontiguousarray(tensor, np.float64)
    opts = {"verbose": -1, "hgrad": -1.0 if hgrad is None else float(hgrad)}
    if hausd is not None:
        opts["hausd"] = float(hausd)
    res = m.remesh(**opts)
    if res.get("return_code", 0) != 0:
        raise MeshingError(f"MMG2D failed (return code {res.get('return_code')})")
    pts = np.asarray(m.get_vertices(), np.float64)
    tri = np.asarray(m.get_triangles(), np.int64)
    e, refs = m.get_edges_with_refs()
    return pts, _ccw(pts, tri), np.asarray(e, np.int64), np.asarray(refs, np.int8)


def _free_coast_pass(pts, tri, edges, tags, tensor, p: MesherParams, hausd: float,
                     isobath: Isobath, pins: CoastPins, k: int, elapsed, attempts: int = 3):
    """One MMG2D pass with the coast free, put back on the isobath and within the bound
    (:mod:`meshviz.core.coastfit`). Where the pass cut off a feature that local splits cannot
    restore, it is run again from the same input with the coast there pinned. A generator (it
    yields a Progress line per retry, ``elapsed()`` seconds) returning (points, triangles,
    edges, tags)."""
    for attempt in range(1, attempts + 1):
        out = mmg_pass(pts, tri, edges, tags, tensor, p.hgrad, hausd, pins.required(pts, edges, tags))
        moved, _ = snap_coast(out[0], out[1], out[2], out[3], isobath)
        out = close_coast(moved, out[1], out[2], out[3], isobath, p.hausdorff)[:4]
        bad = violations(out[0], out[2], out[3], isobath, p.hausdorff)
        if not len(bad) or attempt == attempts:
            return out
        pins.pin_near(pts, edges, tags, bad)
        yield Progress("remesh", k, p.max_passes, len(out[0]), len(out[1]), elapsed(),
                       f"pass {k}: the coast lost a feature at {len(bad)} edge(s); "
                       f"again with {len(pins)} coast edges pinned")
    return out


def iter_mesh(
    domain: Domain,
    metric: Metric,
    params: MesherParams | None = None,
    cancel: Callable[[], bool] | None = None,
) -> Generator[Progress, None, MeshResult]:
    """Mesh ``domain`` to ``metric``; yields :class:`Progress`, returns :class:`MeshResult`.

    ``cancel`` is polled between steps; when it returns True, :class:`Cancelled` is raised.
    Use ``result = yield from iter_mesh(...)`` or :func:`mesh_domain`.
    """
    p = params or MesherParams()
    t0 = time.perf_counter()
    timings = {}

    def check():
        if cancel is not None and cancel():
            raise Cancelled("meshing cancelled")

    bnd = discretise(domain, metric, p.hausdorff)
    timings["boundary"] = time.perf_counter() - t0
    yield Progress("boundary", 0, p.max_passes, len(bnd.points), 0, time.perf_counter() - t0,
                   f"boundary: {len(bnd.edges)} edges")
    check()
    pts, tri = initial_triangulation(bnd)
    edges, tags = bnd.edges, bnd.tags
    timings["triangulate"] = time.perf_counter() - t0 - timings["boundary"]
    yield Progress("triangulate", 0, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                   f"initial triangulation: {len(tri)} triangles")
    # Seeding pass: an isotropic mesh at SEED_FRACTION of the predicted density (capped at
    # h_max) puts interior vertices where the metric can be sampled; without it pass 1 sees the
    # metric only at the coast and over-refines the interior (measured on coarse: 88 k vertices
    # and 3 s for a 29 k-vertex result, then 2 more passes). 1/16 and 1/4 gave the same mesh
    # size and gauges on coarse; 1/16 is 4× cheaper on fine.
    g = metric.grid
    predicted = metric.density(g.depth > 0)
    area = float(np.sum(g.depth > 0) * g.dx * g.dy)
    h0 = np.sqrt((4.0 / np.sqrt(3.0)) * area / max(predicted * SEED_FRACTION, 1.0))
    h0 = min(h0, metric.size_bounds[1] * float(np.median(g.scale)))
    iso = np.zeros((len(pts), 3))
    iso[:, 0] = iso[:, 2] = 1.0 / h0**2
    pts, tri, edges, tags = mmg_pass(pts, tri, edges, tags, iso, None)
    yield Progress("seed", 0, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                   f"seeding pass: {len(pts)} vertices at {h0 / 1e3:.1f} km")
    passes = []
    prev_n = None
    isobath = Isobath(domain) if p.move_coast else None
    pins = CoastPins()
    if p.move_coast:
        pins.pin_necks(pts, edges, tags)
    # MMG2D's Hausdorff parameter is one absolute distance: a quarter of the smallest size.
    hausd = p.hausdorff * metric.size_bounds[0] * float(np.median(g.scale))
    for k in range(1, p.max_passes + 1):
        check()
        ts = time.perf_counter()
        tensor = metric.tensor_at(pts)
        te = time.perf_counter()
        if p.move_coast:
            pts, tri, edges, tags = yield from _free_coast_pass(
                pts, tri, edges, tags, tensor, p, hausd, isobath, pins, k,
                lambda: time.perf_counter() - t0)
        else:
            pts, tri, edges, tags = mmg_pass(pts, tri, edges, tags, tensor, p.hgrad)
        tm = time.perf_counter()
        if len(tri) > p.max_elements:
            raise BudgetError(f"pass {k} produced {len(tri):,} elements, over the budget of {p.max_elements:,}")
        passes.append({"pass": k, "vertices": len(pts), "elements": len(tri),
                       "metric_seconds": te - ts, "mmg_seconds": tm - te})
        change = abs(len(pts) - prev_n) / prev_n if prev_n else float("inf")
        yield Progress("remesh", k, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                       f"pass {k}: {len(pts)} vertices, {len(tri)} elements"
                       + (f" ({100 * change:.1f} % change)" if prev_n else ""))
        if prev_n and change < p.tolerance:
            break
        prev_n = len(pts)
    coast_fit = None
    if p.move_coast:
        # Back within the bound by local splits. No MMG2D pass follows: with the coast required
        # it re-meshes the coastal band worse than the free passes left it (measured on coarse:
        # β 0.848 → 0.842, elements with β < 0.5 1 316 → 1 706).
        pts, tri, edges, tags, coast_fit = close_coast(pts, tri, edges, tags, isobath, p.hausdorff)
    lon, lat = domain.projector.inverse(pts[:, 0], pts[:, 1])
    mesh = Mesh(pts, tri.astype(np.int64), edges, tags, domain.crs, np.column_stack([lon, lat]))
    mesh.validate()
    timings["total"] = time.perf_counter() - t0
    yield Progress("done", len(passes), p.max_passes, mesh.n_vertices, mesh.n_elements, timings["total"],
                   f"mesh: {mesh.n_vertices} vertices, {mesh.n_elements} elements")
    return MeshResult(mesh, bnd, passes, timings, coast_fit)


def mesh_domain(domain, metric, params=None, cancel=None, on_progress=None) -> MeshResult:
    """Run :func:`iter_mesh` to the end, calling ``on_progress(Progress)`` at each step."""
    return drain(iter_mesh(domain, metric, params, cancel), on_progress)
