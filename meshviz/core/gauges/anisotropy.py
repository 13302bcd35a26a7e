"""Realised anisotropy: each element's implied metric, and the named regions where it matters.

The paper's point (section 4, Fig. 4) is that along the shelf break and around seamounts the
elements are long along the isobaths and short across them: "the minimal transverse element size
h⊥ is about 3 km at the shelf break", r = h∥/h⊥ "about 10" at most. A triangle's *implied metric*
is the SPD tensor in which its three edges have unit length; its eigenvalues give the element's
realised h⊥ (short axis), h∥ (long axis) and r. :func:`region_table` sets those beside the paper
metric's own values on the continental slope of named lon/lat boxes.
"""

from __future__ import annotations

import numpy as np

from ..geo.regions import REGIONS, Region  # noqa: F401 (re-exported: the regions measured here)
from ..metric.paper import unproject
from ..metric.tensors import sizes


def implied_metric(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3) [m11, m12, m22]: the tensor in which each triangle's three edges have unit length.

    Units: 1 / (unit of ``points``)². With edge vectors u = p1 − p0 and v = p2 − p1 (and
    w = −u − v), unit lengths give uᵀMu = vᵀMv = 1 and uᵀMv = −½ (from wᵀMw = 1), so in the basis
    B = [u v] the tensor's Gram matrix is G = [[1, −½], [−½, 1]] and M = B⁻ᵀ G B⁻¹, in closed
    form. SPD for any non-degenerate triangle; a triangle flat to round-off (a sliver a candidate
    flip or move may propose) gets NaN, which :func:`element_sizes` reads as zero width.
    """
    p = points[triangles]
    u = p[:, 1] - p[:, 0]
    v = p[:, 2] - p[:, 1]
    det = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]  # twice the signed area
    scale = np.maximum(np.hypot(u[:, 0], u[:, 1]), np.hypot(v[:, 0], v[:, 1])) ** 2
    flat = np.abs(det) <= 1e-12 * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / np.where(flat, np.nan, det)
    # rows of B⁻¹ = (1/det) [[v_y, −v_x], [−u_y, u_x]]: r1 = (v_y, −v_x)/det, r2 = (−u_y, u_x)/det
    r1x, r1y = v[:, 1] * inv, -v[:, 0] * inv
    r2x, r2y = -u[:, 1] * inv, u[:, 0] * inv
    # M = r1 r1ᵀ + r2 r2ᵀ − ½ (r1 r2ᵀ + r2 r1ᵀ)
    m11 = r1x * r1x + r2x * r2x - r1x * r2x
    m12 = r1x * r1y + r2x * r2y - 0.5 * (r1x * r2y + r2x * r1y)
    m22 = r1y * r1y + r2y * r2y - r1y * r2y
    return np.column_stack([m11, m12, m22])


def element_sizes(points: np.ndarray, triangles: np.ndarray, jac: np.ndarray | None = None):
    """Realised (h_par, h_perp, r) per element from its implied metric, shape (m,) each.

    ``jac`` (m, 2, 2) is the projection's Jacobian at the elements (projected metres per true
    metre); with it the implied metric is taken back to true east/north metres first, so the sizes
    are true metres like the metric's. Without it they are projected metres.
    """
    t = implied_metric(points, triangles)
    flat = np.isnan(t[:, 0])
    t[flat] = [1.0, 0.0, 1.0]  # placeholder, overwritten below
    if jac is not None:
        t = unproject(t, jac)
    h_long, h_short, _ = sizes(t)
    # a triangle flat to round-off: no width, unbounded elongation
    h_long[flat], h_short[flat] = np.inf, 0.0
    r = h_long / np.where(flat, 1.0, h_short)
    r[flat] = np.inf
    return h_long, h_short, r


def _stats(h_perp: np.ndarray, r: np.ndarray) -> dict:
    if len(h_perp) == 0:
        return {"count": 0}
    return {
        "count": int(len(h_perp)),
        "h_perp_min_km": float(h_perp.min() / 1e3),
        "h_perp_p5_km": float(np.percentile(h_perp, 5) / 1e3),
        "r_p90": float(np.percentile(r, 90)),
        "r_p99": float(np.percentile(r, 99)),
    }


def _projected_extent(projector, bbox) -> tuple[float, float, float, float]:
    """x0, x1, y0, y1 (projected m) bounding a lon/lat box, from its densified outline."""
    w, e, s, n = bbox
    t = np.linspace(0.0, 1.0, 33)
    lon = np.concatenate([w + (e - w) * t, np.full_like(t, e), e - (e - w) * t, np.full_like(t, w)])
    lat = np.concatenate([np.full_like(t, s), s + (n - s) * t, np.full_like(t, n), n - (n - s) * t])
    x, y = projector.forward(lon, lat)
    return float(x.min()), float(x.max()), float(y.min()), float(y.max())


def region_table(mesh, metric, regions=REGIONS) -> list[dict]:
    """Realised anisotropy of ``mesh`` on each region's slope beside ``metric``'s own values.

    Elements count when their centroid lies in the box and its depth (from the bathymetry) is in
    the region's band; the metric's values are those of the grid nodes meeting the same test
    (a depth in the band makes them water; a water body dropped from the sea would count too,
    none lies in the default regions).

    Returns
    -------
    list of dict
        One per region: ``name``, ``bbox``, ``depth_m``, ``mesh`` and ``metric`` (each
        ``count``, ``h_perp_min_km``, ``h_perp_p5_km``, ``r_p90``, ``r_p99``).
    """
    pts, tri = mesh.points, mesh.triangles
    g = metric.grid
    cxy = pts[tri].mean(axis=1)
    # Only elements inside a region's projected extent are measured (a fraction of a fine mesh).
    near = np.zeros(len(tri), bool)
    for reg in regions:
        x0, x1, y0, y1 = _projected_extent(g.projector, reg.bbox)
        near |= (cxy[:, 0] >= x0) & (cxy[:, 0] <= x1) & (cxy[:, 1] >= y0) & (cxy[:, 1] <= y1)
    tri, cxy = tri[near], cxy[near]
    cs = metric.at(cxy)
    clon, clat = g.projector.inverse(cxy[:, 0], cxy[:, 1])
    _, h_perp, r = element_sizes(pts, tri, g.sample(cxy)[2])
    grid_m = metric.sizes_on_grid
    glon, glat = g.lonlat
    out = []
    for reg in regions:
        w, e, s, n = reg.bbox
        lo, hi = reg.depth
        sel = (clon >= w) & (clon <= e) & (clat >= s) & (clat <= n) & (cs.depth >= lo) & (cs.depth < hi)
        gsel = (glon >= w) & (glon <= e) & (glat >= s) & (glat <= n) & (g.depth >= lo) & (g.depth < hi)
        out.append({
            "name": reg.name, "bbox": list(reg.bbox), "depth_m": list(reg.depth),
            "mesh": _stats(h_perp[sel], r[sel]),
            "metric": _stats(grid_m.h_perp[gsel], grid_m.anisotropy[gsel]),
        })
    return out
