"""Warm remesh: adapt a finished run's mesh to changed design parameters (the explorer's sliders).

A cold run meshes from the boundary: discretisation, a seeding pass, a cheap pass and the full
passes (:mod:`meshviz.core.meshing.passes`). A slider step changes the metric by some tens of per cent
on about half the vertices (s: the coast and the slope; h_min: the shallows; D*: everything
between the clips), so the mesh on screen is already close to the new one. The warm remesh
(:func:`meshviz.core.remesh.iter_warm`, which uses this module's pieces) starts MMG2D from it:
the metric of the new parameters is evaluated **from the bathymetry** at its vertices; where
it changed (:func:`change` > :data:`CHANGED`) the mesh is first coarsened in a cheap pass
(:data:`COARSEN`), then the pass loop of a cold run follows (a cheap pass, full passes split over
the cores until the count settles), then the optimiser and the gauges of a cold run
(:func:`meshviz.core.pipeline.iter_finish`). The coast is put back on the new domain's isobath
after every pass, as in a cold run. Every pass that lands is yielded with its mesh, so the
explorer shows the new values after the first pass, long before the last.

What it saves is the boundary discretisation and the seeding pass, and the coast keeps its
place where nothing changed; the full passes, most of a run's time, it needs as a cold run does
(one full pass fewer left γ 0.005 low on coarse).

The domain depends on h_min (islands smaller than ``island_area_factor · h_min²`` are dropped,
channels narrower than ``channel_factor · h_min`` closed). When h_min moves, islands the new
parameters drop are filled (their hole triangulated) and islands they keep are cut in (the
elements around them removed, the island's ring discretised to the new metric and the gap
triangulated), before the passes.

When the change is too large, :func:`cold_reason` says why and the warm remesh runs a cold
:func:`~meshviz.core.pipeline.iter_run` instead:

* the domain, mesher or tidal-file parameters changed (the sea itself, or how it is meshed,
  is different: nothing of the old mesh is reusable with confidence);
* the bathymetry is another (a new :class:`~meshviz.core.pipeline.Prepared`);
* the predicted element count changes by more than :data:`MAX_RATIO` (×2 or ÷2): adapting would
  then insert or remove most vertices, which costs as much as a cold run, and the old mesh's
  layout would bias the new one;
* an island cannot be cut into the old mesh (no simple cavity around it inside the sea).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
import shapely

from ..errors import MeshingError
from ..mesh import COAST
from ..params import Params
from ..progress import Progress
from .loops import boundary_loops

#: Largest factor by which the predicted element count may change for a warm remesh.
MAX_RATIO = 2.0
#: A vertex has changed when some edge length through it changes by more than this fraction
#: between the old metric and the new (:func:`change`).
CHANGED = 0.03
#: Before the passes, the changed vertices' sizes are multiplied by this in a cheap pass (the
#: mesh there coarsened), so that the passes reach the new density from below, as a cold run's
#: do from its seed. Without it a change inside MMG2D's tolerance band ([1/√2, √2] in edge
#: length) is never acted on: D* +20 % gave 3 % fewer vertices than a cold run and γ −0.007.
#: Measured on coarse against cold runs of the new values (``benchmarks/bench_speed.py --warm``:
#: s, h_min, D* at ±20 %): β −0.0031 … +0.0006, γ −0.0074 … +0.0030, which is the size of MMG2D's
#: own last-bit noise (γ 0.854–0.858 over 11 cold meshes, docs/testing.md). 1.5 and 1.7 were
#: tried: neither was better on every step, and both failed test_warm's band case (γ −0.008).
#: Remeshing only the elements near the changed vertices (their share: 50–70 % for every
#: slider) was tried and left γ 0.01–0.02 low.
COARSEN = 2.0


def cold_reason(previous, params: Params, prepared=None) -> str | None:
    """Why ``params`` must be meshed from scratch rather than from ``previous`` (a
    :class:`~meshviz.core.pipeline.RunResult`), or None when a warm remesh applies."""
    p0 = previous.params
    if prepared is not None and prepared is not previous.prepared:
        return "the bathymetry or the sea is another"
    if params.domain != p0.domain:
        return "the domain parameters changed (CRS, grid spacing, islands or channels)"
    if params.mesher != p0.mesher:
        return "the mesher's parameters changed"
    t0, t1 = p0.tides, params.tides
    if (t0.enabled, t0.path, t0.format, t0.constituent) != (t1.enabled, t1.path, t1.format, t1.constituent):
        return "the tidal file or constituent changed"
    new = previous.prepared.predicted_elements(params.metric, params.tides)
    old = max(previous.predicted_elements, 1)
    if not (1.0 / MAX_RATIO <= new / old <= MAX_RATIO):
        return (f"the predicted size changes from {old:,} to {new:,} elements "
                f"(more than ×{MAX_RATIO:g}): adapting costs as much as meshing")
    return None


def _loop_polygons(points: np.ndarray, edges: np.ndarray):
    """The mesh boundary's loops (vertex arrays) and their polygons."""
    loops = boundary_loops(edges)
    return loops, [shapely.Polygon(points[lp]) for lp in loops]


