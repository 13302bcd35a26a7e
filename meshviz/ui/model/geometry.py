"""One copy of a mesh's geometry for every map layer, built off the GUI thread.

:func:`build_geometry` (a worker computes it right after meshing) turns a ``RunResult`` into the
arrays every mesh layer draws from: vertex coordinates in display kilometres, the centres of
triangles, edges and boundary edges (for the level-of-detail selection), the histograms of the
gauges and a point locator. The layers share :meth:`MeshGeometry.vtk_points` — one ``vtkPoints``
made on the GUI thread from the same array, without a copy — and differ only in their cells.

A :class:`Piece` is what the map shows of one geometry: the whole mesh, or the last full mesh
drawn dimmer around a "Mesh this view" region, its cells inside the region left out.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from meshviz.core.gauges.cfl import NEAR_LIMIT, mesh_time_steps, vertex_depths
from meshviz.core.gauges.hydrostatic import element_hc, floored
from meshviz.core.gauges.quality import HIST_BINS

from .. import KM
from .locator import TriangleLocator

#: Bins of the HC_e / s histogram (eq. 4 over its target): 1 is where eq. (5) is met exactly.
HC_BINS = np.linspace(0.0, 3.0, 31)
#: Bins of the Δt_e histogram, seconds: log-spaced, ten a decade from 0.1 s to 10⁴ s, wide enough
#: for a shelf sea's deep slope and shallows at any of the presets.
CFL_BINS = np.geomspace(0.1, 1e4, 51)


def normalised_histogram(values: np.ndarray, bins: np.ndarray = HIST_BINS) -> np.ndarray:
    """Density over ``bins`` (unit area); values are clipped to their range first."""
    h, _ = np.histogram(np.clip(np.asarray(values, float), bins[0], bins[-1]), bins=bins,
                        density=True)
    return h


def log_histogram(values: np.ndarray, bins: np.ndarray = CFL_BINS) -> np.ndarray:
    """Density per decade over log-spaced ``bins`` (unit area in log10 of the value): the
    finite values only, clipped to the bins' range first."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return np.zeros(len(bins) - 1)
    h, _ = np.histogram(np.log10(np.clip(v, bins[0], bins[-1])), bins=np.log10(bins), density=True)
    return h


@dataclass(eq=False)
class MeshGeometry:
    """Display arrays of one finished mesh (kilometres, z = 0).

    Attributes
    ----------
    result : RunResult
    points : (n, 3) float64
        Vertices in display km; the one coordinate array all mesh layers share.
    triangles, edges, boundary : (m, 3), (e, 2), (k, 2) int64
        Cells of the faces, wireframe / γ and boundary layers.
    tri_centres, edge_centres, boundary_centres : (·, 2) float32
        Cell centres, km, for selecting what is in view.
    extent : (x0, x1, y0, y1)
        Bounding box of the vertices, km.
    hist_beta, hist_gamma : (len(HIST_BINS) − 1,) float64
        Normalised histograms of the gauges shown (:attr:`quality`).
    hc_over_s : (m,) float64
        HC_e / s per element (eq. 4 over eq. 5's target, :func:`hc_over_s`): ≤ 1 where the
        element is hydrostatically consistent at the parameters it was made with.
    hist_hc : (len(HC_BINS) − 1,) float64
        Its normalised histogram.
    dt : (m,) float64
        Δt_e per element, s: the external mode's time step at Courant number 1
        (:mod:`meshviz.core.gauges.cfl`), +inf where the element is dry.
    dt_max : float
        min Δt_e, s: the largest stable time step of the mesh.
    dt_p99 : float
        The 99th percentile of the finite Δt_e, s (the top of the layer's colour range).
    cfl_limiting : (k,) int64
        The elements with Δt_e ≤ NEAR_LIMIT (1.2) × dt_max, smallest first (outlined).
    hist_cfl : (len(CFL_BINS) − 1,) float64
        Density per decade of the finite Δt_e (:func:`log_histogram`).
    locator : TriangleLocator
        Point → element (metres).
    """

    result: object
    points: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    boundary: np.ndarray
    boundary_tags: np.ndarray
    tri_centres: np.ndarray
    edge_centres: np.ndarray
    boundary_centres: np.ndarray
    extent: tuple
    hist_beta: np.ndarray
    hist_gamma: np.ndarray
    locator: TriangleLocator
    hc_over_s: np.ndarray | None = None
    hist_hc: np.ndarray | None = None
    dt: np.ndarray | None = None
    dt_max: float | None = None
    dt_p99: float | None = None
    cfl_limiting: np.ndarray | None = None
    hist_cfl: np.ndarray | None = None
    _vtk_points: object = field(default=None, repr=False)

    def vtk_points(self):
        """The shared ``vtkPoints`` (GUI thread; wraps :attr:`points` without copying)."""
        if self._vtk_points is None:
            from vtkmodules.util.numpy_support import numpy_to_vtk
            from vtkmodules.vtkCommonCore import vtkPoints

            pts = vtkPoints()
            pts.SetData(numpy_to_vtk(self.points, deep=False))
            self._vtk_points = pts
        return self._vtk_points

    def lonlat_centres(self, which: str) -> np.ndarray:
        """(·, 2) lon/lat of the centres of ``which`` ("triangles", "edges", "boundary")."""
        ll = self.result.mesh.lonlat
        cells = {"triangles": self.triangles, "edges": self.edges, "boundary": self.boundary}[which]
        return ll[cells].mean(axis=1)


