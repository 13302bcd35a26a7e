"""Anisotropic triangulation of the sea with MMG2D (through mmgpy), as a generator of progress.

1. The boundary is discretised to the metric (:mod:`meshviz.core.boundary`) and triangulated
   without interior points (constrained Delaunay, GEOS via shapely).
2. A seeding pass (:func:`iter_seed`), then the pass loop (:func:`iter_passes`): evaluate the
   metric **from the bathymetry** at the current vertices, remesh with MMG2D, until the vertex
   count changes by less than ``tolerance`` or ``max_passes`` is reached. Tiled meshing
   (:mod:`meshviz.core.tiling`) calls the same two functions for every tile.

Every MMG2D pass runs in a killable child process (:mod:`meshviz.core.executor`), so cancel
and Ctrl-C take effect during a pass, and heartbeat Progress is yielded while it runs.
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
from .mesh import Mesh, signed_areas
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
    #: Per-tile records of a tiled run (round, tile, predicted and made elements, seconds).
    tiles: list[dict] = field(default_factory=list)
    #: (c, 2, 2) the round-1 cut edges of a tiled run (projected m), None for one tile.
    cuts: np.ndarray | None = None
    #: A tiled run's summary: tiles per round, cut edges, cut ends snapped / split, round-1 cut
    #: vertices never free in a later round (0 unless something went wrong).
    tiling: dict = field(default_factory=dict)
    #: What :mod:`meshviz.core.optimise` did after MMG2D (flips, moves, vertices moved, region
    #: size), or None; its time is ``seconds["optimise"]``.
    optimised: dict | None = None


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
    d = signed_areas(p[:, 0], p[:, 1], p[:, 2])
    tri = tri.copy()
    flip = d < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def mmg_pass(points, triangles, edges, tags, tensor, hgrad=None, hausd=None, required=None):
    """One MMG2D remeshing pass; returns (points, triangles, edges, tags).

    Runs in the calling process: use it through :func:`iter_passes` / :func:`iter_seed`, which run
    it in a killable child (:mod:`meshviz.core.executor`).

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
                     isobath: Isobath, pins: CoastPins, k: int, elapsed, attempts: int = 3,
                     run=None, cancel=None, t0=0.0, eta=0.0):
    """One MMG2D pass with the coast free, put back on the isobath and within the bound
    (:mod:`meshviz.core.coastfit`). Where the pass cut off a feature that local splits cannot
    restore, it is run again from the same input with the coast there pinned. A generator (it
    yields a Progress line per retry, ``elapsed()`` seconds) returning (points, triangles,
    edges, tags)."""
    for attempt in range(1, attempts + 1):
        out = yield from _timed(run or _default_run(), mmg_pass,
                                (pts, tri, edges, tags, tensor, p.hgrad, hausd, pins.required(pts, edges, tags)),
                                cancel, "remesh", k, p.max_passes, len(pts), len(tri), t0, eta, f"pass {k}")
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


#: MMG2D throughput model for ETAs (heartbeats): elements per second at ``n`` output elements,
#: fitted to one pass with an anisotropic metric on this machine kind (46 k → 50 k/s,
#: 192 k → 34 k/s, 754 k → 24 k/s, 3.0 M → 18 k/s; VERIFIED.md).
def mmg_rate(n: float) -> float:
    """Predicted MMG2D throughput, output elements per second, for a pass making ``n``."""
    return 50e3 * (max(n, 1.0) / 46e3) ** -0.245


@dataclass(frozen=True, eq=False)
class PassResult:
    """What :func:`iter_passes` returns: the remeshed arrays and one dict per metric pass."""

    points: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    tags: np.ndarray
    passes: list[dict]
    coast_fit: dict | None = None


def seed_size(metric: Metric) -> float:
    """h0 of the seeding pass, projected metres: an isotropic size at SEED_FRACTION of the
    predicted density over the whole sea, capped at h_max."""
    g = metric.grid
    predicted = metric.density(g.depth > 0)
    area = float(np.sum(g.depth > 0) * g.dx * g.dy)
    h0 = np.sqrt((4.0 / np.sqrt(3.0)) * area / max(predicted * SEED_FRACTION, 1.0))
    return float(min(h0, metric.size_bounds[1] * float(np.median(g.scale))))


