"""A lon/lat graticule for a projected plan view: line spacing, polylines and edge labels.

Pure numpy + the core's :class:`~meshviz.core.geo.projection.Projector` (no Qt, no VTK). The spacing
is chosen from the view, per axis: the smallest step of :data:`STEPS` (whole degrees, then
minutes of arc) that keeps the labels along that edge at least :data:`LABEL_PIXELS` apart. Lines
are computed for the view grown by one view on every side (clipped to the globe), so panning
shows whole lines, and labelled where they cross the four edges of the view: meridians at the
bottom and top, parallels on the left and right, in degrees (and minutes when the step is less
than a degree).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Candidate spacings, degrees: 1′, 2′, 5′, 10′, 15′, 20′, 30′, then whole degrees.
STEPS = (1 / 60, 2 / 60, 5 / 60, 10 / 60, 15 / 60, 20 / 60, 30 / 60, 1.0, 2.0, 5.0, 10.0, 20.0)
SAMPLES = 64  #: points per line
#: The least distance between two labels along an edge, pixels: meridian labels ("10°30′W") are
#: wider than parallel labels are tall.
LABEL_PIXELS = {"lon": 60.0, "lat": 60.0}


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


def view_steps(projector, box_m, pixels) -> tuple[float, float]:
    """(lon step, lat step), degrees, for the projected view ``box_m`` (x0, x1, y0, y1) shown on
    ``pixels`` (w, h): each the smallest step whose lines cross the view's middle line at least
    :data:`LABEL_PIXELS` apart on screen."""
    x0, x1, y0, y1 = box_m
    w, h = max(pixels[0], 1), max(pixels[1], 1)
    t = np.linspace(0.0, 1.0, 33)
    # the degrees spanned along the horizontal and vertical middle lines of the view
    lon, _ = projector.inverse(x0 + (x1 - x0) * t, np.full_like(t, 0.5 * (y0 + y1)))
    _, lat = projector.inverse(np.full_like(t, 0.5 * (x0 + x1)), y0 + (y1 - y0) * t)
    lon_span = float(np.nanmax(lon) - np.nanmin(lon)) if np.isfinite(lon).any() else 360.0
    lat_span = float(np.nanmax(lat) - np.nanmin(lat)) if np.isfinite(lat).any() else 180.0
    most_lon = max(2, int(w / LABEL_PIXELS["lon"]))
    most_lat = max(2, int(h / LABEL_PIXELS["lat"]))
    return choose_step(lon_span, most_lon), choose_step(lat_span, most_lat)


def _values(lo: float, hi: float, step: float) -> np.ndarray:
    # whole multiples of the step, found in minutes of arc so that 57.5 is not 57.4999…
    k = np.arange(np.ceil(lo / step - 1e-9), np.floor(hi / step + 1e-9) + 1)
    return np.round(k * step * 60.0, 6) / 60.0


def lines(projector, lonlat_box, step) -> list[GraticuleLine]:
    """Meridians and parallels inside ``lonlat_box`` (W, E, S, N): every ``step`` degrees, or
    ``(lon_step, lat_step)``."""
    lon_step, lat_step = (step, step) if np.isscalar(step) else step
    w, e, s, n = lonlat_box
    out = []
    t = np.linspace(0.0, 1.0, SAMPLES)
    for lon in _values(w, e, lon_step):
        lat = s + (n - s) * t
        x, y = projector.forward(np.full_like(lat, lon), lat)
        out.append(GraticuleLine("lon", float(lon), np.column_stack([x, y])))
    for lat in _values(s, n, lat_step):
        lon = w + (e - w) * t
        x, y = projector.forward(lon, np.full_like(lon, lat))
        out.append(GraticuleLine("lat", float(lat), np.column_stack([x, y])))
    return [g for g in out if np.isfinite(g.xy).all()]


def label(kind: str, value: float) -> str:
    """'10°W', '0°', '57°N'; off whole degrees, degrees and minutes: '57°30′N', '3°05′W'."""
    minutes = int(round(abs(value) * 60.0))
    deg, mins = divmod(minutes, 60)
    if minutes == 0:
        hemi = ""
    elif kind == "lon":
        hemi = "E" if value > 0 else "W"
    else:
        hemi = "N" if value > 0 else "S"
    return f"{deg}°{hemi}" if mins == 0 else f"{deg}°{mins:02d}′{hemi}"


#: Where each kind of line is labelled: (edge, coordinate crossed: 0 x / 1 y, at its low (0) or
#: high (1) end of the box).
EDGES = {"lon": (("bottom", 1, 0), ("top", 1, 1)), "lat": (("left", 0, 0), ("right", 0, 1))}


def edge_labels(glines, box_m) -> list[tuple[str, float, str]]:
    """(edge, fraction along it, text): meridians on the bottom and top edges, parallels on the
    left and right.

    The fraction runs from the left (bottom) end of the edge, 0..1.
    """
    out = []
    for g in glines:
        for edge, axis, end in EDGES[g.kind]:
            pos, along = g.xy[:, axis], g.xy[:, 1 - axis]
            lo, hi = (box_m[0], box_m[1]) if axis == 1 else (box_m[2], box_m[3])
            target = box_m[2 + end] if axis == 1 else box_m[end]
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
