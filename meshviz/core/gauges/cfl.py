"""The time step a mesh allows: the Courant (CFL) limit of an explicit model's external mode.

An explicit barotropic (external-mode) scheme is stable while a surface gravity wave, speed
√(g D), crosses less than one element per step. Per element e,

    Δt_e = L_e / √(g · D_e),

with L_e the element's shortest edge in true metres on the WGS 84 ellipsoid and D_e the depth of
its deepest vertex (the fastest wave it holds), g = 9.81 m s⁻². The mesh allows
``dt_max = min_e Δt_e`` at Courant number 1; at a time step Δt, element e has the Courant number
C_e = Δt / Δt_e. Elements whose vertices are all at D = 0 hold no wave and have Δt_e = +inf.

Anisotropy makes this sharp: on the continental slope an element is h∥ long along the isobaths
but only h⊥ = h∥ / r across them, and its shortest edge is of the order of h⊥, not of h∥, so
the steepest, deep slopes set the time step (docs/timestep.md compares an isotropic mesh).

The GUI's ``cfl`` layer needs :func:`time_steps` (Δt_e per element, log colour map) and
:meth:`TimeSteps.limiting` (the elements to outline); the report's block is :func:`summary`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geo.projection import ecef, radii_of_curvature
from ..mesh import edge_index
from ..metric.timestep import G as TIME_STEP_G
from ..metric.timestep import bound

#: Gravitational acceleration, m s⁻² (the metric's floor for ``--min-dt`` uses the same).
G = TIME_STEP_G
#: ``--min-dt S`` is met when the mesh allows S within this fraction.
MIN_DT_TOLERANCE = 0.05
#: Elements with Δt_e ≤ NEAR_LIMIT × dt_max are the "limiting" ones the report counts.
NEAR_LIMIT = 1.2
#: Regions (connected groups of flagged elements) the report lists, largest first.
MAX_REGIONS = 5

def edge_lengths(lonlat: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """True (geodesic) lengths on the WGS 84 ellipsoid of the edges between lon/lat vertices.

    The straight 3-D chord c between the two vertices is exact; the arc is longer by
    c³ / (24 R²) with R the radius of curvature of the normal section along the edge (Euler:
    1/R = cos²α / M + sin²α / N, α the azimuth). Against pyproj's geodesic (Karney) this is
    within 1e-9 relative for edges up to 100 km.

    Parameters
    ----------
    lonlat : (n, 2) float64
        Vertex longitude and latitude, degrees.
    edges : (e, 2) int
        Vertex indices.

    Returns
    -------
    (e,) float64
        Lengths, metres.
    """
    lon, lat = lonlat[:, 0], lonlat[:, 1]
    p = ecef(lon, lat)
    a, b = edges[:, 0], edges[:, 1]
    chord = np.linalg.norm(p[a] - p[b], axis=1)
    mid = 0.5 * (lat[a] + lat[b])
    # the azimuth only enters the (tiny) arc correction: local east/north steps are enough
    dlam = np.radians((lon[b] - lon[a] + 180.0) % 360.0 - 180.0)
    m_rad, n_rad = radii_of_curvature(mid)
    de = n_rad * np.cos(np.radians(mid)) * dlam
    dn = m_rad * np.radians(lat[b] - lat[a])
    h2 = np.maximum(de * de + dn * dn, 1e-300)
    inv_r = (dn * dn / h2) / m_rad + (de * de / h2) / n_rad
    return chord * (1.0 + chord * chord * inv_r * inv_r / 24.0)


@dataclass(frozen=True, eq=False)
class TimeSteps:
    """Per-element time step at Courant number 1 of the external mode.

    Attributes
    ----------
    dt : (m,) float64
        Δt_e = L_e / √(g D_e), seconds; +inf where D_e = 0.
    shortest_edge : (m,) float64
        L_e, the element's shortest edge, true metres.
    depth : (m,) float64
        D_e, the depth of its deepest vertex, metres (≥ 0).
    g : float
        Gravitational acceleration used, m s⁻².
    """

    dt: np.ndarray
    shortest_edge: np.ndarray
    depth: np.ndarray
    g: float = G

    @property
    def wet(self) -> np.ndarray:
        """(m,) bool: elements with D_e > 0 (a finite Δt_e)."""
        return np.isfinite(self.dt)

    @property
    def dt_max(self) -> float:
        """The largest stable time step of the mesh, min Δt_e, s (+inf if no element is wet)."""
        return float(self.dt.min()) if self.dt.size else float("inf")

    @property
    def limiting_element(self) -> int:
        """Index of the element with the smallest Δt_e."""
        return int(np.argmin(self.dt))

    def limiting(self, factor: float = NEAR_LIMIT) -> np.ndarray:
        """Indices (k,) of the elements with Δt_e ≤ ``factor`` · dt_max, smallest Δt_e first:
        the ones a GUI outlines, and the ones that would be worth enlarging."""
        sel = np.flatnonzero(self.dt <= factor * self.dt_max)
        return sel[np.argsort(self.dt[sel], kind="stable")]

    def courant(self, dt: float) -> np.ndarray:
        """(m,) Courant number C_e = ``dt`` / Δt_e of each element at time step ``dt`` s
        (0 where the element is dry)."""
        return float(dt) / self.dt

    def exceeding(self, dt: float) -> np.ndarray:
        """Indices (k,) of the elements whose Courant number at ``dt`` s exceeds 1."""
        return np.flatnonzero(self.courant(dt) > 1.0)


def time_steps(lonlat: np.ndarray, triangles: np.ndarray, depth: np.ndarray,
               g: float = G) -> TimeSteps:
    """Δt_e of every element (see the module docstring).

    Parameters
    ----------
    lonlat : (n, 2) float64
        Vertex longitude / latitude, degrees (WGS 84), e.g. :attr:`Mesh.lonlat`.
    triangles : (m, 3) int
        Vertex indices of each triangle.
    depth : (n,) float64
        Water depth at the vertices, metres, positive down (negative values count as 0).
    g : float
        Gravitational acceleration, m s⁻².

    Returns
    -------
    TimeSteps
    """
    triangles = np.asarray(triangles, np.int64)
    edges, index = edge_index(triangles, len(lonlat))
    length = edge_lengths(np.asarray(lonlat, float), edges)
    shortest = length[index].min(axis=1)
    deepest = np.maximum(np.asarray(depth, float)[triangles].max(axis=1), 0.0)
    with np.errstate(divide="ignore"):
        dt = np.where(deepest > 0, shortest / np.sqrt(g * np.maximum(deepest, 1e-300)), np.inf)
    return TimeSteps(dt, shortest, deepest, float(g))


def mesh_time_steps(mesh, depth: np.ndarray, g: float = G) -> TimeSteps:
    """:func:`time_steps` of a :class:`~meshviz.core.mesh.Mesh` with vertex ``depth`` (n,) m."""
    return time_steps(mesh.lonlat, mesh.triangles, depth, g)


def regions(mesh, selected: np.ndarray, dt: np.ndarray, limit: int = MAX_REGIONS) -> dict:
    """Where the ``selected`` elements are: groups of them sharing a vertex, largest first.

    Parameters
    ----------
    mesh : Mesh
    selected : (k,) int
        Element indices.
    dt : (m,) float64
        Δt_e of every element, s (the smallest of each group is given).
    limit : int
        Groups listed at most.

    Returns
    -------
    dict
        ``count`` (groups in all) and ``largest``: up to ``limit`` dicts with ``elements``,
        ``lon`` / ``lat`` (degrees, mean of the elements' centroids), ``bbox`` (W, E, S, N
        degrees of their vertices) and ``dt_min_s``.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    selected = np.asarray(selected, np.int64)
    if selected.size == 0:
        return {"count": 0, "largest": []}
    tri = mesh.triangles[selected]
    k = len(selected)
    # elements × vertices incidence; two elements are joined when they share a vertex
    inc = coo_matrix((np.ones(3 * k), (np.repeat(np.arange(k), 3), tri.ravel())),
                     shape=(k, mesh.n_vertices)).tocsr()
    n_groups, label = connected_components(inc @ inc.T, directed=False)
    sizes = np.bincount(label, minlength=n_groups)
    ll = mesh.lonlat
    centroid = ll[tri].mean(axis=1)
    out = []
    for grp in np.argsort(-sizes, kind="stable")[:limit]:
        members = label == grp
        pts = ll[tri[members].ravel()]
        c = centroid[members].mean(axis=0)
        out.append({
            "elements": int(sizes[grp]),
            "lon": float(c[0]), "lat": float(c[1]),
            "bbox": [float(pts[:, 0].min()), float(pts[:, 0].max()),
                     float(pts[:, 1].min()), float(pts[:, 1].max())],
            "dt_min_s": float(dt[selected[members]].min()),
        })
    return {"count": int(n_groups), "largest": out}