def _timed(run, fn, args, cancel, stage, step, total, n_v, n_e, t0, eta, what):
    """Run one MMG2D call through ``run`` (killable), turning its ticks into heartbeat Progress."""
    gen = run(fn, args, cancel)
    while True:
        try:
            tick = next(gen)
        except StopIteration as stop:
            return stop.value
        left = f", about {max(eta - tick.seconds, 0.0):.0f} s left" if eta else ""
        yield Progress(stage, step, total, n_v, n_e, time.perf_counter() - t0,
                       f"{what}: {tick.seconds:.0f} s{left}", data={"heartbeat": tick.seconds, "eta": eta})


def iter_seed(points, triangles, edges, tags, h0: float, cancel=None, run=None, t0=None, total=0):
    """Seeding pass: an isotropic MMG2D pass at size ``h0`` (projected m), boundary required.

    It puts interior vertices where the metric can be sampled; without it pass 1 sees the metric
    only at the boundary and over-refines the interior (measured on coarse: 88 k vertices and
    3 s for a 29 k-vertex result, then 2 more passes). Yields heartbeats, returns
    (points, triangles, edges, tags).
    """
    run = run or _default_run()
    t0 = time.perf_counter() if t0 is None else t0
    iso = np.zeros((len(points), 3))
    iso[:, 0] = iso[:, 2] = 1.0 / h0**2
    return (yield from _timed(run, mmg_pass, (points, triangles, edges, tags, iso, None), cancel,
                              "seed", 0, total, len(points), len(triangles), t0, 0.0, "seeding pass"))


def iter_passes(points, triangles, edges, tags, metric: Metric, params: MesherParams,
                cancel: Callable[[], bool] | None = None, run=None, t0: float | None = None,
                predicted: float | None = None, isobath: Isobath | None = None,
                ) -> Generator[Progress, None, PassResult]:
    """The pass loop, the same for one sea and for every tile.

    Repeat: evaluate the metric **from the bathymetry** at the current vertices
    (``metric.tensor_at``), remesh with MMG2D, until the vertex count changes by less than
    ``params.tolerance`` or ``params.max_passes`` is reached. With ``params.move_coast`` (and an
    ``isobath``) COAST edges are free within the Hausdorff bound and put back on the isobath after
    each pass (:mod:`meshviz.core.coastfit`); every other edge (OPEN, INTERFACE) stays required.

    Parameters
    ----------
    points : (n, 2) float64, projected metres
    triangles : (m, 3) int
    edges : (k, 2) int, tags : (k,) int8
        Boundary edges and their tags (:mod:`meshviz.core.mesh`).
    metric : Metric
    params : MesherParams
    cancel : callable or None
        Polled between passes and, through ``run``, during each pass.
    run : callable or None
        How a pass is run: :func:`meshviz.core.executor.call` (a killable child, the default) or
        :func:`~meshviz.core.executor.run_inline` (inside a child already).
    predicted : float or None
        Expected element count, for the ETA of the first pass's heartbeats.
    isobath : Isobath or None
        The 0 m isobath the coast is fitted to when it moves.
    """
    run = run or _default_run()
    p = params
    t0 = time.perf_counter() if t0 is None else t0
    pts, tri = points, triangles
    passes = []
    prev_n = None
    eta = (predicted / mmg_rate(predicted)) if predicted else 0.0
    move = p.move_coast and isobath is not None
    pins = CoastPins()
    if move:
        pins.pin_necks(pts, edges, tags)
    # MMG2D's Hausdorff parameter is one absolute distance: a quarter of the smallest size.
    hausd = p.hausdorff * metric.size_bounds[0] * float(np.median(metric.grid.scale))
    for k in range(1, p.max_passes + 1):
        if cancel is not None and cancel():
            raise Cancelled("meshing cancelled")
        ts = time.perf_counter()
        tensor = metric.tensor_at(pts)
        te = time.perf_counter()
        if move:
            pts, tri, edges, tags = yield from _free_coast_pass(
                pts, tri, edges, tags, tensor, p, hausd, isobath, pins, k,
                lambda: time.perf_counter() - t0, run=run, cancel=cancel, t0=t0, eta=eta)
        else:
            pts, tri, edges, tags = yield from _timed(
                run, mmg_pass, (pts, tri, edges, tags, tensor, p.hgrad), cancel, "remesh", k,
                p.max_passes, len(pts), len(tri), t0, eta, f"pass {k}")
        tm = time.perf_counter()
        eta = tm - te  # a pass on an adapted mesh costs about what the one that made it did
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
    if move:
        # Back within the bound by local splits. No MMG2D pass follows: with the coast required
        # it re-meshes the coastal band worse than the free passes left it (measured on coarse:
        # β 0.848 → 0.842, elements with β < 0.5 1 316 → 1 706).
        pts, tri, edges, tags, coast_fit = close_coast(pts, tri, edges, tags, isobath, p.hausdorff)
    return PassResult(pts, tri, edges, tags, passes, coast_fit)


