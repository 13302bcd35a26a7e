"""One MMG2D pass (through mmgpy), the initial triangulation it starts from, and its cost model.

Nothing here runs in a child process or yields progress: :mod:`meshviz.core.meshing.passes` does, and
calls :func:`mmg_pass` in a killable child (:mod:`meshviz.core.executor`).
"""

from __future__ import annotations

import mmgpy
import numpy as np
import shapely

from ..errors import MeshingError
from ..mesh import MeshArrays, signed_areas
from ..metric.tensors import from_sizes, sizes
from .boundary import Boundary

#: MMG2D options of a cheap pass: splits and collapses only, no edge swaps and no vertex moves.
#: It brings the vertex count to the metric for a fraction of a full pass's cost; the swaps and
#: moves pay on the passes that follow, once the vertices sample the metric.
CHEAP = {"nomove": 1, "noswap": 1}

#: How much more a full pass costs than a cheap one on the same mesh, for ETAs
#: (docs/performance.md, "Constants and the measurements behind them").
FULL_COST = 7.0


def mmg_rate(n: float) -> float:
    """Predicted MMG2D throughput of a full pass, output elements per second, for a pass making
    ``n``: a power law fitted to single passes with an analytic anisotropic metric on a square,
    gradation off (docs/performance.md). For ETAs only."""
    return 50e3 * (max(n, 1.0) / 46e3) ** -0.245


def constrained_delaunay(poly: shapely.Polygon, points: np.ndarray) -> np.ndarray | None:
    """The constrained Delaunay triangles (GEOS, through shapely) of ``poly`` as (t, 3) int64
    indices into ``points`` (p, 2), the polygon's vertices (a coordinate that occurs twice maps
    to its last row); None when GEOS made a vertex that is not one of them."""
    tris = shapely.get_parts(shapely.constrained_delaunay_triangles(poly))
    coords = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(-1, 4, 2)[:, :3]
    lookup = {tuple(p): i for i, p in enumerate(points.tolist())}
    try:
        return np.array([[lookup[tuple(c)] for c in t] for t in coords.tolist()], np.int64).reshape(-1, 3)
    except KeyError:
        return None


def initial_triangulation(boundary: Boundary) -> tuple[np.ndarray, np.ndarray]:
    """Constrained Delaunay triangulation of the boundary polygon, no Steiner points.

    Returns points (p, 2) — exactly ``boundary.points`` — and triangles (t, 3) int32.
    """
    poly = boundary.polygon()
    if not poly.is_valid:
        raise MeshingError(f"the discrete boundary is not a valid polygon: {shapely.is_valid_reason(poly)}")
    tri = constrained_delaunay(poly, boundary.points)
    if tri is None:
        raise MeshingError("the constrained triangulation introduced a vertex off the boundary")
    return boundary.points, ccw(boundary.points, tri.astype(np.int32))


def ccw(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """``tri`` (m, 3) with every clockwise triangle's last two vertices swapped."""
    p = points[tri]
    d = signed_areas(p[:, 0], p[:, 1], p[:, 2])
    tri = tri.copy()
    flip = d < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri


def handed(tensor: np.ndarray, along_factor: float) -> np.ndarray:
    """The tensor MMG2D is handed: ``tensor`` (n, 3) [m11, m12, m22] with its long axis's size
    divided by ``along_factor`` (never below the short one), the short size and the axes kept
    (:attr:`~meshviz.core.params.MesherParams.along_factor`); (n, 3) C-contiguous. An isotropic
    tensor is unchanged."""
    tensor = np.asarray(tensor, np.float64)
    if along_factor == 1.0:
        return np.ascontiguousarray(tensor)
    h_long, h_short, direction = sizes(tensor)
    return np.ascontiguousarray(from_sizes(direction, np.maximum(h_long / along_factor, h_short), h_short))


def mmg_pass(mesh: MeshArrays, tensor: np.ndarray, hgrad: float | None = None, hausd: float | None = None,
             required: np.ndarray | None = None, options: dict | None = None) -> MeshArrays:
    """One MMG2D remeshing pass of ``mesh``; returns the remeshed :class:`MeshArrays`.

    Runs in the calling process: use it through :mod:`meshviz.core.meshing.passes`, which runs it in a
    killable child (:mod:`meshviz.core.executor`).

    ``required`` (k,) bool marks the boundary edges MMG2D may not touch (default: all); the
    others it may split, collapse and move within ``hausd`` (projected metres) of their input
    polyline. ``tensor`` is (n, 3) [m11, m12, m22] per vertex; it is made C-contiguous here
    because mmgpy silently misreads a Fortran-ordered array. ``options`` are further MMG2D
    switches (e.g. :data:`CHEAP`).
    """
    points, triangles, edges, tags = mesh.points, mesh.triangles, mesh.edges, mesh.tags
    m = mmgpy.MmgMesh2D()
    m.set_mesh_size(vertices=len(points), triangles=len(triangles), edges=len(edges))
    m.set_vertices(np.ascontiguousarray(points, np.float64))
    m.set_triangles(np.ascontiguousarray(triangles, np.int32))
    m.set_edges(np.ascontiguousarray(edges, np.int32), np.ascontiguousarray(tags, np.int64))
    req = np.arange(len(edges)) if required is None else np.flatnonzero(required)
    if len(req):
        m.set_required_edges(np.ascontiguousarray(req, np.int32))
    m["tensor"] = np.ascontiguousarray(tensor, np.float64)
    opts = {"verbose": -1, "hgrad": -1.0 if hgrad is None else float(hgrad)}
    if hausd is not None:
        opts["hausd"] = float(hausd)
    res = m.remesh(**opts, **(options or {}))
    if res.get("return_code", 0) != 0:
        raise MeshingError(f"MMG2D failed (return code {res.get('return_code')})")
    pts = np.asarray(m.get_vertices(), np.float64)
    tri = np.asarray(m.get_triangles(), np.int64)
    e, refs = m.get_edges_with_refs()
    return MeshArrays(pts, ccw(pts, tri), np.asarray(e, np.int64), np.asarray(refs, np.int8))
