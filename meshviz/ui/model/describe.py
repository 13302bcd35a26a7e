"""Describe what is under a point of the map: the picked element (its gauges and metric) and the
cursor readout (lon/lat, depth, h∥, h⊥, r, β).

The element under a point is found by :class:`meshviz.ui.model.locator.TriangleLocator`, built with the
mesh's geometry (:mod:`meshviz.ui.model.geometry`)."""

from __future__ import annotations

import numpy as np

from .geometry import gauges_of


def element_info(result, element: int) -> dict:
    """β_e, metric edge lengths b_i, γ of its edges (the gauges the explorer shows) and the
    metric at the centroid."""
    q = gauges_of(result)
    m = result.mesh
    ee = q.element_edges[element]
    centroid = m.points[m.triangles[element]].mean(axis=0)
    s = result.metric.at(centroid[None, :])
    lon, lat = result.prepared.projector.inverse(np.array([centroid[0]]), np.array([centroid[1]]))
    return {
        "element": int(element),
        "vertices": m.triangles[element].tolist(),
        "beta": float(q.beta[element]),
        "b": q.lengths[ee].tolist(),
        "gamma": q.gamma[ee].tolist(),
        "centroid_xy": centroid.tolist(),
        "lonlat": (float(lon[0]), float(lat[0])),
        "depth": float(s.depth[0]),
        "h_par": float(s.h_par[0]),
        "h_perp": float(s.h_perp[0]),
    }


def lonlat_text(lon: float, lat: float) -> str:
    """'9.031°W 57.000°N': degrees with the hemisphere's letter (as the readout and the element
    panel both print a position)."""
    return f"{abs(lon):.3f}°{'E' if lon >= 0 else 'W'} {abs(lat):.3f}°{'N' if lat >= 0 else 'S'}"


def format_info(info: dict) -> str:
    b = ", ".join(f"{v:.3f}" for v in info["b"])
    g = ", ".join(f"{v:.3f}" for v in info["gamma"])
    return (f"<b>element {info['element']}</b> (vertices {info['vertices']})<br>"
            f"centroid {lonlat_text(*info['lonlat'])}<br>"
            f"β_e = <b>{info['beta']:.3f}</b><br>"
            f"metric edge lengths b_i: {b}<br>"
            f"γ of its edges: {g}<br>"
            f"depth D = {info['depth']:.1f} m<br>"
            f"h_par = {info['h_par'] / 1e3:.2f} km, h_perp = {info['h_perp'] / 1e3:.2f} km"
            + (f"<br>time step Δt_e = {info['dt']:.3g} s (Courant 1)" if "dt" in info else ""))


def readout(prepared, metric, geometry, x: float, y: float) -> dict | None:
    """What is under the point (x, y) projected metres: lon, lat, the metric's depth, h∥, h⊥ and
    r there (the same :meth:`Metric.at` the mesher samples), and β_e of the element of
    ``geometry`` containing it (None outside the mesh or without one). None off the grid."""
    g = prepared.grid
    if not (g.x[0] <= x <= g.x[-1] and g.y[0] <= y <= g.y[-1]):
        return None
    lon, lat = prepared.projector.inverse(np.array([x]), np.array([y]))
    out = {"lon": float(lon[0]), "lat": float(lat[0]), "depth": None, "h_par": None,
           "h_perp": None, "r": None, "beta": None, "element": None}
    if metric is not None:
        s = metric.at(np.array([[x, y]]))
        out.update(depth=float(s.depth[0]), h_par=float(s.h_par[0]), h_perp=float(s.h_perp[0]),
                   r=float(s.h_par[0] / s.h_perp[0]))
    if geometry is not None:
        e = geometry.locator.locate((x, y))
        if e is not None:
            out.update(element=int(e), beta=float(gauges_of(geometry.result).beta[e]))
    return out


def format_readout(r: dict | None) -> str:
    """One status-bar line for :func:`readout`."""
    if r is None:
        return ""
    parts = [lonlat_text(r["lon"], r["lat"])]
    if r["depth"] is not None:
        if r["depth"] <= 0:
            parts.append("land")
        else:
            parts.append(f"D {r['depth']:.0f} m")
            parts.append(f"h∥ {r['h_par'] / 1e3:.2f} km  h⊥ {r['h_perp'] / 1e3:.2f} km  r {r['r']:.2f}")
    if r["beta"] is not None:
        parts.append(f"β {r['beta']:.3f}")
    return "   ".join(parts)