def gauges_of(result):
    """The QualityReport the explorer shows: the gauges against the paper's metric when the
    result has them (``quality_paper``), else the mesher metric's."""
    return getattr(result, "quality_paper", None) or result.quality


def hc_over_s(result, depth: np.ndarray | None = None) -> np.ndarray:
    """(m,) HC_e / s: eq. (4) per element, (D_max − D_min) / D̄ of its node depths floored at
    ``depth_min`` (:mod:`meshviz.core.gauges.hydrostatic`, as the report measures it), over the mesh's
    own ``s`` (eq. 5's target); dimensionless. ``depth`` (n,) m: the vertex depths when they
    are at hand (:func:`meshviz.core.gauges.cfl.vertex_depths`)."""
    mesh, mp = result.mesh, result.params.metric
    depth = vertex_depths(result) if depth is None else depth
    return element_hc(mesh.triangles, floored(depth, mp.depth_min)) / mp.s


def cfl_arrays(result, depth: np.ndarray | None = None) -> dict:
    """The ``cfl`` layer's and histogram's arrays of ``result`` (worker thread): Δt_e per
    element with the vertex depths report.json's ``cfl`` block uses
    (:func:`meshviz.core.gauges.cfl.vertex_depths`), its minimum and 99th percentile, the limiting
    elements and the histogram (:class:`MeshGeometry` names them). ``depth`` (n,) m: the
    :func:`~meshviz.core.gauges.cfl.vertex_depths` when they are at hand."""
    steps = mesh_time_steps(result.mesh, vertex_depths(result) if depth is None else depth)
    wet = steps.dt[steps.wet]
    finite = wet.size > 0
    return {"dt": steps.dt, "dt_max": steps.dt_max if finite else None,
            "dt_p99": float(np.percentile(wet, 99.0)) if finite else None,
            "cfl_limiting": steps.limiting(NEAR_LIMIT) if finite else np.zeros(0, np.int64),
            "hist_cfl": log_histogram(steps.dt)}


def build_geometry(result) -> MeshGeometry:
    """Everything the map needs of ``result``, computed once (worker thread; numpy only)."""
    mesh = result.mesh
    q = gauges_of(result)
    pts = np.zeros((mesh.n_vertices, 3))
    pts[:, :2] = mesh.points * KM
    tri = np.ascontiguousarray(mesh.triangles, np.int64)
    edges = np.ascontiguousarray(q.edges, np.int64)
    bnd = np.ascontiguousarray(mesh.boundary_edges, np.int64)
    xy = pts[:, :2]
    depth = vertex_depths(result)  # as report.json and the mesh files have them
    hc = hc_over_s(result, depth)
    return MeshGeometry(
        result=result, points=pts, triangles=tri, edges=edges, boundary=bnd,
        boundary_tags=np.asarray(mesh.boundary_tags),
        tri_centres=xy[tri].mean(axis=1).astype(np.float32),
        edge_centres=xy[edges].mean(axis=1).astype(np.float32),
        boundary_centres=xy[bnd].mean(axis=1).astype(np.float32),
        extent=(float(xy[:, 0].min()), float(xy[:, 0].max()),
                float(xy[:, 1].min()), float(xy[:, 1].max())),
        hist_beta=normalised_histogram(q.beta), hist_gamma=normalised_histogram(q.gamma),
        locator=TriangleLocator(mesh.points, mesh.triangles),
        hc_over_s=hc, hist_hc=normalised_histogram(hc, HC_BINS), **cfl_arrays(result, depth),
    )


