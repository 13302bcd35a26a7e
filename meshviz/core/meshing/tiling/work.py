"""What a worker runs: a round-1 tile from its faces, or a migration region from its sub-mesh.

Module-level functions (they pickle), each given the smallest self-contained input (the tile's
boundary or sub-mesh and the bathymetry sub-grid it needs) and returning plain arrays.
"""

from __future__ import annotations

import time

import numpy as np

from ...mesh import MeshArrays
from ...metric.paper import Metric
from ...progress import drain
from ..boundary import Boundary
from ..mmg import initial_triangulation
from ..passes import Runner, iter_passes, iter_seed


def _cpu() -> float:
    """CPU seconds of this process and its reaped children (the MMG2D passes), user + system."""
    import resource

    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def _runner(cancel_name):
    """Passes inside a task: in a killable child with a Dask cancel event; inline when the
    task itself already runs in a child (serial executor)."""
    from ...executor import call, cancel_from_event, run_inline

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
    # Full passes from the start: a cheap pass 1 does not count towards the settling of the
    # vertex count, so a tile would need a full pass more (docs/performance.md, "The pass loop").
    runner = Runner(run, cancel, split=False)
    seeded = drain(iter_seed(MeshArrays(pts, tri, task["edges"], task["tags"]), task["h0"], runner))
    res = drain(iter_passes(seeded, task["metric"], p, runner, task.get("isobath"), task["predicted"],
                            cheap_first=False))
    return _result(res, t0, c0)


def remesh_region(task: dict, cancel_name: str | None = None) -> dict:
    """Round-2/3 task: the pass loop on a sub-mesh (``points``, ``triangles``, ``edges``,
    ``tags``, ``metric``, ``params``); its boundary edges stay required."""

    t0, c0 = time.perf_counter(), _cpu()
    run, cancel = _runner(cancel_name)
    mesh = MeshArrays(task["points"], task["triangles"], task["edges"], task["tags"])
    res = drain(iter_passes(mesh, task["metric"], task["params"], Runner(run, cancel, split=False)))
    return _result(res, t0, c0)


def _result(res, t0: float, c0: float) -> dict:
    """A task's plain result: the arrays of its :class:`~meshviz.core.meshing.passes.PassResult`,
    its passes, wall and CPU seconds since ``t0`` / ``c0``."""
    m = res.mesh
    return {"points": m.points, "triangles": m.triangles, "edges": m.edges, "tags": m.tags,
            "passes": res.passes, "seconds": time.perf_counter() - t0, "cpu_seconds": _cpu() - c0}


def _sub_metric(metric: Metric, xy: np.ndarray) -> Metric:
    """The metric on the sub-grid covering ``xy`` (the whole metric if it cannot be restricted)."""
    restricted = getattr(metric, "restricted", None)
    if restricted is None:
        return metric
    return restricted((float(xy[:, 0].min()), float(xy[:, 0].max()),
                       float(xy[:, 1].min()), float(xy[:, 1].max())))
