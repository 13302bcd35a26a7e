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
(with fewer, γ falls short of a cold run's: docs/performance.md, "Constants and the measurements
behind them").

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

from dataclasses import dataclass
from typing import Generator

import numpy as np
import shapely

from ..errors import MeshingError
from ..mesh import COAST, MeshArrays
from ..metric.tensors import relative_eigenvalues
from ..params import MesherParams, Params
from ..progress import MeshLanded, PassLanded, Progress, relay
from .coastpins import CoastPins
from .loops import boundary_loops
from .mmg import CHEAP, constrained_delaunay, handed
from .passes import CoastFit, PassContext, PassResult, PassStep, Runner, iter_free_coast_pass, iter_mmg, iter_passes

#: Largest factor by which the predicted element count may change for a warm remesh.
MAX_RATIO = 2.0
#: A vertex has changed when some edge length through it changes by more than this fraction
#: between the old metric and the new (:func:`change`).
CHANGED = 0.03
#: Before the passes, the changed vertices' sizes are multiplied by this in a cheap pass (the
#: mesh there coarsened), so that the passes reach the new density from below, as a cold run's
#: do from its seed; without it a change inside MMG2D's tolerance band is never acted on (the
#: values tried: docs/performance.md, "The warm remesh").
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


@dataclass(frozen=True, eq=False)
class _Surgery:
    """Arrays after a fill or a cut: the new ``mesh``, which of the old triangles were kept
    ((m_old,) bool) and how many new ones follow them."""

    mesh: MeshArrays
    kept: np.ndarray
    made: int


def _fill(mesh: MeshArrays, loop: np.ndarray) -> _Surgery:
    """Triangulate the hole bounded by ``loop`` (vertex ids): the island is dropped."""
    points, edges = mesh.points, mesh.edges
    poly = shapely.Polygon(points[loop])
    if not poly.is_valid:
        poly = shapely.make_valid(poly)
    new = loop[constrained_delaunay(poly, points[loop])]
    on_loop = np.zeros(len(points), bool)
    on_loop[loop] = True
    keep = ~(on_loop[edges[:, 0]] & on_loop[edges[:, 1]])
    out = MeshArrays(points, np.vstack([mesh.triangles, new]), edges[keep], mesh.tags[keep])
    return _Surgery(out, np.ones(mesh.n_elements, bool), len(new))


def _cut(mesh: MeshArrays, ring_xy: np.ndarray, metric, hausdorff: float) -> _Surgery:
    """Cut the island ``ring_xy`` (p, 2) into the mesh: the elements near it are removed, its
    ring discretised to ``metric`` and the gap between the two triangulated (no Steiner points;
    the passes that follow adapt it). Raises MeshingError when the cavity is not a simple polygon
    inside the sea."""
    from ..geo.sea import Ring
    from .boundary import discretise_ring

    points, triangles = mesh.points, mesh.triangles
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
        all_points = np.vstack([points, ring_pts])
        new = constrained_delaunay(poly, all_points)
        if new is None:
            raise MeshingError("the triangulation of an island's cavity added a vertex")
        base, m = len(points), len(ring_pts)
        ring_edges = np.column_stack([base + np.arange(m), base + (np.arange(m) + 1) % m])
        out = MeshArrays(all_points, np.vstack([triangles[~take], new]), np.vstack([mesh.edges, ring_edges]),
                         np.concatenate([mesh.tags, np.full(m, COAST, np.int8)]))
        return _Surgery(out, ~take, len(new))
    raise MeshingError("no simple cavity could be cut around an island to add")


def _local_size(metric, xy: np.ndarray) -> float:
    """The largest metric size h_par at the points (projected metres), a cavity's margin."""
    s = metric.at(xy)
    return float(np.max(s.h_par) * np.median(metric.grid.scale))


@dataclass(frozen=True, eq=False)
class Islands:
    """What :func:`adjust_islands` returns: the adjusted ``mesh``, the (n,) bool of the vertices
    of the triangles it made (``touched``), and the counts of islands ``dropped`` and ``added``."""

    mesh: MeshArrays
    touched: np.ndarray
    dropped: int
    added: int


def matched(a: shapely.Polygon, pool: list) -> bool:
    """Whether island polygon ``a`` overlaps one of ``pool`` (a point inside one lies in the other)."""
    rep = shapely.point_on_surface(a)
    return any(p.contains(rep) or a.contains(shapely.point_on_surface(p)) for p in pool)


@dataclass(frozen=True, eq=False)
class IslandChanges:
    """The islands two seas do not share, matched by overlap of their rings (:func:`matched`).

    ``old`` and ``new`` are the polygons of the two domains' islands, in their order; ``gone``
    indexes the old ones the new sea lacks, ``added`` the new ones the old sea lacks."""

    old: list
    new: list
    gone: list
    added: list


def island_changes(old_domain, new_domain) -> IslandChanges:
    """The :class:`IslandChanges` from ``old_domain``'s islands to ``new_domain``'s."""
    old = [shapely.Polygon(r.xy) for r in old_domain.islands]
    new = [shapely.Polygon(r.xy) for r in new_domain.islands]
    return IslandChanges(old, new, [i for i, a in enumerate(old) if not matched(a, new)],
                         [j for j, b in enumerate(new) if not matched(b, old)])


def adjust_islands(mesh: MeshArrays, old_domain, new_domain, metric, hausdorff: float) -> Islands:
    """Fill the islands ``new_domain`` drops and cut in those it adds (the ``metric`` and the
    Hausdorff bound discretise the added rings). Islands are matched by overlap of their rings."""
    changes = island_changes(old_domain, new_domain)
    old, gone, added = changes.old, changes.gone, changes.added
    fresh = np.zeros(mesh.n_elements, bool)  # the triangles made here
    if gone:
        loops, polys = _loop_polygons(mesh.points, mesh.edges)
        for i in gone:
            rep = shapely.point_on_surface(old[i])
            # the loop of the island: the smallest boundary loop around its point
            around = [k for k, pg in enumerate(polys) if pg.is_valid and pg.contains(rep)]
            if not around:
                raise MeshingError("the mesh has no hole for an island the new parameters drop")
            done = _fill(mesh, loops[min(around, key=lambda k: polys[k].area)])
            mesh, fresh = done.mesh, np.concatenate([fresh[done.kept], np.ones(done.made, bool)])
    for j in added:
        done = _cut(mesh, new_domain.islands[j].xy, metric, hausdorff)
        mesh, fresh = done.mesh, np.concatenate([fresh[done.kept], np.ones(done.made, bool)])
    # a cavity's inner vertices belong to no triangle any more: drop them, renumber the rest
    used = np.zeros(mesh.n_vertices, bool)
    used[mesh.triangles.ravel()] = True
    remap = np.cumsum(used) - 1
    triangles = remap[mesh.triangles]
    touched = np.zeros(int(used.sum()), bool)
    touched[triangles[fresh].ravel()] = True
    out = MeshArrays(mesh.points[used], triangles, remap[mesh.edges], mesh.tags)
    return Islands(out, touched, len(gone), len(added))


def change(m0: np.ndarray, m1: np.ndarray) -> np.ndarray:
    """Per point, the largest relative change of a length from metric ``m0`` to ``m1`` (each
    (n, 3) [m11, m12, m22]): max |log √λ| over the eigenvalues λ of m0⁻¹ m1, as a fraction
    (exp − 1). 0 where the metrics are equal."""
    lo, hi = relative_eigenvalues(m0, m1)
    lo = np.maximum(lo, 1e-300)
    return np.expm1(0.5 * np.maximum(np.abs(np.log(lo)), np.abs(np.log(hi))))


def iter_adapt(mesh: MeshArrays, changed: np.ndarray, metric, params: MesherParams, runner: Runner,
               isobath=None, predicted: float | None = None) -> Generator[Progress, None, PassResult]:
    """The coarsening pass where the metric changed (the ``changed`` (n,) vertices' sizes
    ×:data:`COARSEN`, splits and collapses only), then the pass loop of a cold run (a cheap
    pass, full ones until the count settles); returns the
    :class:`~meshviz.core.meshing.passes.PassResult`."""
    p = params
    tensor = handed(metric.tensor_at(mesh.points), p.along_factor)
    tensor[changed] /= COARSEN ** 2
    what = "coarsening where the metric changed"
    yield Progress(runner.stage, 0, p.max_passes, mesh.n_vertices, mesh.n_elements, runner.elapsed(),
                   f"{what}: {int(changed.sum()):,} of {mesh.n_vertices:,} vertices")
    step = PassStep(0, CHEAP, 0.0, what)
    if isobath is not None:
        hausd = p.hausdorff * metric.size_bounds[0] * float(np.median(metric.grid.scale))
        ctx = PassContext(p, runner, CoastFit(hausd, isobath, CoastPins()))
        mesh = yield from iter_free_coast_pass(mesh, tensor, ctx, step)
    else:
        mesh = yield from iter_mmg(mesh, tensor, PassContext(p, runner), step)
    return (yield from iter_passes(mesh, metric, p, runner, isobath, predicted))


def iter_landed(gen, domain, params: Params, finished_mesh):
    """Forward the pass loop's events, each landed pass (:class:`PassLanded`) as the
    :class:`MeshLanded` of the validated Mesh it made (``finished_mesh(domain, arrays)``)."""

    def landed(prog):
        if not isinstance(prog, PassLanded):
            return prog
        return MeshLanded(prog.stage, prog.step, prog.total, prog.vertices, prog.elements, prog.seconds,
                          prog.message, mesh=finished_mesh(domain, prog.mesh), number=prog.number,
                          final=False, params=params)

    return (yield from relay(gen, landed))
