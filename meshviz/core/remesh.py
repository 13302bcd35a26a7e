"""Remeshing after a parameter change (the explorer's sliders): the warm remesh of a finished run.

:func:`iter_warm` adapts the mesh of a finished :class:`~meshviz.core.pipeline.RunResult` to new
design parameters with the pieces of :mod:`meshviz.core.meshing.warm` (why and when a warm
remesh applies, and how the mesh is adapted, is documented there), and ends as a cold run does
(:func:`meshviz.core.pipeline.iter_finish`): the gauges are against the paper's metric of the
new parameters.
"""

from __future__ import annotations

import dataclasses
import time
from typing import Callable, Generator, Sequence

import numpy as np

from .errors import MeshingError
from .gauges.anisotropy import REGIONS, Region
from .meshing.isobath import Isobath
from .meshing.mesher import MeshResult, finished_mesh
from .meshing.warm import CHANGED, adjust_islands, change, cold_reason, iter_adapt, iter_landed
from .params import Params
from .pipeline import check_budget, iter_finish, iter_run
from .progress import Progress


def iter_warm(previous, params: Params, cancel: Callable[[], bool] | None = None,
              regions: Sequence[Region] = REGIONS, tiling=None,
              ) -> Generator[Progress, None, object]:
    """Adapt ``previous.mesh`` (a :class:`~meshviz.core.pipeline.RunResult`) to ``params``;
    yields Progress, returns a :class:`~meshviz.core.pipeline.RunResult` whose gauges are
    against the paper's metric of ``params``, like a cold run's.

    Each pass that lands yields ``Progress(stage="warm", data={"mesh": Mesh, "pass": k,
    "final": False, "params": params})`` so that a viewer can show it at once; the finished mesh
    (after the optimiser) comes as ``final: True`` just before the gauges are measured. When
    :func:`cold_reason` gives a reason, a Progress says it and a cold run follows (``tiling`` is
    passed to it). ``result.meshed.warm`` records how the mesh was made.
    """
    prepared = previous.prepared
    t0 = time.perf_counter()

    def cold(reason):
        yield Progress("warm", 0, 0, 0, 0, time.perf_counter() - t0, f"meshing from scratch: {reason}",
                       data={"cold": reason})
        prep, old, new = prepared, previous.params.tides, params.tides
        if new.enabled and (old.path, old.format, old.constituent) != (new.path, new.format, new.constituent):
            from .metric.tides.prepare import with_tides

            prep = with_tides(prepared, new)  # the previous run's tides were read for another file
        result = yield from iter_run(prep, params, cancel, regions, tiling)
        return dataclasses.replace(result, meshed=dataclasses.replace(result.meshed, warm={"cold": reason}))

    reason = cold_reason(previous, params)
    if reason is not None:
        return (yield from cold(reason))
    metric = prepared.metric(params.metric)
    mesher_metric = prepared.metric(params.metric, params.tides) if params.tides.enabled else metric
    predicted = prepared.predicted_elements(params.metric, params.tides)
    check_budget(predicted, params)
    domain = prepared.domain(params.metric)
    m0 = previous.mesh
    pts, tri, edges, tags = m0.points, m0.triangles, m0.boundary_edges, m0.boundary_tags
    islands = (0, 0)
    touched = np.zeros(len(pts), bool)
    if domain is not previous.domain and len(domain.islands) + len(previous.domain.islands):
        try:
            pts, tri, edges, tags, touched, islands = adjust_islands(
                pts, tri, edges, tags, previous.domain, domain, mesher_metric, params.mesher.hausdorff)
        except MeshingError as exc:
            return (yield from cold(f"the islands changed and the old mesh cannot take them ({exc})"))
    isobath = Isobath(domain) if params.mesher.move_coast else None
    # the triangles made to fill or cut in islands are new: coarsened as changed ones
    changed = (change(previous.mesher_metric.tensor_at(pts), mesher_metric.tensor_at(pts)) > CHANGED) | touched
    passes = yield from iter_landed(
        iter_adapt(pts, tri, edges, tags, changed, mesher_metric, params.mesher, cancel, t0, predicted,
                    isobath),
        domain, params, finished_mesh)
    mesh = finished_mesh(domain, passes.points, passes.triangles, passes.edges, passes.tags)
    seconds = {"total": time.perf_counter() - t0}
    warm = {"from": {"D_star": previous.params.metric.D_star, "h_star": previous.params.metric.h_star,
                     "s": previous.params.metric.s, "h_min": previous.params.metric.h_min,
                     "h_max": previous.params.metric.h_max},
            "islands_dropped": islands[0], "islands_added": islands[1],
            "vertices_changed": int(changed.sum()), "vertices": int(len(changed))}
    meshed = MeshResult(mesh, previous.meshed.boundary, passes.passes, seconds, passes.coast_fit, warm=warm)
    finish = iter_finish(prepared, params, domain, metric, mesher_metric, meshed, predicted, regions, t0)
    while True:  # the optimised mesh is final: show it before the gauges are measured
        try:
            prog = next(finish)
        except StopIteration as stop:
            return stop.value
        if prog.stage == "quality" and "mesh" in (prog.data or {}):  # not its heartbeats
            yield Progress("warm", prog.step, prog.total, prog.vertices, prog.elements, prog.seconds,
                           "the finished mesh; measuring its gauges",
                           data={"mesh": prog.data["mesh"], "pass": len(passes.passes), "final": True,
                                 "params": params})
        yield prog