def _element(mesh, steps: TimeSteps, e: int) -> dict:
    """The limiting element: where it is, its edge and depth, and its realised h⊥ and r."""
    from ..geo.projection import Projector
    from .anisotropy import element_sizes

    lon, lat = mesh.lonlat[mesh.triangles[e]].mean(axis=0)
    jac = Projector(mesh.crs).jacobian(np.array([lon]), np.array([lat]))
    h_par, h_perp, r = element_sizes(mesh.points, mesh.triangles[e:e + 1], jac)
    return {"index": int(e), "lon": float(lon), "lat": float(lat),
            "shortest_edge_m": float(steps.shortest_edge[e]), "depth_m": float(steps.depth[e]),
            "h_par_km": float(h_par[0] / 1e3), "h_perp_km": float(h_perp[0] / 1e3),
            "anisotropy": float(r[0])}


def summary(mesh, steps: TimeSteps, dt: float | None = None,
            factor: float = NEAR_LIMIT) -> dict:
    """The ``cfl`` block of report.json.

    Parameters
    ----------
    mesh : Mesh
    steps : TimeSteps
        :func:`mesh_time_steps` of ``mesh``.
    dt : float, optional
        A model time step to check, seconds (``meshviz mesh --dt S``).
    factor : float
        Elements with Δt_e ≤ factor · dt_max are counted as near the limit.

    Returns
    -------
    dict
        ``g_m_s2``; ``dt_max_s`` (min Δt_e); ``element`` (index, lon, lat, shortest_edge_m,
        depth_m, h_par_km, h_perp_km, anisotropy of the limiting element); ``p1_s``, ``p5_s``,
        ``median_s`` (percentiles of Δt_e over the wet elements, numpy's linear interpolation);
        ``near_limit_factor``, ``near_limit_count``, ``near_limit_share`` (share of all
        elements) and ``near_limit_regions`` (:func:`regions`); ``dry_elements`` (D_e = 0);
        ``at_dt``: None, or for ``dt`` its ``dt_s``, ``courant_max``, ``over_1_count``,
        ``over_1_share`` and ``over_1_regions``.
    """
    m = len(steps.dt)
    wet = steps.dt[steps.wet]
    if wet.size == 0:
        return {"g_m_s2": steps.g, "dt_max_s": None, "element": None, "p1_s": None,
                "p5_s": None, "median_s": None, "near_limit_factor": factor,
                "near_limit_count": 0, "near_limit_share": 0.0,
                "near_limit_regions": {"count": 0, "largest": []}, "dry_elements": m,
                "at_dt": None if dt is None else {"dt_s": float(dt), "courant_max": 0.0,
                                                  "over_1_count": 0, "over_1_share": 0.0,
                                                  "over_1_regions": {"count": 0, "largest": []}}}
    near = steps.limiting(factor)
    p1, p5, p50 = np.percentile(wet, [1.0, 5.0, 50.0])
    out = {
        "g_m_s2": steps.g,
        "dt_max_s": steps.dt_max,
        "element": _element(mesh, steps, steps.limiting_element),
        "p1_s": float(p1), "p5_s": float(p5), "median_s": float(p50),
        "near_limit_factor": float(factor),
        "near_limit_count": int(near.size),
        "near_limit_share": near.size / m,
        "near_limit_regions": regions(mesh, near, steps.dt),
        "dry_elements": int(m - wet.size),
        "at_dt": None,
    }
    if dt is not None:
        over = steps.exceeding(dt)
        out["at_dt"] = {
            "dt_s": float(dt),
            "courant_max": float(dt) / steps.dt_max,
            "over_1_count": int(over.size),
            "over_1_share": over.size / m,
            "over_1_regions": regions(mesh, over, steps.dt),
        }
    return out