def _default_run():
    from .executor import call

    return call


def finished_mesh(domain: Domain, pts, tri, edges, tags) -> Mesh:
    """The validated :class:`Mesh` (counter-clockwise triangles, lon/lat) from pass arrays."""
    lon, lat = domain.projector.inverse(pts[:, 0], pts[:, 1])
    mesh = Mesh(pts, _ccw(pts, tri).astype(np.int64), np.asarray(edges, np.int64),
                np.asarray(tags, np.int8), domain.crs, np.column_stack([lon, lat]))
    mesh.validate()
    return mesh


def iter_mesh(
    domain: Domain,
    metric: Metric,
    params: MesherParams | None = None,
    cancel: Callable[[], bool] | None = None,
    tiling=None,
) -> Generator[Progress, None, MeshResult]:
    """Mesh ``domain`` to ``metric``; yields :class:`Progress`, returns :class:`MeshResult`.

    ``cancel`` is polled between steps and during every MMG2D pass (which runs in a killable
    child process); when it returns True, :class:`Cancelled` is raised. ``tiling`` (a
    :class:`meshviz.core.tiling.TilingParams`) meshes in tiles when the prediction is above its
    threshold (see :mod:`meshviz.core.tiling`). Use ``result = yield from iter_mesh(...)`` or
    :func:`mesh_domain`.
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
    isobath = Isobath(domain) if p.move_coast else None
    if tiling is not None:
        from .tiling import iter_tiled, tile_count

        k = tile_count(metric, tiling)
        if k > 1:
            out = yield from iter_tiled(domain, metric, bnd, p, tiling, k, cancel, t0, isobath=isobath)
            mesh = finished_mesh(domain, out.points, out.triangles, out.edges, out.tags)
            timings.update(out.seconds)
            timings["total"] = time.perf_counter() - t0
            # the passes of round 1 and one per migration round: more than max_passes can be
            yield Progress("done", len(out.passes), max(len(out.passes), p.max_passes), mesh.n_vertices,
                           mesh.n_elements, timings["total"],
                           f"mesh: {mesh.n_vertices} vertices, {mesh.n_elements} elements")
            return MeshResult(mesh, bnd, out.passes, timings, None, out.tiles, out.cut_segments, out.summary)
    pts, tri = initial_triangulation(bnd)
    edges, tags = bnd.edges, bnd.tags
    timings["triangulate"] = time.perf_counter() - t0 - timings["boundary"]
    yield Progress("triangulate", 0, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                   f"initial triangulation: {len(tri)} triangles")
    # 1/16 and 1/4 of the predicted density gave the same mesh size and gauges on coarse; 1/16
    # is 4× cheaper on fine.
    h0 = seed_size(metric)
    pts, tri, edges, tags = yield from iter_seed(pts, tri, edges, tags, h0, cancel, t0=t0, total=p.max_passes)
    yield Progress("seed", 0, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                   f"seeding pass: {len(pts)} vertices at {h0 / 1e3:.1f} km")
    g = metric.grid
    predicted = metric.density(g.depth > 0)
    out = yield from iter_passes(pts, tri, edges, tags, metric, p, cancel, t0=t0, predicted=predicted,
                                 isobath=isobath)
    mesh = finished_mesh(domain, out.points, out.triangles, out.edges, out.tags)
    timings["total"] = time.perf_counter() - t0
    yield Progress("done", len(out.passes), p.max_passes, mesh.n_vertices, mesh.n_elements, timings["total"],
                   f"mesh: {mesh.n_vertices} vertices, {mesh.n_elements} elements")
    return MeshResult(mesh, bnd, out.passes, timings, out.coast_fit)


def mesh_domain(domain, metric, params=None, cancel=None, on_progress=None, tiling=None) -> MeshResult:
    """Run :func:`iter_mesh` to the end, calling ``on_progress(Progress)`` at each step."""
    return drain(iter_mesh(domain, metric, params, cancel, tiling), on_progress)
