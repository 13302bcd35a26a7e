"""A lon/lat graticule for a projected plan view: line spacing, polylines and edge labels.

Pure numpy + the core's :class:`~meshviz.core.projection.Projector` (no Qt, no VTK). The step is
chosen so that a handful of meridians and parallels cross the view; lines are computed for the
view grown by one view on every side (clipped to the data), so panning shows whole lines, and
labelled where they cross the bottom (meridians) and left (parallels) edges of the view.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Candidate spacings, degrees.
STEPS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
SAMPLES = 64  #: points per line


@dataclass(frozen=True)
class GraticuleLine:
    """One meridian (``kind`` "lon") or parallel ("lat") at ``value`` degrees; ``xy`` (k, 2) m."""

    kind: str
    value: float
    xy: np.ndarray


def choose_step(span: float, most: int = 7) -> float:
    """The smallest step of :data:`STEPS` giving at most ``most`` lines over ``span`` degrees."""
    for s in STEPS:
        if span / s <= most:
            return s
    return STEPS[-1]


def view_lonlat(projector, box_m) -> tuple[float, float, float, float]:
    """(west, east, south, north) degrees covering the projected box (its outline sampled)."""
    from .cameras import outline

    lon, lat = projector.inverse(*outline(box_m, 17))
    ok = np.isfinite(lon) & np.isfinite(lat)
    if not ok.any():
        return (-180.0, 180.0, -90.0, 90.0)
    return (float(lon[ok].min()), float(lon[ok].max()), float(lat[ok].min()), float(lat[ok].max()))


def lines(projector, lonlat_box, step: float) -> list[GraticuleLine]:
    """Meridians and parallels every ``step`` degrees inside ``lonlat_box`` (W, E, S, N)."""
    w, e, s, n = lonlat_box
    out = []
    t = np.linspace(0.0, 1.0, SAMPLES)
    for lon in np.arange(np.ceil(w / step) * step, e + 1e-9, step):
        lat = s + (n - s) * t
        x, y = projector.forward(np.full_like(lat, lon), lat)
        out.append(GraticuleLine("lon", float(round(lon, 6)), np.column_stack([x, y])))
    for lat in np.arange(np.ceil(s / step) * step, n + 1e-9, step):
        lon = w + (e - w) * t
        x, y = projector.forward(lon, np.full_like(lon, lat))
        out.append(GraticuleLine("lat", float(round(lat, 6)), np.column_stack([x, y])))
    return [g for g in out if np.isfinite(g.xy).all()]


def label(kind: str, value: float) -> str:
    """'10°W', '0°', '57.5°N'."""
    v = round(value, 6)
    hemi = ("E" if v > 0 else "W" if v < 0 else "") if kind == "lon" else ("N" if v > 0 else "S" if v < 0 else "")
    return f"{abs(v):g}°{hemi}"


def edge_labels(glines, box_m) -> list[tuple[str, float, str]]:
    """(edge, fraction along it, text): meridians on the bottom edge, parallels on the left.

    The fraction runs from the left (bottom) end of the edge, 0..1.
    """
    x0, x1, y0, y1 = box_m
    out = []
    for g in glines:
        xs, ys = g.xy[:, 0], g.xy[:, 1]
        if g.kind == "lon":
            pos, along, lo, hi, edge, target = ys, xs, x0, x1, "bottom", y0
        else:
            pos, along, lo, hi, edge, target = xs, ys, y0, y1, "left", x0
        d = pos - target
        cross = np.nonzero((d[:-1] <= 0) & (d[1:] > 0) | (d[:-1] > 0) & (d[1:] <= 0))[0]
        if cross.size == 0:
            continue
        i = cross[0]
        f = d[i] / (d[i] - d[i + 1])
        a = along[i] + f * (along[i + 1] - along[i])
        if lo <= a <= hi:
            out.append((edge, float((a - lo) / (hi - lo)), label(g.kind, g.value)))
    return out