def vertex_depths(result) -> np.ndarray:
    """(n,) depth at the vertices of a run's mesh, metres: the prepared grid sampled there, the
    depths written with the mesh (the metric samples the same grid) and the ones report.json's
    ``cfl`` block and the explorer's ``cfl`` layer use."""
    return result.prepared.grid.sample(result.mesh.points)[0]


def run_time_steps(result, g: float = G) -> TimeSteps:
    """:func:`mesh_time_steps` of a finished run (:class:`~meshviz.core.pipeline.RunResult`)
    with its :func:`vertex_depths`."""
    return mesh_time_steps(result.mesh, vertex_depths(result), g)


def metric_bound(metric, sea: np.ndarray, courant: float = 1.0) -> dict:
    """The time step ``metric`` itself allows at Courant number ``courant``: min over the grid
    nodes of the sea (``sea`` (ny, nx) bool, D > 0) of C·h⊥/√(g D), h⊥ the smallest size it
    asks (:func:`meshviz.core.metric.timestep.bound`), and where: ``bound_s``, ``lon``, ``lat``,
    ``depth_m``, ``h_perp_km``."""
    g = metric.grid
    on = metric.sizes_on_grid
    dt = np.where(sea, bound(on.h_perp, g.depth, courant), np.inf)
    if not np.isfinite(dt).any():
        return {"bound_s": None}
    j, i = np.unravel_index(int(np.argmin(dt)), dt.shape)
    lon, lat = g.lonlat
    return {"bound_s": float(dt[j, i]), "lon": float(lon[j, i]), "lat": float(lat[j, i]),
            "depth_m": float(g.depth[j, i]), "h_perp_km": float(on.h_perp[j, i] / 1e3)}


