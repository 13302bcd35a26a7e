"""Remeshing after a parameter change (the explorer's sliders): the warm remesh of a finished run.

:func:`iter_warm` adapts the mesh of a finished :class:`~meshviz.core.pipeline.RunResult` to new
design parameters with the pieces of :mod:`meshviz.core.meshing.warm` (why and when a warm
remesh applies, and how the mesh is adapted, is documented there), and ends as a cold run does
(:func:`meshviz.core.pipeline.iter_finish`): the gauges are against the paper's metric of the
new parameters.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Generator, Sequence

import numpy as np
import shapely

from .errors import MeshingError
from .gauges import hydrostatic
from .gauges.anisotropy import REGIONS, Region
from .gauges.quality import assess
from .mesh import COAST, INTERFACE, Mesh, MeshArrays
from .meshing.isobath import Isobath
from .meshing.mesher import MeshResult, finished_mesh
from .meshing.mmg import ccw
from .meshing.optimise import iter_optimise
from .meshing.passes import Runner
from .meshing.patch import PatchIslands, iter_patch, patch_elements
from .meshing.tiling.seams import seam_gauges
from .meshing.warm import CHANGED, Islands, adjust_islands, change, cold_reason, iter_adapt, iter_landed
from .params import Params
from .pipeline import iter_finish, iter_run, targets
from .progress import ColdStart, Measuring, MeshLanded, Progress, relay


def iter_warm(previous, params: Params, cancel: Callable[[], bool] | None = None,
              regions: Sequence[Region] = REGIONS, tiling=None,
              ) -> Generator[Progress, None, object]:
    """Adapt ``previous.mesh`` (a :class:`~meshviz.core.pipeline.RunResult`) to ``params``;
    yields Progress, returns a :class:`~meshviz.core.pipeline.RunResult` whose gauges are
    against the paper's metric of ``params``, like a cold run's.

    Each pass that lands yields a :class:`~meshviz.core.progress.MeshLanded` (``final`` False)
    so that a viewer can show it at once; the finished mesh (after the optimiser) comes as one
    with ``final`` True just before the gauges are measured. When :func:`cold_reason` gives a
    reason, a :class:`~meshviz.core.progress.ColdStart` says it and a cold run follows
    (``tiling`` is passed to it). ``result.meshed.warm`` records how the mesh was made.
    """
    prepared = previous.prepared
    runner = Runner(cancel=cancel, stage="warm")

    def cold(reason):
        yield ColdStart("warm", 0, 0, 0, 0, runner.elapsed(), f"meshing from scratch: {reason}", reason=reason)
        prep, old, new = prepared, previous.params.tides, params.tides
        if new.enabled and (old.path, old.format, old.constituent) != (new.path, new.format, new.constituent):
            from .metric.tides.prepare import with_tides

            prep = with_tides(prepared, new)  # the previous run's tides were read for another file
        result = yield from iter_run(prep, params, cancel, regions, tiling)
        return dataclasses.replace(result, meshed=dataclasses.replace(result.meshed, warm={"cold": reason}))

    reason = cold_reason(previous, params)
    if reason is not None:
        return (yield from cold(reason))
    aims = targets(prepared, params)
    start = MeshArrays.of(previous.mesh)
    islands = Islands(start, np.zeros(start.n_vertices, bool), 0, 0)
    if aims.domain is not previous.domain and len(aims.domain.islands) + len(previous.domain.islands):
        try:
            islands = adjust_islands(start, previous.domain, aims.domain, aims.mesher_metric,
                                     params.mesher.hausdorff)
        except MeshingError as exc:
            return (yield from cold(f"the islands changed and the old mesh cannot take them ({exc})"))
    pts = islands.mesh.points
    isobath = Isobath(aims.domain) if params.mesher.move_coast else None
    # the triangles made to fill or cut in islands are new: coarsened as changed ones
    changed = (change(previous.mesher_metric.tensor_at(pts), aims.mesher_metric.tensor_at(pts)) > CHANGED)
    changed |= islands.touched
    passes = yield from iter_landed(
        iter_adapt(islands.mesh, changed, aims.mesher_metric, params.mesher, runner, isobath, aims.predicted),
        aims.domain, params, finished_mesh)
    meshed = MeshResult(finished_mesh(aims.domain, passes.mesh), previous.meshed.boundary, passes.passes,
                        {"total": runner.elapsed()}, passes.coast_fit,
                        warm=_record(previous.params, islands, changed))

    def final(prog):  # the optimised mesh is final: show it before the gauges are measured
        if not isinstance(prog, Measuring):
            return prog
        shown = MeshLanded("warm", prog.step, prog.total, prog.vertices, prog.elements, prog.seconds,
                           "the finished mesh; measuring its gauges", mesh=prog.mesh,
                           number=len(passes.passes), final=True, params=params)
        return shown, prog

    return (yield from relay(iter_finish(prepared, params, aims, meshed, regions, runner.t0), final))


def _record(before: Params, islands: Islands, changed: np.ndarray) -> dict:
    """How a warm mesh was made (``MeshResult.warm``): the design parameters it started from,
    the islands filled and cut in, the vertices whose metric changed."""
    m = before.metric
    return {"from": {"D_star": m.D_star, "h_star": m.h_star, "s": m.s, "h_min": m.h_min, "h_max": m.h_max},
            "islands_dropped": islands.dropped, "islands_added": islands.added,
            "vertices_changed": int(changed.sum()), "vertices": int(len(changed))}


#: The view is grown by this fraction of its size on every side before it is meshed, so that
#: the frozen rim's old sizes stay out of it (docs/performance.md, "The view-first remesh").
VIEW_MARGIN = 0.3
#: Above this share of the mesh's elements in the view's patch a view-first remesh does not pay:
#: the whole sea is remeshed at once.
VIEW_SHARE = 0.5


@dataclass(frozen=True, eq=False)
class ViewResult:
    """The sea in view meshed to new parameters before the rest: a patch of the mesh shown.

    It has the attributes of a :class:`~meshviz.core.pipeline.RunResult` that the explorer reads,
    for the patch: ``meshed.mesh`` is the patch (its rim edges INTERFACE, validated as a patch),
    its gauges are against the paper's metric of ``params`` (eqs 8–10), as a cold run's.

    Attributes
    ----------
    base : RunResult
        The finished run the patch was cut from (its mesh holds the rest of the sea).
    replaced : (m_base,) bool
        The base mesh's elements the patch replaces.
    view_box : tuple
        The view (x0, x1, y0, y1), projected metres, before the margin.
    seams : dict
        β and γ near the rim against the rest of the patch
        (:func:`~meshviz.core.meshing.tiling.seams.seam_gauges`).
    """

    prepared: object
    params: Params
    domain: object
    metric: object
    mesher_metric: object
    meshed: MeshResult
    quality: object
    quality_mesher: object
    hydrostatic: dict
    predicted_elements: int
    base: object
    replaced: np.ndarray
    view_box: tuple
    seams: dict
    seconds: dict

    @property
    def mesh(self):
        return self.meshed.mesh


def view_patch(previous, view_box_m, margin: float = VIEW_MARGIN) -> np.ndarray | None:
    """(m,) bool: the elements of ``previous.mesh`` a view-first remesh of ``view_box_m`` (x0,
    x1, y0, y1 projected metres) meshes again, or None when they are more than
    :data:`VIEW_SHARE` of the mesh or none (remesh the whole sea instead)."""
    replaced = patch_elements(previous.mesh, view_box_m, margin)
    share = replaced.mean() if len(replaced) else 1.0
    return replaced if 0 < share <= VIEW_SHARE else None


def view_reason(previous, params: Params) -> str | None:
    """Why the sea in view cannot be meshed first from ``previous`` for ``params`` (the sea
    itself changed), or None."""
    if params.domain != previous.params.domain:
        return "the domain parameters changed (CRS, grid spacing, islands or channels)"
    return None


def iter_view_first(previous, params: Params, view_box_m, cancel: Callable[[], bool] | None = None,
                    margin: float = VIEW_MARGIN, inline: bool = False) -> Generator[Progress, None, ViewResult]:
    """Mesh the part of the sea in ``view_box_m`` (x0, x1, y0, y1 projected metres) to
    ``params`` first: the patch of ``previous.mesh`` (a RunResult) around the view
    (:func:`view_patch`), meshed as a cold run meshes the sea against its frozen rim
    (:func:`~meshviz.core.meshing.patch.iter_patch`), then the optimiser's flips and moves, then
    its gauges. ``inline`` runs its MMG2D passes in this process (for a caller that is itself a
    killable child: no fork per pass). Yields Progress (stage "view"), returns the
    :class:`ViewResult`. Raises :class:`~meshviz.core.errors.MeshingError` when the view cannot
    go first (:func:`view_reason`, no patch, an island the patch cannot take); the caller then
    remeshes the whole sea.
    """
    from .executor import run_inline

    runner = Runner(run_inline if inline else None, cancel, stage="view", split=False)
    reason = view_reason(previous, params)
    replaced = view_patch(previous, view_box_m, margin) if reason is None else None
    if replaced is None:
        raise MeshingError(reason or "the view holds most of the sea (or none of it)")
    prepared = previous.prepared
    aims = targets(prepared, params)
    isobath = Isobath(aims.domain) if params.mesher.move_coast else None
    base = previous.mesh
    islands = PatchIslands()
    if aims.domain is not previous.domain:
        from .meshing.warm import island_changes

        changes = island_changes(previous.domain, aims.domain)
        if changes.gone or changes.added:
            replaced, outline = _around_changed_islands(changes, base, replaced)
            islands = _patch_islands(changes, aims.domain, outline, aims.mesher_metric, params.mesher.hausdorff)
    patch = yield from iter_patch(base, replaced, aims.mesher_metric, params.mesher, isobath, runner, islands)
    mesh = patch_mesh(patch.mesh, aims.domain)
    optimised = None
    if params.mesher.optimise:
        # a preview: without the searched moves, which the whole sea that replaces it has
        mesh, optimised = yield from iter_optimise(mesh, aims.mesher_metric, prepared.projector, runner.t0,
                                                   search=False)
    mesh.validate(patch=True)
    yield Measuring("view", len(patch.passes), len(patch.passes), mesh.n_vertices, mesh.n_elements,
                    runner.elapsed(), "measuring the view's gauges", mesh=mesh)
    quality, quality_mesher, hydro, seams = _view_gauges(prepared, params, aims, mesh)
    meshed = MeshResult(mesh, previous.meshed.boundary, patch.passes, {"total": runner.elapsed()},
                        patch.coast_fit, optimised=optimised)
    return ViewResult(prepared, params, aims.domain, aims.metric, aims.mesher_metric, meshed, quality,
                      quality_mesher, hydro, aims.predicted, previous, patch.replaced, tuple(view_box_m), seams,
                      {"view": runner.elapsed()})


def _view_gauges(prepared, params: Params, aims, mesh: Mesh):
    """The gauges of the view's patch against the paper's metric (and the mesher's when it
    differs), eq. 4 on its depths, and its seam at the rim."""
    quality = assess(mesh, aims.metric, "paper")
    quality_mesher = None if aims.mesher_metric is aims.metric else assess(mesh, aims.mesher_metric, "paper ∩ tidal")
    depth = prepared.grid.sample(mesh.points)[0]
    hydro = hydrostatic.summary(mesh.triangles, depth, params.metric.s, params.metric.depth_min)
    rim = mesh.boundary_edges[mesh.boundary_tags == INTERFACE]
    seams = seam_gauges(mesh, aims.metric, quality.beta, quality.gamma, quality.edges, mesh.points[rim])
    return quality, quality_mesher, hydro, seams


def patch_mesh(arrays: MeshArrays, domain) -> Mesh:
    """A patch's arrays as a :class:`Mesh` (counter-clockwise, lon/lat), not yet validated."""
    pts = arrays.points
    lon, lat = domain.projector.inverse(pts[:, 0], pts[:, 1])
    return Mesh(pts, ccw(pts, arrays.triangles).astype(np.int64), np.asarray(arrays.edges, np.int64),
                np.asarray(arrays.tags, np.int8), domain.crs, np.column_stack([lon, lat]))


