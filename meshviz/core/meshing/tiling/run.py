"""The tiled run: round 1 (frozen cuts), rounds 2 and 3 (migration), merged in tile order."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Generator

import numpy as np

from ...mesh import INTERFACE, MeshArrays
from ...metric.paper import Metric
from ...params import MesherParams
from ...progress import Eta, Heartbeat, Progress, TileDone
from ..boundary import Boundary
from ..mmg import mmg_rate
from ..partition import split_elements
from ..passes import Runner, seed_size
from ..submesh import components, edge_keys, layers_from, merge, sub_mesh
from .plan import TilingParams
from .tiles import Layout, layout
from .work import _sub_metric, mesh_tile, remesh_region

if TYPE_CHECKING:
    from ..mesher import MeshResult


@dataclass(frozen=True, eq=False)
class TileRun:
    """How a tiled run is made: the ``tiling`` parameters, the tile count ``k`` the pipeline
    chose, and the executor (None: one started for the run from ``tiling`` and closed after)."""

    tiling: TilingParams
    k: int
    executor: object = None


@dataclass(frozen=True, eq=False)
class TiledResult:
    """The merged mesh's arrays and the records of every tile."""

    mesh: MeshArrays
    passes: list
    tiles: list
    seconds: dict
    cut_segments: np.ndarray  # (c, 2, 2) round-1 cut edges, projected metres
    summary: dict = field(default_factory=dict)


def iter_tiled(bnd: Boundary, metric: Metric, params: MesherParams, run: TileRun, runner: Runner | None = None,
               isobath=None) -> Generator[Progress, None, TiledResult]:
    """Mesh the sea inside the discretised boundary ``bnd`` in ``run.k`` tiles (three rounds,
    see the package docstring); ``runner`` gives the cancel and the clock, ``isobath`` the
    moving coast. Yields Progress (a :class:`TileDone` for each finished tile), returns
    :class:`TiledResult`."""
    from ...executor import make_executor

    runner = runner or Runner()
    k, tp = run.k, run.tiling
    seconds = {}
    ts = time.perf_counter()
    own = run.executor is None
    if own:  # start the cluster (worker processes import numpy, mmgpy: seconds) while we partition
        import concurrent.futures

        pool = concurrent.futures.ThreadPoolExecutor(1)
        starting = pool.submit(make_executor, tp.workers, tp.scheduler)
        pool.shutdown(wait=False)
    try:
        lay = layout(bnd, metric, k)
        seconds["partition"] = time.perf_counter() - ts
        yield Progress("partition", 0, k, len(lay.points), 0, runner.elapsed(),
                       f"{k} tiles, {len(lay.interface_edges)} cut edges "
                       f"(work {lay.predicted.min():,.0f}–{lay.predicted.max():,.0f} predicted elements)")
        tasks, fixed = round1_tasks(lay, metric, params, seed_size(metric), isobath)
        ex = starting.result() if own else run.executor
        results, records = yield from _round(ex, mesh_tile, tasks, 1, runner)
        merged = merge(lay.points, np.empty((0, 3), np.int64), results, fixed, shared_only_on_cuts=True)
        pts, tri, remap, _, bed, btg = merged
        outer = lay.tags != INTERFACE
        # round-1 cut vertices off the coast: every one must be interior to a later region
        todo = remap[np.setdiff1d(np.unique(lay.interface_edges), np.unique(lay.edges[outer]))]
        state = _Migration(MeshArrays(pts, tri, bed, btg), todo, layers_from(tri, len(pts), todo, tp.band_layers),
                           [(1, r["passes"]) for r in results], records)
        for rnd in (2, 3):
            if not state.band.any():
                break
            state = yield from _migrate(state, rnd, ex, metric, params, runner, k)
        seconds["rounds"] = time.perf_counter() - ts - seconds["partition"]
    finally:
        if own:
            try:
                starting.result().close()
            except Exception:  # noqa: BLE001 — it never started: its error was raised above
                pass
    records = state.records
    rounds = sorted({r["round"] for r in records})
    summary = {"tiles": {str(r): sum(1 for x in records if x["round"] == r) for r in rounds},
               "cut_edges": int(len(lay.interface_edges)), "cut_ends_snapped": lay.snapped,
               "coast_edges_split": lay.split, "cut_vertices_never_free": int(len(state.todo)),
               "predicted_per_tile": [float(lay.predicted.min()), float(lay.predicted.max())]}
    return TiledResult(state.mesh, _pass_totals(state.passes), records, seconds,
                       lay.points[lay.interface_edges], summary)


@dataclass(frozen=True, eq=False)
class _Migration:
    """Between the rounds of a tiled run: the merged ``mesh`` (its edges the global boundary),
    the round-1 cut vertices never free yet (``todo``), the (m,) elements of the next round's
    band, the passes (round, records) and the tile records so far."""

    mesh: MeshArrays
    todo: np.ndarray
    band: np.ndarray
    passes: list
    records: list


