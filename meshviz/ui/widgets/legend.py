"""Colour bars and the scale bar, painted with QPainter beside the map (screen and exports)."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from qtpy import QtCore, QtGui

from . import colormaps

#: Width of one colour-bar column (title, strip, labels), logical pixels.
COLUMN = 84


def ticks(lo: float, hi: float, log: bool, most: int = 6) -> list[float]:
    """Tick values inside [lo, hi]: 1-2-5 steps (linear) or 1-2-5 × 10^k (log)."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return [lo]
    if log and lo > 0:
        out = []
        for mult in ((1,), (1, 3), (1, 2, 5), (1, 2, 3, 5, 7)):
            out = [m * 10.0**k for k in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
                   for m in mult if lo <= m * 10.0**k <= hi]
            if len(out) >= 3:
                break
        while len(out) > most:
            out = out[::2]
        return out or [lo, hi]
    raw = (hi - lo) / max(most - 1, 1)
    mag = 10.0 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    first = math.ceil(lo / step - 1e-9) * step
    return [first + i * step for i in range(int((hi - first) / step + 1e-9) + 1)]


def paint_colour_bar(p: QtGui.QPainter, rect: QtCore.QRectF, legend) -> None:
    """A vertical colour bar of ``legend`` (:class:`~meshviz.ui.layers.base.Legend`) in ``rect``:
    the title rotated along the left, the strip, tick labels on the right."""
    lo, hi = legend.clim
    fm = QtGui.QFontMetricsF(p.font())
    title_w = fm.height() + 2
    swatches = getattr(legend, "swatches", ())
    below = len(swatches) * (fm.height() + 3)
    strip = QtCore.QRectF(rect.left() + title_w + 2, rect.top() + fm.height() / 2,
                          12, rect.height() - fm.height() - below)
    for i, (label, rgb) in enumerate(swatches):  # colours off the strip: land, no data
        y = strip.bottom() + fm.height() / 2 + 4 + i * (fm.height() + 3)
        box = QtCore.QRectF(strip.left(), y, 12, fm.height() - 2)
        p.setPen(QtGui.QPen(QtGui.QColor("black"), 0.8))
        p.setBrush(QtGui.QColor.fromRgbF(*rgb))
        p.drawRect(box)
        p.drawText(QtCore.QRectF(box.right() + 5, y - 1, rect.right() - box.right() - 5, fm.height()),
                   QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter, label)
    p.drawImage(strip, _strip_image(legend.cmap))  # the colormap, lo at the bottom
    p.setPen(QtGui.QPen(QtGui.QColor("black"), 0.8))
    p.setBrush(QtCore.Qt.NoBrush)
    p.drawRect(strip)

    def ypos(v):
        if legend.log and lo > 0:
            f = (math.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))
        else:
            f = (v - lo) / (hi - lo) if hi > lo else 0.0
        return strip.bottom() - f * strip.height()

    for v in ticks(lo, hi, legend.log):
        y = ypos(v)
        p.drawLine(QtCore.QPointF(strip.right(), y), QtCore.QPointF(strip.right() + 3, y))
        p.drawText(QtCore.QRectF(strip.right() + 5, y - fm.height() / 2, rect.right() - strip.right() - 5,
                                 fm.height()), QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter,
                   legend.fmt.format(v))
    p.save()
    p.translate(rect.left() + fm.ascent() * 0.9, strip.center().y())
    p.rotate(-90)
    p.drawText(QtCore.QRectF(-strip.height() / 2, -fm.ascent(), strip.height(), fm.height()),
               QtCore.Qt.AlignCenter, fm.elidedText(legend.title, QtCore.Qt.ElideRight, strip.height()))
    p.restore()


@lru_cache(maxsize=32)
def _strip_image(cmap: str) -> QtGui.QImage:
    """A 1 × 256 image of the colormap, its first colour at the bottom (drawn stretched)."""
    t = np.ascontiguousarray(colormaps.table(cmap)[::-1, :3])
    img = QtGui.QImage(t.data, 1, len(t), 3, QtGui.QImage.Format_RGB888)
    return img.copy()  # own the pixels


def nice_length(km: float) -> float:
    """The largest 1-2-5 × 10^k length ≤ ``km``."""
    if not (km > 0 and math.isfinite(km)):
        return 0.0
    mag = 10.0 ** math.floor(math.log10(km))
    return max(m * mag for m in (1, 2, 5) if m * mag <= km * (1 + 1e-9))


def paint_scale_bar(p: QtGui.QPainter, origin: QtCore.QPointF, km: float, px: float) -> None:
    """A scale bar ``px`` pixels long labelled ``km`` (true kilometres), from ``origin`` (left end)."""
    if px <= 0:
        return
    fm = QtGui.QFontMetricsF(p.font())
    x0, y = origin.x(), origin.y()
    half = px / 2
    p.setPen(QtGui.QPen(QtGui.QColor("black"), 1.0))
    p.fillRect(QtCore.QRectF(x0, y, half, 5), QtGui.QColor("black"))
    p.fillRect(QtCore.QRectF(x0 + half, y, half, 5), QtGui.QColor("white"))
    p.drawRect(QtCore.QRectF(x0, y, px, 5))
    text = f"{km:g} km"
    p.drawText(QtCore.QRectF(x0 + px + 6, y - fm.height() / 2 + 2.5, fm.horizontalAdvance(text) + 4,
                             fm.height()), QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter, text)


def scale_bar_length(view_width_km: float, view_width_px: float, k: float,
                     fraction: float = 0.22) -> tuple[float, float]:
    """(true km, pixels) of a scale bar about ``fraction`` of the view wide; ``k`` is the point
    scale factor at the view centre (projected km per true km)."""
    if view_width_km <= 0 or view_width_px <= 0:
        return 0.0, 0.0
    true_km = nice_length(fraction * view_width_km / k)
    return true_km, true_km * k * view_width_px / view_width_km