def _filled(triangles) -> shapely.Geometry:
    """The union of the triangle polygons ``triangles`` with its holes filled: the patch's outline."""
    parts = shapely.get_parts(shapely.union_all(triangles))
    return shapely.union_all([shapely.Polygon(p.exterior) for p in parts])


def _around_changed_islands(changes, mesh: Mesh, replaced: np.ndarray, rounds: int = 3):
    """``replaced`` grown to hold whole every island that changes (``changes``, an
    :class:`~meshviz.core.meshing.warm.IslandChanges`) and reaches it: the elements within one
    local element size of such an island join the patch (at most ``rounds`` times). Returns the
    grown ``replaced`` and its outline (:func:`_filled`)."""
    changed = [changes.old[i] for i in changes.gone] + [changes.new[j] for j in changes.added]
    tris = shapely.polygons(mesh.points[mesh.triangles])
    filled = _filled(tris[replaced])
    for _ in range(rounds):
        crossing = [p for p in changed if filled.intersects(p) and not filled.contains(p)]
        if not crossing:
            break
        grow = np.zeros(len(replaced), bool)
        for p in crossing:
            reach = p.buffer(np.sqrt(max(p.area, 1.0)) + 2.0 * float(np.sqrt(np.median(mesh.areas()))))
            grow |= shapely.intersects(tris, reach)
        replaced = replaced | grow
        filled = _filled(tris[replaced])
    return replaced, filled


def _patch_islands(changes, new, filled, metric, hausdorff: float) -> PatchIslands:
    """The islands the new sea ``new`` drops or adds (``changes``) inside the patch whose outline
    is ``filled``, those added discretised to ``metric`` within the Hausdorff bound; MeshingError
    when one that changes reaches the patch's edge (it cannot be filled or cut in there)."""
    from .geo.sea import Ring
    from .meshing.boundary import discretise_ring

    # matched against every island of the other sea (island_changes): the ring of one that stays
    # may be simplified another way at the new h_min and so reach the patch in one sea only
    dropped = [changes.old[i] for i in changes.gone if filled.intersects(changes.old[i])]
    added = [j for j in changes.added if filled.intersects(changes.new[j])]
    if not all(filled.contains(a) for a in dropped) or not all(filled.contains(changes.new[j]) for j in added):
        raise MeshingError("an island that changes with these values reaches the edge of the view's patch")
    rings = tuple(discretise_ring(Ring(np.zeros_like(r.xy), r.xy, np.full(len(r.xy), COAST, np.int8), 0.0),
                                  metric, hausdorff) for r in (new.islands[j] for j in added))
    return PatchIslands(tuple(dropped), rings)