def _migrate(state: _Migration, rnd: int, ex, metric: Metric, params: MesherParams, runner: Runner, k: int):
    """Migration round ``rnd`` (2: the bands split into pieces of equal element count; 3: small
    discs around the cut vertices round 2 kept): one pass each, the sub-meshes already adapted,
    the coast where round 1 fitted it. Returns the next :class:`_Migration`."""
    mig = dataclasses.replace(params, max_passes=1, move_coast=False)
    m = state.mesh
    pts, tri = m.points, m.triangles
    elements = np.flatnonzero(state.band)
    if rnd == 2:
        labels = split_elements(pts, tri, elements, max(1, min(k, math.ceil(len(elements) / 20_000))))
    else:
        labels = components(tri, elements)
    bkeys = dict(zip(edge_keys(m.edges, len(pts)).tolist(), m.tags.tolist()))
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
    results, recs = yield from _round(ex, remesh_region, tasks, rnd, runner)
    still = state.todo[~freed[state.todo]]
    keep = np.ones(len(tri), bool)
    keep[elements] = False
    pts, tri, remap, _, _, _ = merge(pts, tri[keep], results, fixed)
    todo = remap[still]
    # the global boundary edges are required in every region: unchanged but renumbered
    merged = MeshArrays(pts, tri, remap[m.edges], m.tags)
    return _Migration(merged, todo, layers_from(tri, len(pts), todo, 2),
                      state.passes + [(rnd, r["passes"]) for r in results], state.records + recs)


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


#: Full-pass equivalents a tile costs (a cheap seed and a cheap pass 1 / ``mmg.FULL_COST`` of a
#: full pass each, two full passes), for the ETA before the first tile has finished.
TILE_PASSES = 2.3


def _round(ex, fn, tasks, rnd: int, runner: Runner):
    """Run one round's tasks; yields Progress (heartbeats and a :class:`TileDone` per finished
    tile); returns (results in task order, records)."""
    from ...executor import Tick

    total = len(tasks)
    results = [None] * total
    records = []
    done = 0
    elements = 0
    work = [float(t[0].get("predicted", len(t[0].get("triangles", ())))) for t in tasks]
    # a task's cost: its predicted elements over MMG2D's rate, for the passes a tile runs
    cost = [TILE_PASSES * w / mmg_rate(w) for w in work]
    eta = Eta(cost, sum(cost) / max(getattr(ex, "workers", 1), 1))
    for item in ex.run(fn, tasks, runner.cancel):
        if isinstance(item, Tick):
            left = eta.left()
            yield Heartbeat("tile", done, total, 0, elements, runner.elapsed(),
                            f"round {rnd}: {done}/{total} tiles, {elements:,} elements, about {left:.0f} s left",
                            running=item.seconds, left=left, round=rnd)
            continue
        i, res = item
        results[i] = res
        done += 1
        elements += len(res["triangles"])
        eta.finished(cost[i])
        left = eta.left()
        records.append({"round": rnd, "tile": i, "predicted": work[i], "elements": int(len(res["triangles"])),
                        "seconds": float(res["seconds"]), "cpu_seconds": float(res.get("cpu_seconds", 0.0)),
                        "passes": [round(p["mmg_seconds"], 3) for p in res["passes"]]})
        yield TileDone("tile", done, total, len(res["points"]), elements, runner.elapsed(),
                       f"round {rnd}: {done}/{total} tiles, {elements:,} elements, about {left:.0f} s left",
                       points=res["points"], triangles=res["triangles"], round=rnd, tile=i, left=left)
    records.sort(key=lambda r: r["tile"])
    return results, records


def iter_tiled_mesh(domain, metric: Metric, params: MesherParams, tp: TilingParams, k: int,
                    cancel: Callable[[], bool] | None = None) -> Generator[Progress, None, "MeshResult"]:
    """Mesh ``domain`` in ``k`` tiles: the boundary discretised as for one sea, then the three
    rounds of :func:`iter_tiled`; yields Progress, returns a
    :class:`~meshviz.core.meshing.mesher.MeshResult` like :func:`~meshviz.core.meshing.mesher.iter_mesh`."""
    from ..boundary import discretise
    from ..isobath import Isobath
    from ..mesher import MeshResult, finished_mesh

    runner = Runner(cancel=cancel)
    bnd = discretise(domain, metric, params.hausdorff)
    timings = {"boundary": runner.elapsed()}
    yield Progress("boundary", 0, params.max_passes, len(bnd.points), 0, runner.elapsed(),
                   f"boundary: {len(bnd.edges)} edges")
    isobath = Isobath(domain) if params.move_coast else None
    out = yield from iter_tiled(bnd, metric, params, TileRun(tp, k), runner, isobath)
    mesh = finished_mesh(domain, out.mesh)
    timings.update(out.seconds)
    timings["total"] = runner.elapsed()
    # the passes of round 1 and one per migration round: more than max_passes can be
    yield Progress("done", len(out.passes), max(len(out.passes), params.max_passes), mesh.n_vertices,
                   mesh.n_elements, timings["total"], f"mesh: {mesh.n_vertices} vertices, {mesh.n_elements} elements")
    return MeshResult(mesh, bnd, out.passes, timings, None, out.tiles, out.cut_segments, out.summary)
