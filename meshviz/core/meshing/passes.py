"""The MMG2D pass loop, the same for one sea, every tile and a warm remesh: generators of Progress.

1. A seeding pass (:func:`iter_seed`): isotropic, a full pass, so that pass 1 samples the
   metric inside the sea and not only on its boundary.
2. The loop (:func:`iter_passes`): evaluate the metric **from the bathymetry** at the current
   vertices, remesh with MMG2D. Pass 1 is cheap (:data:`~meshviz.core.meshing.mmg.CHEAP`: splits and
   collapses bring the vertex count to the metric; full in tiles); the passes after it are full
   (swaps and vertex moves too), until the vertex count changes by less than ``tolerance``
   between two full passes or ``max_passes`` is reached.
3. A full pass on a big mesh is **split**: the elements are cut in :data:`SPLIT_PARTS` parts of
   equal count, remeshed at once in killable children with the edges they share frozen, and
   merged by those edges' nodes (:mod:`meshviz.core.meshing.submesh`). The cut runs along x on even
   passes and along y on odd ones, so the edges frozen in one pass are free in the next (as
   ParMmg migrates its interfaces). The number of parts depends on the mesh size only, never
   on the machine, so a mesh is the same on any number of cores.

Measured on coarse (gauges against the paper's metric, after the optimiser): the former loop
(an isotropic full seed and three full passes, the last changing the count by 0.2 %) gave
β 0.8566, γ 0.8551; a cheap seed, a cheap pass and two full passes β 0.8558, γ 0.8556 for two
thirds of the MMG2D time; the same with the full passes split in two β 0.8538, γ 0.8556; with
a full seed β 0.8541, γ 0.8544 for 20 % less CPU. A cheap seed is not used: on fine its splits
without swaps ran away from the fine coast's short edges (the one-sea fine seed made 11.5 M
elements in 188 s, for a 285 k target; a fine tile's cheap seed made its passes 2–3× slower).

Every MMG2D call runs in a killable child process (:mod:`meshviz.core.executor`), so cancel and
Ctrl-C take effect during a pass, and heartbeat Progress is yielded while it runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Generator

import numpy as np

from ..errors import BudgetError, Cancelled
from ..mesh import INTERFACE
from ..metric.paper import Metric
from ..params import MesherParams
from ..progress import Progress, drain
from .coastfit import close_coast, snap_coast
from .coastpins import CoastPins
from .coastrepair import repair_coast
from .isobath import Isobath, violations
from .mmg import CHEAP, FULL_COST, mmg_pass, mmg_rate

#: Density of the seeding pass relative to the predicted final density: 1/16 and 1/4 gave the
#: same mesh size and gauges on coarse; 1/16 is 4× cheaper on fine.
SEED_FRACTION = 1.0 / 16.0

#: A full pass on at least this many elements is split (see the module docstring): below it the
#: parts' fork and merge cost more than the second core saves.
SPLIT_ABOVE = 20_000
#: Parts of a split pass. Two, whatever the machine (a mesh must not depend on the cores it was
#: made on); a machine with one core runs them one after the other.
SPLIT_PARTS = 2
#: The tag a split pass gives the mesh's own INTERFACE edges while its parts are remeshed.
_HELD = 9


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


def _default_run():
    from ..executor import call

    return call


def _ticks(gen, stage, step, total, n_v, n_e, t0, eta, what):
    """Drive a generator of executor Ticks to its value, turning the ticks into heartbeats."""
    while True:
        try:
            tick = next(gen)
        except StopIteration as stop:
            return stop.value
        left = f", about {max(eta - tick.seconds, 0.0):.0f} s left" if eta else ""
        yield Progress(stage, step, total, n_v, n_e, time.perf_counter() - t0,
                       f"{what}: {tick.seconds:.0f} s{left}", data={"heartbeat": tick.seconds, "eta": eta})


def _timed(run, fn, args, cancel, stage, step, total, n_v, n_e, t0, eta, what):
    """Run one MMG2D call through ``run`` (killable), turning its ticks into heartbeat Progress."""
    return (yield from _ticks(run(fn, args, cancel), stage, step, total, n_v, n_e, t0, eta, what))


def iter_seed(points, triangles, edges, tags, h0: float, cancel=None, run=None, t0=None, total=0):
    """Seeding pass: an isotropic MMG2D pass at size ``h0`` (projected m), boundary required,
    full (the module docstring says why not :data:`~meshviz.core.meshing.mmg.CHEAP`).

    It puts interior vertices where the metric can be sampled; without it pass 1 sees the metric
    only at the boundary and over-refines the interior (measured on coarse: 88 k vertices and
    3 s for a 29 k-vertex result, then 2 more passes). Yields heartbeats, returns
    (points, triangles, edges, tags).
    """
    run = run or _default_run()
    t0 = time.perf_counter() if t0 is None else t0
    iso = np.zeros((len(points), 3))
    iso[:, 0] = iso[:, 2] = 1.0 / h0**2
    return (yield from _timed(run, mmg_pass, (points, triangles, edges, tags, iso, None, None, None, None),
                              cancel, "seed", 0, total, len(points), len(triangles), t0, 0.0, "seeding pass"))


def free_coast_pass(pts, tri, edges, tags, tensor, p: MesherParams, hausd: float,
                    isobath: Isobath, pins: CoastPins, k: int, elapsed, attempts: int = 3,
                    run=None, cancel=None, t0=0.0, eta=0.0, options=None):
    """One MMG2D pass with the coast free, put back on the isobath and within the bound
    (:mod:`meshviz.core.meshing.coastfit`). Where the pass cut off a feature that local splits cannot
    restore, it is run again from the same input with the coast there pinned. A generator (it
    yields a Progress line per retry, ``elapsed()`` seconds) returning (points, triangles,
    edges, tags)."""
    for attempt in range(1, attempts + 1):
        out = yield from _timed(run or _default_run(), mmg_pass,
                                (pts, tri, edges, tags, tensor, p.hgrad, hausd, pins.required(pts, edges, tags),
                                 options),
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


def _one_pass(pts, tri, edges, tags, tensor, p: MesherParams, k: int, options, coast):
    """A pass in this process (a part of a split pass, in its child): with the coast free when
    ``coast`` = (hausd, isobath, pins), else every boundary edge required."""
    from ..executor import run_inline

    if coast is None:
        return mmg_pass(pts, tri, edges, tags, tensor, p.hgrad, None, None, options)
    hausd, isobath, pins = coast
    return drain(free_coast_pass(pts, tri, edges, tags, tensor, p, hausd, isobath, pins, k,
                                 lambda: 0.0, run=run_inline, options=options))


def split_labels(points: np.ndarray, triangles: np.ndarray, axis: int, parts: int) -> np.ndarray:
    """(m,) part of each element: quantiles of its centroid's coordinate ``axis`` (0 x, 1 y),
    equal counts (ties broken by element order, so the labels are reproducible)."""
    c = points[triangles].mean(axis=1)[:, axis]
    order = np.argsort(c, kind="stable")
    labels = np.empty(len(c), np.int64)
    labels[order] = np.arange(len(c)) * parts // len(c)
    return labels


def iter_split_pass(pts, tri, edges, tags, tensor, p: MesherParams, k: int, options, coast,
                    parts: int, axis: int, cancel=None, t0: float = 0.0, eta: float = 0.0):
    """One pass split in ``parts`` parts remeshed at once (module docstring, 3.); yields
    heartbeats, returns the merged (points, triangles, edges, tags)."""
    from ..executor import fork_map
    from .submesh import edge_keys, merge, sub_mesh

    labels = split_labels(pts, tri, axis, parts)
    # The mesh's own INTERFACE edges (the boundary of a tile or of a warm remesh's region) must
    # stay boundary edges after the merge, which drops the parts' cuts by their tag: carry them
    # under another tag through the parts.
    tags = np.where(tags == INTERFACE, _HELD, tags).astype(np.int8)
    bkeys = dict(zip(edge_keys(edges, len(pts)).tolist(), tags.tolist()))
    args, fixed = [], []
    for g in range(parts):
        lp, lt, le, ltag, ids = sub_mesh(pts, tri, bkeys, np.flatnonzero(labels == g))
        args.append((lp, lt, le, ltag, tensor[ids], p, k, options, coast))
        # the cuts' nodes and the held edges' (a part may touch another only at such a node)
        fixed.append(ids[np.unique(le[np.isin(ltag, (INTERFACE, _HELD))])])
    outs = yield from _ticks(fork_map(_one_pass, args, cancel), "remesh", k, p.max_passes, len(pts),
                             len(tri), t0, eta, f"pass {k} ({parts} parts)")
    results = [{"points": o[0], "triangles": o[1], "edges": o[2], "tags": o[3]} for o in outs]
    out_pts, out_tri, _, _, out_edges, out_tags = merge(pts, np.empty((0, 3), np.int64), results, fixed,
                                                        match=(INTERFACE, _HELD))
    return out_pts, out_tri, out_edges, np.where(out_tags == _HELD, INTERFACE, out_tags).astype(np.int8)


def iter_passes(points, triangles, edges, tags, metric: Metric, params: MesherParams,
                cancel: Callable[[], bool] | None = None, run=None, t0: float | None = None,
                predicted: float | None = None, isobath: Isobath | None = None,
                cheap_first: bool = True, stage: str = "remesh", split: bool = True,
                ) -> Generator[Progress, None, PassResult]:
    """The pass loop (module docstring, 2. and 3.), the same for one sea and for every tile.

    With ``params.move_coast`` (and an ``isobath``) COAST edges are free within the Hausdorff
    bound and put back on the isobath after each pass (:mod:`meshviz.core.meshing.coastfit`); every
    other edge (OPEN, INTERFACE) stays required.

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
    cheap_first : bool
        Whether pass 1 is cheap (splits and collapses only). A mesh already adapted to a nearby
        metric (a warm remesh) may start with full passes.
    stage : str
        The Progress stage of the passes ("remesh"; "warm" for a warm remesh).
    split : bool
        Whether full passes on big meshes are split (module docstring, 3.). Tiles never are: they
        are the parallel unit themselves, and a tile must come out the same whether it runs on a
        Dask worker or in the serial executor.
    """
    from ..executor import run_inline

    run = run or _default_run()
    p = params
    t0 = time.perf_counter() if t0 is None else t0
    pts, tri = points, triangles
    passes = []
    prev_full = None
    # an ETA for a full pass; a cheap one costs FULL_COST times less
    eta = (predicted / mmg_rate(predicted)) if predicted else 0.0
    move = p.move_coast and isobath is not None
    pins = CoastPins()
    if move:
        pins.pin_necks(pts, edges, tags)
    # MMG2D's Hausdorff parameter is one absolute distance: a quarter of the smallest size.
    hausd = p.hausdorff * metric.size_bounds[0] * float(np.median(metric.grid.scale))
    coast = (hausd, isobath, pins) if move else None
    for k in range(1, p.max_passes + 1):
        if cancel is not None and cancel():
            raise Cancelled("meshing cancelled")
        full = not (cheap_first and k == 1 and p.max_passes > 1)
        options = None if full else CHEAP
        pass_eta = eta if full else eta / FULL_COST
        ts = time.perf_counter()
        tensor = metric.tensor_at(pts)
        te = time.perf_counter()
        parts = SPLIT_PARTS if split and full and run is not run_inline and len(tri) >= SPLIT_ABOVE else 1
        if parts > 1:
            pts, tri, edges, tags = yield from iter_split_pass(
                pts, tri, edges, tags, tensor, p, k, options, coast, parts, k % 2, cancel, t0, pass_eta)
        elif move:
            pts, tri, edges, tags = yield from free_coast_pass(
                pts, tri, edges, tags, tensor, p, hausd, isobath, pins, k,
                lambda: time.perf_counter() - t0, run=run, cancel=cancel, t0=t0, eta=pass_eta,
                options=options)
        else:
            pts, tri, edges, tags = yield from _timed(
                run, mmg_pass, (pts, tri, edges, tags, tensor, p.hgrad, None, None, options), cancel,
                "remesh", k, p.max_passes, len(pts), len(tri), t0, pass_eta, f"pass {k}")
        tm = time.perf_counter()
        # the next full pass on this adapted mesh costs about what this one did (a full one)
        eta = (tm - te) * (1.0 if full else FULL_COST)
        if len(tri) > p.max_elements:
            raise BudgetError(f"pass {k} produced {len(tri):,} elements, over the budget of {p.max_elements:,}")
        passes.append({"pass": k, "vertices": len(pts), "elements": len(tri), "full": full, "parts": parts,
                       "metric_seconds": te - ts, "mmg_seconds": tm - te})
        change = abs(len(pts) - prev_full) / prev_full if prev_full else None
        what = f"pass {k}" + ("" if full else " (splits and collapses)")
        yield Progress(stage, k, p.max_passes, len(pts), len(tri), time.perf_counter() - t0,
                       f"{what}: {len(pts)} vertices, {len(tri)} elements"
                       + (f" ({100 * change:.1f} % change)" if change is not None else ""),
                       data={"arrays": (pts, tri, edges, tags), "pass": k, "full": full})
        if change is not None and change < p.tolerance:
            break
        if full:
            prev_full = len(pts)
    coast_fit = None
    if move:
        # Back within the bound by local splits. No MMG2D pass follows: with the coast required
        # it re-meshes the coastal band worse than the free passes left it (measured on coarse:
        # β 0.848 → 0.842, elements with β < 0.5 1 316 → 1 706).
        pts, tri, edges, tags, coast_fit = close_coast(pts, tri, edges, tags, isobath, p.hausdorff)
        # coast vertices closer than the metric allows, merged within the bound (issue 25)
        pts, tri, edges, tags, merged = repair_coast(pts, tri, edges, tags, isobath, metric, p.hausdorff)
        coast_fit = {**coast_fit, **merged, "vertices": len(pts), "elements": len(tri)}
    return PassResult(pts, tri, edges, tags, passes, coast_fit)
