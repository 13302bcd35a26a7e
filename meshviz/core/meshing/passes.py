"""The MMG2D pass loop, the same for one sea, every tile and a warm remesh: generators of Progress.

1. A seeding pass (:func:`iter_seed`): isotropic, a full pass, so that pass 1 samples the
   metric inside the sea and not only on its boundary.
2. The loop (:func:`iter_passes`): evaluate the metric **from the bathymetry** at the current
   vertices, remesh with MMG2D. Pass 1 is cheap (:data:`~meshviz.core.meshing.mmg.CHEAP`: splits
   and collapses bring the vertex count to the metric; full in tiles); the passes after it are
   full (swaps and vertex moves too), until the vertex count changes by less than ``tolerance``
   between two full passes or ``max_passes`` is reached.
3. A full pass on a big mesh is **split**: the elements are cut in :data:`SPLIT_PARTS` parts of
   equal count, remeshed at once in killable children with the edges they share frozen, and
   merged by those edges' nodes (:mod:`meshviz.core.meshing.submesh`). The cut runs along x on
   even passes and along y on odd ones, so the edges frozen in one pass are free in the next (as
   ParMmg migrates its interfaces). The number of parts depends on the mesh size only, never
   on the machine, so a mesh is the same on any number of cores.

Why this loop and not another (a cheap seed, more full passes, no split) is measured in
docs/performance.md ("The pass loop"). Every MMG2D call runs in a killable child process
(:mod:`meshviz.core.executor`), so cancel and Ctrl-C take effect during a pass, and heartbeats
are yielded while it runs.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Generator

import numpy as np

from ..errors import BudgetError, Cancelled
from ..mesh import INTERFACE, MeshArrays
from ..metric.paper import Metric
from ..params import MesherParams
from ..progress import Heartbeat, PassLanded, Progress, drain, relay
from .coastfit import close_coast, snap_coast
from .coastpins import CoastPins
from .coastrepair import repair_coast
from .isobath import Isobath, violations
from .mmg import CHEAP, FULL_COST, handed, mmg_pass, mmg_rate

#: Density of the seeding pass relative to the predicted final density (the cheapest that
#: changes neither the mesh size nor the gauges: docs/performance.md, "The pass loop").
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

    mesh: MeshArrays
    passes: list[dict]
    coast_fit: dict | None = None


def _call():
    from ..executor import call

    return call


@dataclass(frozen=True, eq=False)
class Runner:
    """Where and how the MMG2D calls of a pass loop run.

    Attributes
    ----------
    run : callable or None
        How a pass is run: :func:`meshviz.core.executor.call` (a killable child; the default) or
        :func:`~meshviz.core.executor.run_inline` (for code already inside a child).
    cancel : callable or None
        Polled between passes and, through ``run``, during each pass.
    t0 : float or None
        The clock's start (``time.perf_counter()``) of the Progress seconds; now by default.
    stage : str
        The Progress stage of the passes ("remesh"; "warm" for a warm remesh).
    split : bool
        Whether full passes on big meshes are split (module docstring, 3.). Tiles never are: they
        are the parallel unit themselves, and a tile must come out the same whether it runs on a
        Dask worker or in the serial executor.
    """

    run: Callable | None = None
    cancel: Callable[[], bool] | None = None
    t0: float = field(default_factory=time.perf_counter)
    stage: str = "remesh"
    split: bool = True

    @property
    def call(self) -> Callable:
        return self.run or _call()

    @property
    def inline(self) -> bool:
        from ..executor import run_inline

        return self.run is run_inline

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def check(self) -> None:
        """Raise :class:`Cancelled` when cancel was asked."""
        if self.cancel is not None and self.cancel():
            raise Cancelled("meshing cancelled")


@dataclass(frozen=True, eq=False)
class CoastFit:
    """The moving coast of a pass loop: MMG2D's Hausdorff distance ``hausd`` (projected m), the
    ``isobath`` the coast is put back on, and the coast edges pinned (:class:`CoastPins`)."""

    hausd: float
    isobath: Isobath
    pins: CoastPins


@dataclass(frozen=True, eq=False)
class PassContext:
    """What every pass of one loop shares: the mesher's parameters, the runner, the moving
    coast (None: every boundary edge required)."""

    params: MesherParams
    runner: Runner
    coast: CoastFit | None = None


@dataclass(frozen=True)
class PassStep:
    """One pass of a loop: its number ``k`` (1-based; 0 for a seeding or coarsening pass),
    MMG2D ``options`` (None: a full pass), the seconds it is expected to take (``eta``, 0 if
    unknown) and its name in progress lines."""

    k: int
    options: dict | None = None
    eta: float = 0.0
    what: str = ""


def seed_size(metric: Metric) -> float:
    """h0 of the seeding pass, projected metres: an isotropic size at SEED_FRACTION of the
    predicted density over the whole sea, capped at h_max."""
    g = metric.grid
    predicted = metric.density(g.depth > 0)
    area = float(np.sum(g.depth > 0) * g.dx * g.dy)
    h0 = np.sqrt((4.0 / np.sqrt(3.0)) * area / max(predicted * SEED_FRACTION, 1.0))
    return float(min(h0, metric.size_bounds[1] * float(np.median(g.scale))))


def iter_timed(gen, runner: Runner, step: PassStep, mesh: MeshArrays, total: int = 0):
    """Drive an executor generator (:class:`~meshviz.core.executor.Tick` items) to its value,
    turning its ticks into :class:`Heartbeat` events about ``mesh`` (the pass's input)."""

    def beat(tick):
        left = max(step.eta - tick.seconds, 0.0) if step.eta else None
        note = f", about {left:.0f} s left" if left is not None else ""
        return Heartbeat(runner.stage, step.k, total, mesh.n_vertices, mesh.n_elements, runner.elapsed(),
                         f"{step.what}: {tick.seconds:.0f} s{note}", running=tick.seconds, left=left)

    return (yield from relay(gen, beat))


def iter_mmg(mesh: MeshArrays, tensor: np.ndarray, ctx: PassContext, step: PassStep, hausd=None,
             required=None) -> Generator[Progress, None, MeshArrays]:
    """One MMG2D pass of ``mesh`` through the context's runner (killable); yields heartbeats,
    returns the remeshed arrays."""
    args = (mesh, tensor, ctx.params.hgrad, hausd, required, step.options)
    gen = ctx.runner.call(mmg_pass, args, ctx.runner.cancel)
    return (yield from iter_timed(gen, ctx.runner, step, mesh, ctx.params.max_passes))


def iter_seed(mesh: MeshArrays, h0: float, runner: Runner | None = None,
              total: int = 0) -> Generator[Progress, None, MeshArrays]:
    """Seeding pass: an isotropic MMG2D pass at size ``h0`` (projected m), boundary required,
    full (docs/performance.md says why not :data:`~meshviz.core.meshing.mmg.CHEAP`).

    It puts interior vertices where the metric can be sampled; without it pass 1 sees the metric
    only at the boundary and over-refines the interior. Yields heartbeats, returns the arrays.
    """
    runner = runner or Runner()
    iso = np.zeros((mesh.n_vertices, 3))
    iso[:, 0] = iso[:, 2] = 1.0 / h0**2
    gen = runner.call(mmg_pass, (mesh, iso), runner.cancel)
    seed = Runner(runner.run, runner.cancel, runner.t0, "seed", runner.split)
    return (yield from iter_timed(gen, seed, PassStep(0, what="seeding pass"), mesh, total))


def iter_free_coast_pass(mesh: MeshArrays, tensor: np.ndarray, ctx: PassContext, step: PassStep,
                         attempts: int = 3) -> Generator[Progress, None, MeshArrays]:
    """One MMG2D pass with the coast free, put back on the isobath and within the bound
    (:mod:`meshviz.core.meshing.coastfit`). Where the pass cut off a feature that local splits
    cannot restore, it is run again from the same input with the coast there pinned (a Progress
    line per retry). Returns the arrays."""
    p, coast = ctx.params, ctx.coast
    for attempt in range(1, attempts + 1):
        out = yield from iter_mmg(mesh, tensor, ctx, step, coast.hausd,
                                  coast.pins.required(mesh.points, mesh.edges, mesh.tags))
        moved, _ = snap_coast(out.points, out.triangles, out.edges, out.tags, coast.isobath)
        out = MeshArrays(*close_coast(moved, out.triangles, out.edges, out.tags, coast.isobath,
                                      p.hausdorff)[:4])
        bad = violations(out.points, out.edges, out.tags, coast.isobath, p.hausdorff)
        if not len(bad) or attempt == attempts:
            return out
        coast.pins.pin_near(mesh.points, mesh.edges, mesh.tags, bad)
        yield Progress(ctx.runner.stage, step.k, p.max_passes, out.n_vertices, out.n_elements,
                       ctx.runner.elapsed(), f"pass {step.k}: the coast lost a feature at {len(bad)} "
                       f"edge(s); again with {len(coast.pins)} coast edges pinned")
    return out


def iter_one_pass(mesh: MeshArrays, tensor: np.ndarray, ctx: PassContext,
                  step: PassStep) -> Generator[Progress, None, MeshArrays]:
    """One pass, its coast free when the context has a moving coast, else every boundary edge
    required; yields heartbeats, returns the arrays."""
    if ctx.coast is not None:
        return (yield from iter_free_coast_pass(mesh, tensor, ctx, step))
    return (yield from iter_mmg(mesh, tensor, ctx, step))


def _part_pass(mesh: MeshArrays, tensor: np.ndarray, ctx: PassContext, step: PassStep) -> MeshArrays:
    """A part of a split pass, in its child: the pass in this process."""
    from ..executor import run_inline

    runner = Runner(run_inline, None, 0.0, ctx.runner.stage, False)
    return drain(iter_one_pass(mesh, tensor, PassContext(ctx.params, runner, ctx.coast), step))


def split_labels(points: np.ndarray, triangles: np.ndarray, axis: int, parts: int) -> np.ndarray:
    """(m,) part of each element: quantiles of its centroid's coordinate ``axis`` (0 x, 1 y),
    equal counts (ties broken by element order, so the labels are reproducible)."""
    c = points[triangles].mean(axis=1)[:, axis]
    order = np.argsort(c, kind="stable")
    labels = np.empty(len(c), np.int64)
    labels[order] = np.arange(len(c)) * parts // len(c)
    return labels


def iter_split_pass(mesh: MeshArrays, tensor: np.ndarray, ctx: PassContext, step: PassStep,
                    parts: int = SPLIT_PARTS) -> Generator[Progress, None, MeshArrays]:
    """One pass split in ``parts`` parts remeshed at once (module docstring, 3.), cut along x on
    even passes and y on odd ones; yields heartbeats, returns the merged arrays."""
    from ..executor import fork_map
    from .submesh import edge_keys, merge, sub_mesh

    pts, tri = mesh.points, mesh.triangles
    labels = split_labels(pts, tri, step.k % 2, parts)
    # The mesh's own INTERFACE edges (the boundary of a tile or of a warm remesh's region) must
    # stay boundary edges after the merge, which drops the parts' cuts by their tag: carry them
    # under another tag through the parts.
    tags = np.where(mesh.tags == INTERFACE, _HELD, mesh.tags).astype(np.int8)
    bkeys = dict(zip(edge_keys(mesh.edges, len(pts)).tolist(), tags.tolist()))
    args, fixed = [], []
    for g in range(parts):
        lp, lt, le, ltag, ids = sub_mesh(pts, tri, bkeys, np.flatnonzero(labels == g))
        args.append((MeshArrays(lp, lt, le, ltag), tensor[ids], ctx, step))
        # the cuts' nodes and the held edges' (a part may touch another only at such a node)
        fixed.append(ids[np.unique(le[np.isin(ltag, (INTERFACE, _HELD))])])
    named = PassStep(step.k, step.options, step.eta, f"pass {step.k} ({parts} parts)")
    outs = yield from iter_timed(fork_map(_part_pass, args, ctx.runner.cancel), ctx.runner, named, mesh,
                                 ctx.params.max_passes)
    results = [{"points": o.points, "triangles": o.triangles, "edges": o.edges, "tags": o.tags} for o in outs]
    out_pts, out_tri, _, _, out_edges, out_tags = merge(pts, np.empty((0, 3), np.int64), results, fixed,
                                                        match=(INTERFACE, _HELD))
    return MeshArrays(out_pts, out_tri, out_edges,
                      np.where(out_tags == _HELD, INTERFACE, out_tags).astype(np.int8))


def _context(mesh: MeshArrays, metric: Metric, params: MesherParams, runner: Runner,
             isobath: Isobath | None) -> PassContext:
    """The loop's context: with ``params.move_coast`` and an isobath, the moving coast (necks
    pinned from the start, MMG2D's Hausdorff distance a quarter of the smallest size)."""
    if not (params.move_coast and isobath is not None):
        return PassContext(params, runner)
    pins = CoastPins()
    pins.pin_necks(mesh.points, mesh.edges, mesh.tags)
    hausd = params.hausdorff * metric.size_bounds[0] * float(np.median(metric.grid.scale))
    return PassContext(params, runner, CoastFit(hausd, isobath, pins))


def iter_passes(mesh: MeshArrays, metric: Metric, params: MesherParams, runner: Runner | None = None,
                isobath: Isobath | None = None, predicted: float | None = None,
                cheap_first: bool = True) -> Generator[Progress, None, PassResult]:
    """The pass loop (module docstring, 2. and 3.), the same for one sea and for every tile.

    With ``params.move_coast`` (and an ``isobath``, the 0 m isobath the coast is fitted to) COAST
    edges are free within the Hausdorff bound and put back on the isobath after each pass
    (:mod:`meshviz.core.meshing.coastfit`); every other edge (OPEN, INTERFACE) stays required.

    ``mesh``: the starting arrays (projected metres); ``metric`` is evaluated at their vertices
    before every pass. ``runner``: where the passes run (:class:`Runner`). ``predicted``: the
    expected element count, for the ETA of the first pass's heartbeats. ``cheap_first``: whether
    pass 1 is cheap (splits and collapses only); a mesh already adapted to a nearby metric (a
    warm remesh) may start with full passes. Yields heartbeats and a :class:`PassLanded` per
    pass; returns :class:`PassResult`.
    """
    runner = runner or Runner()
    p = params
    ctx = _context(mesh, metric, p, runner, isobath)
    passes = []
    prev_full = None
    # an ETA for a full pass; a cheap one costs FULL_COST times less
    eta = (predicted / mmg_rate(predicted)) if predicted else 0.0
    for k in range(1, p.max_passes + 1):
        runner.check()
        full = not (cheap_first and k == 1 and p.max_passes > 1)
        step = PassStep(k, None if full else CHEAP, eta if full else eta / FULL_COST, f"pass {k}")
        ts = time.perf_counter()
        tensor = handed(metric.tensor_at(mesh.points), p.along_factor)
        te = time.perf_counter()
        split = runner.split and full and not runner.inline and mesh.n_elements >= SPLIT_ABOVE
        if split:
            mesh = yield from iter_split_pass(mesh, tensor, ctx, step)
        else:
            mesh = yield from iter_one_pass(mesh, tensor, ctx, step)
        tm = time.perf_counter()
        # the next full pass on this adapted mesh costs about what this one did (a full one)
        eta = (tm - te) * (1.0 if full else FULL_COST)
        if mesh.n_elements > p.max_elements:
            raise BudgetError(f"pass {k} produced {mesh.n_elements:,} elements, over the budget of "
                              f"{p.max_elements:,}")
        passes.append({"pass": k, "vertices": mesh.n_vertices, "elements": mesh.n_elements, "full": full,
                       "parts": SPLIT_PARTS if split else 1, "metric_seconds": te - ts, "mmg_seconds": tm - te})
        change = abs(mesh.n_vertices - prev_full) / prev_full if prev_full else None
        what = f"pass {k}" + ("" if full else " (splits and collapses)")
        yield PassLanded(runner.stage, k, p.max_passes, mesh.n_vertices, mesh.n_elements, runner.elapsed(),
                         f"{what}: {mesh.n_vertices} vertices, {mesh.n_elements} elements"
                         + (f" ({100 * change:.1f} % change)" if change is not None else ""),
                         mesh=mesh, number=k, full=full)
        if change is not None and change < p.tolerance:
            break
        if full:
            prev_full = mesh.n_vertices
    coast_fit = None
    if ctx.coast is not None:
        # Back within the bound by local splits. No MMG2D pass follows: with the coast required
        # it re-meshes the coastal band worse than the free passes left it (docs/method.md).
        *arrays, coast_fit = close_coast(mesh.points, mesh.triangles, mesh.edges, mesh.tags,
                                         ctx.coast.isobath, p.hausdorff)
        # coast vertices closer than the metric allows, merged within the bound (issue 25)
        *arrays, merged = repair_coast(*arrays, ctx.coast.isobath, metric, p.hausdorff)
        mesh = MeshArrays(*arrays)
        coast_fit = {**coast_fit, **merged, "vertices": mesh.n_vertices, "elements": mesh.n_elements}
    return PassResult(mesh, passes, coast_fit)
