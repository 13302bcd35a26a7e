"""A patch of a finished mesh meshed again to new parameters against its frozen rim, and merged back.

The explorer's view-first remesh (:func:`meshviz.core.remesh.iter_view_first`) meshes the part
of the sea in view before the rest. The patch is the elements of the mesh shown whose centroids
lie in the view grown by a margin (:func:`patch_elements`). It is cut out as a sub-mesh whose
edges inside the sea are INTERFACE (:func:`~meshviz.core.meshing.submesh.sub_mesh`) and meshed
as a cold run meshes the sea (:func:`iter_patch`): its interior vertices are dropped, its
outline triangulated without them, then the seeding pass and the pass loop of a cold run
(:mod:`meshviz.core.meshing.passes`), the coast free on the isobath, every INTERFACE edge
required. Starting from the old interior instead (a warm remesh's coarsening pass) left the
coastal views' counts a few per cent low against cold runs (docs/performance.md).

The rim is frozen as tiling freezes its round-1 cuts (:mod:`meshviz.core.meshing.tiling`):
MMG2D keeps required vertices to round-off, so the patch fits back into the mesh by those nodes
(:func:`merged`). The margin keeps the rim's old sizes out of the view; the elements along the
rim follow both the frozen rim and the new metric, so their gauges are the seam's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generator

import numpy as np
import shapely

from ..errors import MeshingError
from ..mesh import COAST, INTERFACE, Mesh, MeshArrays
from ..params import MesherParams
from ..progress import Progress
from .mmg import ccw, constrained_delaunay
from .passes import PassResult, Runner, iter_passes, iter_seed, seed_size
from .submesh import edge_keys, merge, sub_mesh


@dataclass(frozen=True, eq=False)
class Patch:
    """A remeshed patch of a mesh.

    Attributes
    ----------
    mesh : MeshArrays
        The patch's arrays (projected metres); its rim edges are INTERFACE.
    replaced : (m,) bool
        The elements of the original mesh the patch replaces.
    rim : (r,) int64
        The original mesh's ids of the patch's frozen rim nodes.
    passes : list of dict
        The pass records of the pass loop (:class:`~meshviz.core.meshing.passes.PassResult`).
    coast_fit : dict or None
        What the coast fit did to the patch's coast (None when the coast did not move).
    """

    mesh: MeshArrays
    replaced: np.ndarray
    rim: np.ndarray
    passes: list
    coast_fit: dict | None = None


def patch_elements(mesh: Mesh, box_m, margin: float) -> np.ndarray:
    """(m,) bool: the elements whose centroid lies in ``box_m`` (x0, x1, y0, y1 projected
    metres) grown by ``margin`` of its size on every side."""
    x0, x1, y0, y1 = box_m
    gx, gy = margin * (x1 - x0), margin * (y1 - y0)
    c = mesh.points[mesh.triangles].mean(axis=1)
    return (c[:, 0] >= x0 - gx) & (c[:, 0] <= x1 + gx) & (c[:, 1] >= y0 - gy) & (c[:, 1] <= y1 + gy)


@dataclass(frozen=True, eq=False)
class PatchIslands:
    """How the islands inside a patch change with the new parameters: the old sea's island
    polygons the new sea drops (``dropped``: the patch covers them), and the new sea's island
    rings it adds (``added``: (p, 2) projected metres, discretised to the new metric; the patch
    leaves a hole there)."""

    dropped: tuple = ()
    added: tuple = ()


def iter_patch(mesh: Mesh, replaced: np.ndarray, metric, params: MesherParams, isobath=None,
               runner: Runner | None = None, islands: PatchIslands = PatchIslands()
               ) -> Generator[Progress, None, Patch]:
    """Mesh the ``replaced`` (m,) elements of ``mesh`` again to ``metric``, their rim frozen.

    ``isobath`` moves the coast inside the patch (None: the coast stays); ``islands`` are those
    the new parameters drop or add inside it. Yields the passes' Progress (their stage the
    runner's), returns the :class:`Patch`. Raises :class:`~meshviz.core.errors.MeshingError`
    when the patch's outline cannot be triangulated without new vertices (a pinched selection)
    or an added island reaches its rim.
    """
    runner = runner or Runner(split=False)
    bkeys = dict(zip(edge_keys(mesh.boundary_edges, mesh.n_vertices).tolist(), mesh.boundary_tags.tolist()))
    lp, lt, le, ltag, ids = sub_mesh(mesh.points, mesh.triangles, bkeys, np.flatnonzero(replaced))
    outline = _outline(MeshArrays(lp, lt, le, ltag), islands)
    seeded = yield from iter_seed(outline.mesh, seed_size(metric), runner, params.max_passes)
    out: PassResult = yield from iter_passes(seeded, metric, params, runner, isobath,
                                             _predicted(metric, lp, lt))
    rim_local = np.unique(outline.mesh.edges[outline.mesh.tags == INTERFACE])
    rim = ids[np.flatnonzero(outline.kept)[rim_local]]  # rim nodes are the sub-mesh's, never a new ring's
    return Patch(out.mesh, replaced, rim, out.passes, out.coast_fit)


@dataclass(frozen=True, eq=False)
class _Outline:
    """A sub-mesh's outline triangulated without its interior vertices: the arrays, and which
    of the sub-mesh's vertices, then the added islands' ring vertices, they kept ((n + a,) bool)."""

    mesh: MeshArrays
    kept: np.ndarray


def _outline(sub: MeshArrays, islands: PatchIslands = PatchIslands()) -> _Outline:
    """The constrained Delaunay triangulation of the sub-mesh's outline (its boundary vertices
    only), each connected part on its own, the holes of ``islands.dropped`` filled and the rings
    of ``islands.added`` cut in as holes (coast)."""
    poly = shapely.union_all(shapely.polygons(sub.points[sub.triangles]))
    rings = [np.asarray(r, float) for r in islands.added]
    points = np.vstack([sub.points, *rings]) if rings else sub.points
    placed = [False] * len(rings)
    tris = []
    for part in shapely.get_parts(poly):
        part = _with_islands(part, islands.dropped, rings, placed)
        t = constrained_delaunay(part, points)
        if t is None:
            raise MeshingError("the patch's outline cannot be triangulated without new vertices")
        tris.append(t)
    if not all(placed):
        raise MeshingError("an island the new values keep lies across the view's patch rim")
    tri = ccw(points, np.vstack(tris))
    kept = np.zeros(len(points), bool)
    kept[tri.ravel()] = True
    # the sub-mesh's boundary edges that stay (a dropped island's ring goes), and the new rings
    old = kept[sub.edges].all(axis=1)
    starts = np.cumsum([sub.n_vertices] + [len(r) for r in rings])[:-1]
    new = [np.column_stack([s + np.arange(len(r)), s + (np.arange(len(r)) + 1) % len(r)])
           for s, r in zip(starts, rings)]
    edges = np.vstack([sub.edges[old], *new]) if new else sub.edges[old]
    tags = np.concatenate([sub.tags[old], np.full(sum(len(r) for r in rings), COAST, np.int8)])
    if not kept[np.unique(edges)].all():
        raise MeshingError("the patch's outline lost a boundary vertex")
    remap = np.cumsum(kept) - 1
    return _Outline(MeshArrays(points[kept], remap[tri], remap[edges], tags), kept)


def _with_islands(part: shapely.Polygon, dropped: tuple, rings: list, placed: list) -> shapely.Polygon:
    """``part`` without the holes of the ``dropped`` islands and with the ``rings`` that lie
    inside it as holes (``placed`` records which did)."""
    holes = [np.asarray(h.coords)[:-1] for h in part.interiors
             if not any(shapely.Polygon(h).contains(shapely.point_on_surface(d)) for d in dropped)]
    for k, r in enumerate(rings):
        ring = shapely.Polygon(r)
        if part.contains(ring):
            holes.append(r)
            placed[k] = True
    return shapely.Polygon(np.asarray(part.exterior.coords)[:-1], holes)


def _predicted(metric, points: np.ndarray, triangles: np.ndarray) -> float:
    """The density integral (4/√3)∫dA/(h∥ h⊥) over the patch (its triangles' areas times the
    density at their centroids), for the passes' ETA."""
    p = points[triangles]
    area = 0.5 * np.abs((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                        - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))
    t = metric.tensor_at(p.mean(axis=1))
    det = np.maximum(t[:, 0] * t[:, 2] - t[:, 1] ** 2, 0.0)
    return float((4.0 / np.sqrt(3.0)) * np.sum(area * np.sqrt(det)))


