"""Anisotropic triangulation of one sea with MMG2D (through mmgpy), as a generator of progress.

1. The boundary is discretised to the metric (:mod:`meshviz.core.meshing.boundary`) and triangulated
   without interior points (constrained Delaunay, GEOS via shapely; :mod:`meshviz.core.meshing.mmg`).
2. The seeding pass and the pass loop (:mod:`meshviz.core.meshing.passes`): the metric evaluated **from
   the bathymetry** at the current vertices, MMG2D remeshing, until the vertex count settles.
3. The validated :class:`~meshviz.core.mesh.Mesh`.

Whether the sea is meshed in one piece or in tiles is the pipeline's choice
(:func:`meshviz.core.pipeline.iter_run`); tiling (:mod:`meshviz.core.meshing.tiling`) runs the same pass
loop in every tile.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Generator

import numpy as np

from ..geo.sea import Domain
from ..mesh import Mesh, MeshArrays
from ..metric.paper import Metric
from ..params import MesherParams
from ..progress import Progress, drain
from .boundary import Boundary, discretise
from .isobath import Isobath
from .mmg import ccw, initial_triangulation
from .passes import Runner, iter_passes, iter_seed, seed_size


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
    #: What :mod:`meshviz.core.meshing.optimise` did after MMG2D (flips, moves, vertices moved, region
    #: size), or None; its time is ``seconds["optimise"]``.
    optimised: dict | None = None
    #: A warm remesh (:mod:`meshviz.core.meshing.warm`): the parameters it started from and the islands
    #: it filled and cut in, or ``{"cold": reason}`` when it meshed from scratch; None for a
    #: plain cold run.
    warm: dict | None = None


def finished_mesh(domain: Domain, arrays: MeshArrays) -> Mesh:
    """The validated :class:`Mesh` (counter-clockwise triangles, lon/lat) from pass arrays."""
    pts = arrays.points
    lon, lat = domain.projector.inverse(pts[:, 0], pts[:, 1])
    mesh = Mesh(pts, ccw(pts, arrays.triangles).astype(np.int64), np.asarray(arrays.edges, np.int64),
                np.asarray(arrays.tags, np.int8), domain.crs, np.column_stack([lon, lat]))
    mesh.validate()
    return mesh


def iter_mesh(
    domain: Domain,
    metric: Metric,
    params: MesherParams | None = None,
    cancel: Callable[[], bool] | None = None,
) -> Generator[Progress, None, MeshResult]:
    """Mesh ``domain`` to ``metric`` in one piece; yields :class:`Progress`, returns
    :class:`MeshResult`.

    ``cancel`` is polled between steps and during every MMG2D pass (which runs in a killable
    child process); when it returns True, :class:`Cancelled` is raised. Use
    ``result = yield from iter_mesh(...)`` or :func:`mesh_domain`.
    """
    p = params or MesherParams()
    runner = Runner(cancel=cancel)
    timings = {}
    bnd = discretise(domain, metric, p.hausdorff)
    timings["boundary"] = runner.elapsed()
    yield Progress("boundary", 0, p.max_passes, len(bnd.points), 0, runner.elapsed(),
                   f"boundary: {len(bnd.edges)} edges")
    runner.check()
    isobath = Isobath(domain) if p.move_coast else None
    pts, tri = initial_triangulation(bnd)
    arrays = MeshArrays(pts, tri, bnd.edges, bnd.tags)
    timings["triangulate"] = runner.elapsed() - timings["boundary"]
    yield Progress("triangulate", 0, p.max_passes, len(pts), len(tri), runner.elapsed(),
                   f"initial triangulation: {len(tri)} triangles")
    h0 = seed_size(metric)
    arrays = yield from iter_seed(arrays, h0, runner, total=p.max_passes)
    yield Progress("seed", 0, p.max_passes, arrays.n_vertices, arrays.n_elements, runner.elapsed(),
                   f"seeding pass: {arrays.n_vertices} vertices at {h0 / 1e3:.1f} km")
    g = metric.grid
    predicted = metric.density(g.depth > 0)
    out = yield from iter_passes(arrays, metric, p, runner, isobath, predicted)
    mesh = finished_mesh(domain, out.mesh)
    timings["total"] = runner.elapsed()
    yield Progress("done", len(out.passes), p.max_passes, mesh.n_vertices, mesh.n_elements, timings["total"],
                   f"mesh: {mesh.n_vertices} vertices, {mesh.n_elements} elements")
    return MeshResult(mesh, bnd, out.passes, timings, out.coast_fit)


def mesh_domain(domain, metric, params=None, cancel=None, on_progress=None) -> MeshResult:
    """Run :func:`iter_mesh` to the end, calling ``on_progress(Progress)`` at each step."""
    return drain(iter_mesh(domain, metric, params, cancel), on_progress)
