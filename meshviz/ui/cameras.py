"""Named camera bookmarks (``--camera``) as lon/lat boxes, and zoom-to-box for a plan view."""

from __future__ import annotations

import numpy as np

from meshviz.core.geo.projection import box_outline as outline  # noqa: F401  (callers of ui.cameras)
from meshviz.core.geo.projection import lonlat_box_to_xy

from ..bookmarks import BOOKMARKS  # noqa: F401  (re-exported: the names live with the command line's)
from . import KM


def bookmark_box(name: str, prepared) -> tuple[float, float, float, float]:
    """Projected box (metres) of a bookmark; ``full`` is the bounding box of the sea rings."""
    if name not in BOOKMARKS:
        raise KeyError(f"unknown camera {name!r} (known: {', '.join(BOOKMARKS)})")
    box = BOOKMARKS[name]
    if box is None:
        xy = np.concatenate([r.xy for r in prepared.sea.rings])
        return float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()), float(xy[:, 1].max())
    return lonlat_box_to_xy(prepared.projector, box)


def fill_box(box_m, margin: float, aspect: float, limit=None) -> tuple[float, float, float, float]:
    """``box_m`` (x0, x1, y0, y1) grown by ``margin`` of its size on every side, then widened or
    heightened about its centre towards the width / height ``aspect``, but not beyond ``limit``
    (x0, x1, y0, y1; the extent of the data). The result may still be narrower (or shorter)
    than ``aspect``: that much the view itself must take the box's shape."""
    x0, x1, y0, y1 = box_m
    w, h = (x1 - x0) * (1 + 2 * margin), (y1 - y0) * (1 + 2 * margin)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    if w <= 0 or h <= 0:
        return tuple(map(float, box_m))
    lx0, lx1, ly0, ly1 = limit if limit is not None else (-np.inf, np.inf, -np.inf, np.inf)
    if w / h < aspect:
        w = max(min(h * aspect, lx1 - lx0), w)
        cx = min(max(cx, lx0 + w / 2), lx1 - w / 2) if w <= lx1 - lx0 else cx
    else:
        h = max(min(w / aspect, ly1 - ly0), h)
        cy = min(max(cy, ly0 + h / 2), ly1 - h / 2) if h <= ly1 - ly0 else cy
    return (cx - w / 2, cx + w / 2, cy - h / 2, cy + h / 2)


def zoom_to_box(plotter, box_m, margin: float = 0.03) -> None:
    """Plan view (z up, parallel projection) framing ``box_m`` (xmin, xmax, ymin, ymax) metres."""
    x0, x1, y0, y1 = (v * KM for v in box_m)
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    w, h = (x1 - x0) * (1 + 2 * margin), (y1 - y0) * (1 + 2 * margin)
    cam = plotter.camera
    cam.SetParallelProjection(True)
    cam.SetFocalPoint(cx, cy, 0.0)
    cam.SetPosition(cx, cy, 10.0 * max(w, h) + 1.0)
    cam.SetViewUp(0.0, 1.0, 0.0)
    width, height = plotter.window_size
    aspect = max(width, 1) / max(height, 1)
    cam.SetParallelScale(max(h / 2.0, w / 2.0 / aspect))
    plotter.renderer.ResetCameraClippingRange()


def view_box(plotter) -> tuple[float, float, float, float]:
    """Currently visible box (xmin, xmax, ymin, ymax) in metres (parallel projection)."""
    cam = plotter.camera
    fx, fy, _ = cam.GetFocalPoint()
    half_h = cam.GetParallelScale()
    width, height = plotter.window_size
    half_w = half_h * max(width, 1) / max(height, 1)
    return ((fx - half_w) / KM, (fx + half_w) / KM, (fy - half_h) / KM, (fy + half_h) / KM)