def tile_geometry(points: np.ndarray, triangles: np.ndarray) -> MeshGeometry:
    """A finished tile of a tiled run (projected metres) as a geometry the wireframe layer
    draws while the rest of the run goes on (worker thread; no gauges, no locator)."""
    pts = np.zeros((len(points), 3))
    pts[:, :2] = np.asarray(points, float) * KM
    tri = np.ascontiguousarray(triangles, np.int64)
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    n = len(pts)
    key = np.unique(np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1]))
    edges = np.column_stack([key // n, key % n])
    xy = pts[:, :2]
    none = np.zeros((0, 2), np.int64)
    return MeshGeometry(
        result=None, points=pts, triangles=tri, edges=edges, boundary=none,
        boundary_tags=np.zeros(0, np.int8),
        tri_centres=xy[tri].mean(axis=1).astype(np.float32),
        edge_centres=xy[edges].mean(axis=1).astype(np.float32),
        boundary_centres=np.zeros((0, 2), np.float32),
        extent=(float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()), float(xy[:, 1].max())),
        hist_beta=None, hist_gamma=None, locator=None,
    )


@dataclass(eq=False)
class Piece:
    """What the map draws of one geometry.

    Attributes
    ----------
    geometry : MeshGeometry
    dim : bool
        Drawn dimmer (the last full mesh around a region meshed at other parameters).
    keep : dict of str to (·,) bool, or None
        Per cell kind ("triangles", "edges", "boundary"), the cells to draw; None: all.
    """

    geometry: MeshGeometry
    dim: bool = False
    keep: dict | None = None

    def cells(self, kind: str) -> np.ndarray:
        """Indices of the cells of ``kind`` this piece draws."""
        n = {"triangles": len(self.geometry.triangles), "edges": len(self.geometry.edges),
             "boundary": len(self.geometry.boundary)}[kind]
        if self.keep is None:
            return np.arange(n)
        return np.nonzero(self.keep[kind])[0]


def around_elements(geometry: MeshGeometry, replaced: np.ndarray) -> Piece:
    """``geometry`` dimmed, without its ``replaced`` (m,) elements and the edges only they hold —
    the patch a view-first remesh has meshed again (worker thread). The rim's edges stay, drawn
    with the rest."""
    mesh = geometry.result.mesh
    keep_tri = ~np.asarray(replaced, bool)
    _, ee = mesh.edges_and_index()  # the same sorted edges as the geometry's (the gauges')
    keep_edge = np.zeros(len(geometry.edges), bool)
    keep_edge[ee[keep_tri].ravel()] = True
    n = mesh.n_vertices
    kept_keys = np.unique(np.sort(geometry.edges[keep_edge], axis=1) @ np.array([n, 1]))
    bnd = np.sort(geometry.boundary, axis=1) @ np.array([n, 1])
    keep = {"triangles": keep_tri, "edges": keep_edge, "boundary": np.isin(bnd, kept_keys)}
    return Piece(geometry, dim=True, keep=keep)


def around(geometry: MeshGeometry, lonlat_box) -> Piece:
    """``geometry`` dimmed, without the cells whose centre lies inside ``lonlat_box``
    (west, east, south, north) degrees — the region a finer mesh now covers (worker thread)."""
    w, e, s, n = lonlat_box
    keep = {}
    for kind in ("triangles", "edges", "boundary"):
        c = geometry.lonlat_centres(kind)
        keep[kind] = ~((c[:, 0] >= w) & (c[:, 0] <= e) & (c[:, 1] >= s) & (c[:, 1] <= n))
    return Piece(geometry, dim=True, keep=keep)