def _fill(points, triangles, edges, tags, loop):
    """Triangulate the hole bounded by ``loop`` (vertex ids): the island is dropped."""
    poly = shapely.Polygon(points[loop])
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
    coords = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(-1, 4, 2)[:, :3]
    lookup = {tuple(p): int(i) for i, p in zip(loop.tolist(), points[loop].tolist())}
    new = np.array([[lookup[tuple(c)] for c in t] for t in coords.tolist()], np.int64)
    on_loop = np.zeros(len(points), bool)
    on_loop[loop] = True
    keep = ~(on_loop[edges[:, 0]] & on_loop[edges[:, 1]])
    return np.vstack([triangles, new]), edges[keep], tags[keep], np.ones(len(triangles), bool), len(new)


def _cut(points, triangles, edges, tags, ring_xy, metric, hausdorff):
    """Cut the island ``ring_xy`` (p, 2) into the mesh: the elements near it are removed, its
    ring discretised to ``metric`` and the gap between the two triangulated (no Steiner points;
    the passes that follow adapt it). Raises MeshingError when the cavity is not a simple polygon
    inside the sea."""
    from ..geo.sea import Ring
    from .boundary import discretise_ring

    island = shapely.Polygon(ring_xy)
    ring = Ring(np.zeros_like(ring_xy), ring_xy, np.full(len(ring_xy), COAST, np.int8), 0.0)
    ring_pts = discretise_ring(ring, metric, hausdorff)
    centre = points[triangles].mean(axis=1)
    size = np.sqrt(abs(shapely.area(island)))
    for grow in (1.0, 2.0, 4.0):
        reach = island.buffer(grow * max(size, 1.0) + grow * _local_size(metric, ring_xy))
        take = shapely.contains_xy(reach, centre[:, 0], centre[:, 1])
        take |= shapely.intersects(shapely.polygons(points[triangles]), island)
        if not take.any():
            continue
        cavity = shapely.union_all(shapely.polygons(points[triangles[take]]))
        if (cavity.geom_type != "Polygon" or len(cavity.interiors)
                or not cavity.buffer(-1e-6 * size).contains(island)):
            continue
        outer = np.asarray(cavity.exterior.coords)[:-1]
        poly = shapely.Polygon(outer, [ring_pts])
        if not poly.is_valid:
            continue
        ids = {tuple(p): int(i) for i, p in enumerate(points.tolist())}
        base = len(points)
        for j, q in enumerate(ring_pts.tolist()):
            ids[tuple(q)] = base + j
        tris = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
        coords = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(-1, 4, 2)[:, :3]
        try:
            new = np.array([[ids[tuple(c)] for c in t] for t in coords.tolist()], np.int64)
        except KeyError:
            raise MeshingError("the triangulation of an island's cavity added a vertex") from None
        m = len(ring_pts)
        ring_edges = np.column_stack([base + np.arange(m), base + (np.arange(m) + 1) % m])
        return (np.vstack([points, ring_pts]), np.vstack([triangles[~take], new]),
                np.vstack([edges, ring_edges]), np.concatenate([tags, np.full(m, COAST, np.int8)]),
                ~take, len(new))
    raise MeshingError("no simple cavity could be cut around an island to add")


def _local_size(metric, xy: np.ndarray) -> float:
    """The largest metric size h_par at the points (projected metres), a cavity's margin."""
    s = metric.at(xy)
    return float(np.max(s.h_par) * np.median(metric.grid.scale))