def merged(mesh: Mesh, patch: Patch) -> MeshArrays:
    """``mesh`` with the patch in place of the elements it replaces (:func:`merge_patches`)."""
    res = {"points": patch.mesh.points, "triangles": patch.mesh.triangles, "edges": patch.mesh.edges,
           "tags": patch.mesh.tags}
    return merge_patches(mesh, [(patch.replaced, res, patch.rim)])[0]


def merge_patches(mesh: Mesh, patches: list) -> tuple[MeshArrays, np.ndarray, np.ndarray]:
    """``mesh`` with each patch ``(replaced (m,) bool, {"points", "triangles", "edges", "tags"},
    rim ids)`` in place of the elements it replaces: the kept elements and their boundary edges,
    then the patches' elements and their coast and open edges, nodes renumbered
    (:func:`~meshviz.core.meshing.submesh.merge`). Returns (the arrays, ``used`` (n,) bool: the
    old nodes kept, numbered first in their order, ``old`` (k,) bool: the old boundary edges
    kept, first among the edges in their order)."""
    keep = ~np.logical_or.reduce([r for r, _, _ in patches])
    pts, tri, remap, used, bed, btg = merge(mesh.points, mesh.triangles[keep], [p for _, p, _ in patches],
                                            [rim for _, _, rim in patches], match=(INTERFACE,))
    # the old boundary edges of kept elements stay (each boundary edge has one element)
    old = edge_owner_kept(mesh, keep)
    edges = np.vstack([remap[mesh.boundary_edges[old]], bed])
    tags = np.concatenate([mesh.boundary_tags[old], btg]).astype(np.int8)
    return MeshArrays(pts, tri, edges, tags), used[:mesh.n_vertices], old


def edge_owner_kept(mesh: Mesh, keep: np.ndarray) -> np.ndarray:
    """(k,) bool: each boundary edge of ``mesh`` belongs to a kept element."""
    n = mesh.n_vertices
    t = mesh.triangles[keep]
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    kept_keys = np.unique(edge_keys(e, n))
    return np.isin(edge_keys(mesh.boundary_edges, n), kept_keys)