def for_run(result, dt: float | None = None) -> dict:
    """:func:`summary` of a finished run (:class:`~meshviz.core.pipeline.RunResult`), with the
    vertex depths that are written with the mesh (:func:`vertex_depths`), and beside it the
    bound of the paper's metric (:func:`metric_bound`: ``metric_bound``, ``dt_max_over_bound``,
    ``dt_max_over_p1``); with ``--min-dt`` (``params.mesher.min_dt``) the floored metric's bound
    and whether the mesh allows the time step asked (``min_dt``)."""
    out = summary(result.mesh, run_time_steps(result), dt)
    sea = result.prepared.sea_mask & (result.prepared.grid.depth > 0)
    paper = metric_bound(result.metric, sea)
    out["metric_bound"] = paper
    dt_max = out["dt_max_s"]
    ok = dt_max is not None and paper["bound_s"]
    out["dt_max_over_bound"] = dt_max / paper["bound_s"] if ok else None
    out["dt_max_over_p1"] = dt_max / out["p1_s"] if dt_max is not None and out["p1_s"] else None
    mp = result.params.mesher
    out["min_dt"] = None
    if mp.min_dt is not None and dt_max is not None:
        allowed = mp.courant * dt_max
        out["min_dt"] = {"asked_s": float(mp.min_dt), "courant": float(mp.courant), "allowed_s": allowed,
                         "met": bool(allowed >= (1 - MIN_DT_TOLERANCE) * mp.min_dt),
                         "tolerance": MIN_DT_TOLERANCE,
                         "mesher_metric_bound": metric_bound(result.mesher_metric, sea, mp.courant)}
    return out
