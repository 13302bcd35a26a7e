"""Remeshing after a parameter change (the explorer's sliders): the warm remesh of a finished run.

:func:`iter_warm` adapts the mesh of a finished :class:`~meshviz.core.pipeline.RunResult` to new
design parameters with the pieces of :mod:`meshviz.core.meshing.warm` (why and when a warm
remesh applies, and how the mesh is adapted, is documented there), and ends as a cold run does
(:func:`meshviz.core.pipeline.iter_finish`): the gauges are against the paper's metric of the
new parameters.
"""

from __future__ import annotations

import dataclasses
from typing import Callable, Generator, Sequence

import numpy as np

from .errors import MeshingError
from .gauges.anisotropy import REGIONS, Region
from .mesh import MeshArrays
from .meshing.isobath import Isobath
from .meshing.mesher import MeshResult, finished_mesh
from .meshing.passes import Runner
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
        result = yield from iter_run(prepared, params, cancel, regions, tiling)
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