def adjust_islands(points, triangles, edges, tags, old_domain, new_domain, metric, hausdorff: float):
    """Fill the islands ``new_domain`` drops and cut in those it adds; returns the arrays, the
    (n,) bool of the vertices of the triangles made, and the ``(dropped, added)`` counts. Islands
    are matched by overlap of their rings."""
    old = [shapely.Polygon(r.xy) for r in old_domain.islands]
    new = [shapely.Polygon(r.xy) for r in new_domain.islands]

    def matched(a, pool):
        rep = shapely.point_on_surface(a)
        return any(p.contains(rep) or a.contains(shapely.point_on_surface(p)) for p in pool)

    gone = [i for i, a in enumerate(old) if not matched(a, new)]
    added = [j for j, b in enumerate(new) if not matched(b, old)]
    fresh = np.zeros(len(triangles), bool)  # the triangles made here
    if gone:
        loops, polys = _loop_polygons(points, edges)
        for i in gone:
            rep = shapely.point_on_surface(old[i])
            # the loop of the island: the smallest boundary loop around its point
            around = [k for k, pg in enumerate(polys) if pg.is_valid and pg.contains(rep)]
            if not around:
                raise MeshingError("the mesh has no hole for an island the new parameters drop")
            k = min(around, key=lambda k: polys[k].area)
            triangles, edges, tags, kept, n_new = _fill(points, triangles, edges, tags, loops[k])
            fresh = np.concatenate([fresh[kept], np.ones(n_new, bool)])
    for j in added:
        points, triangles, edges, tags, kept, n_new = _cut(points, triangles, edges, tags,
                                                           new_domain.islands[j].xy, metric, hausdorff)
        fresh = np.concatenate([fresh[kept], np.ones(n_new, bool)])
    # a cavity's inner vertices belong to no triangle any more: drop them, renumber the rest
    used = np.zeros(len(points), bool)
    used[triangles.ravel()] = True
    remap = np.cumsum(used) - 1
    triangles = remap[triangles]
    touched = np.zeros(int(used.sum()), bool)
    touched[triangles[fresh].ravel()] = True
    return points[used], triangles, remap[edges], tags, touched, (len(gone), len(added))


def change(m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
    """Per point, the largest relative change of a length from metric ``m0`` to ``m1`` (each
    (n, 3) [m11, m12, m22]): max |log √λ| over the eigenvalues λ of m0⁻¹ m1, as a fraction
    (exp − 1). 0 where the metrics are equal."""
    a, b, c = m0[:, 0], m0[:, 1], m0[:, 2]
    det0 = a * c - b * b
    i11, i12, i22 = c / det0, -b / det0, a / det0
    p11, p12 = i11 * m1[:, 0] + i12 * m1[:, 1], i11 * m1[:, 1] + i12 * m1[:, 2]
    p21, p22 = i12 * m1[:, 0] + i22 * m1[:, 1], i12 * m1[:, 1] + i22 * m1[:, 2]
    tr, det = p11 + p22, p11 * p22 - p12 * p21
    disc = np.sqrt(np.maximum(0.25 * tr * tr - det, 0.0))
    lo, hi = np.maximum(0.5 * tr - disc, 1e-300), 0.5 * tr + disc
    return np.expm1(0.5 * np.maximum(np.abs(np.log(lo)), np.abs(np.log(hi))))


def iter_adapt(pts, tri, edges, tags, changed, metric, p, cancel, t0, predicted, isobath):
    """The coarsening pass where the metric changed (sizes ×:data:`COARSEN`, splits and collapses
    only), then the pass loop of a cold run (a cheap pass, full ones until the count settles);
    returns the :class:`~meshviz.core.meshing.passes.PassResult`."""
    from ..executor import call
    from .coastpins import CoastPins
    from .mmg import CHEAP, mmg_pass
    from .passes import _timed, free_coast_pass, iter_passes

    tensor = metric.tensor_at(pts)
    tensor[changed] /= COARSEN ** 2
    what = "coarsening where the metric changed"
    yield Progress("warm", 0, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                   f"{what}: {int(changed.sum()):,} of {len(pts):,} vertices")
    if isobath is not None:
        hausd = p.hausdorff * metric.size_bounds[0] * float(np.median(metric.grid.scale))
        pts, tri, edges, tags = yield from free_coast_pass(
            pts, tri, edges, tags, tensor, p, hausd, isobath, CoastPins(), 0,
            lambda: time.perf_counter() - t0, run=call, cancel=cancel, t0=t0, options=CHEAP)
    else:
        pts, tri, edges, tags = yield from _timed(call, mmg_pass, (pts, tri, edges, tags, tensor, p.hgrad, None,
                                                                    None, CHEAP),
                                                  cancel, "warm", 0, p.max_passes, len(pts), len(tri), t0, 0.0, what)
    return (yield from iter_passes(pts, tri, edges, tags, metric, p, cancel, t0=t0, predicted=predicted,
                                   isobath=isobath, stage="warm"))


def iter_landed(gen, domain, params, finished_mesh):
    """Forward the pass loop's Progress, adding to each landed pass the Mesh it made."""
    while True:
        try:
            prog = next(gen)
        except StopIteration as stop:
            return stop.value
        data = prog.data if isinstance(prog.data, dict) else {}
        if "arrays" in data:
            mesh = finished_mesh(domain, *data["arrays"])
            prog = dataclasses.replace(prog, data={"mesh": mesh, "pass": data["pass"], "final": False,
                                                   "params": params})
        yield prog
