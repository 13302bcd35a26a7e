"""The map view inside a frame that reads like a chart: graticule labels on four sides, a north
arrow, colour bars, the scale bar, a banner (and a caption on export).

The VTK view (a pyvistaqt ``QtInteractor``) sits inside margins that this widget paints with
QPainter: meridian labels under and over the map, parallel labels on its left and right, the
scale bar (true km at the view centre) under the labels, and the colour bars of the visible
layers in two columns on the right — outside the data, so nothing covers the map. Over the map
itself a transparent overlay (:class:`MapOverlay`) paints the north arrow (true north at the
view centre, which a transverse Mercator map turns away from the screen's up) and the banner.

The view keeps the aspect of the box its camera frames (:meth:`MapFrame.set_aspect`), so the map
fills its frame in every camera and the spare room of the window is margin, outside the frame.

An export (:meth:`MapFrame.render_image`) paints the same decorations at any magnification over
the VTK view rendered at that scale, so a 4× PNG has the same layout as the screen, with an
optional caption line below; it is cut to the frame and its labels.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass, field

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from .legend import COLUMN, paint_colour_bar, paint_scale_bar

#: Margins around the map, logical pixels: labels left / right / over, labels and the scale bar
#: under, and one or two columns of colour bars beside the right labels (:meth:`MapFrame.right`).
LEFT, TOP, BOTTOM = 54, 20, 44
LABELS_RIGHT = 50
FONT_PX = 11
MAX_BARS = 4
#: The north arrow: its length and its distance from the map's top-right corner, pixels.
ARROW_PX, ARROW_INSET = 34, 14


@dataclass
class Decorations:
    """What is painted around and over the map.

    Attributes
    ----------
    labels : list of (edge, fraction, text)
        Graticule labels, ``edge`` "bottom", "top", "left" or "right"
        (:func:`meshviz.ui.model.lonlatlines.edge_labels`).
    legends : list of Legend
        Colour bars, at most :data:`MAX_BARS` (two per column of the frame).
    scale_km, scale_px : float
        Scale bar: true length and length on screen (0: none).
    banner : str or None
        A line across the top of the map: what is loading, or the parameters a stale mesh was
        made with.
    banner_kind : {"info", "stale"}
        Its style (stale: amber).
    north : float or None
        Direction of true north at the view centre, radians clockwise from the screen's up
        (None: no arrow).
    """

    labels: list = field(default_factory=list)
    legends: list = field(default_factory=list)
    scale_km: float = 0.0
    scale_px: float = 0.0
    banner: str | None = None
    banner_kind: str = "info"
    north: float | None = None


def frame_font() -> QtGui.QFont:
    f = QtGui.QFont()
    f.setPixelSize(FONT_PX)
    return f


class MapFrame(QtWidgets.QWidget):
    """A QtInteractor with painted margins; ``provider()`` returns the :class:`Decorations`."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setAutoFillBackground(False)
        self.aspect: float | None = None  #: width / height the map keeps (None: any)
        self.columns = 1  #: columns of colour bars: 1 (up to two bars, stacked) or 2
        #: The VTK view (a pyvistaqt QtInteractor), once :meth:`build_view` made it.
        self.plotter = None
        self.provider = lambda: Decorations()
        self.overlay = MapOverlay(self)
        self._importer: threading.Thread | None = None
        self._place()

    # -- the VTK view, made after the window is on screen ------------------------------------------
    def prefetch(self) -> None:
        """Import pyvista / VTK on a thread (most of a window's start: docs/performance.md), so
        the window can be on screen and the bathymetry loading meanwhile; :meth:`build_view` then
        only creates the view."""
        if self._importer is None and self.plotter is None:
            self._importer = threading.Thread(target=_import_view, name="meshviz-import-vtk", daemon=True)
            self._importer.start()

    def view_imported(self) -> bool:
        return self._importer is None or not self._importer.is_alive()

    def build_view(self):
        """Create the VTK view (GUI thread; waits for :meth:`prefetch`'s import first)."""
        if self.plotter is None:
            if self._importer is not None:
                self._importer.join()
            from pyvistaqt import QtInteractor

            self.plotter = QtInteractor(self, auto_update=False, multi_samples=0)
            self.plotter.ren_win.AddObserver("EndEvent", lambda *a: self.refresh())
            self.plotter.setVisible(True)
            self._place()
        return self.plotter

    def refresh(self) -> None:
        """Repaint the margins and the overlay (after a render or a change of decorations)."""
        self.update()
        self.overlay.update()

    # -- layout ------------------------------------------------------------------------------------
    def set_aspect(self, aspect: float | None) -> None:
        """Give the map the width / height ``aspect`` inside the room there is (None: all of
        it); the map is resized now, so a camera set next frames the right shape."""
        self.aspect = aspect if aspect is None or (math.isfinite(aspect) and aspect > 0) else None
        self._place()

    def set_columns(self, columns: int) -> None:
        """Room for one or two columns of colour bars (the map takes the rest)."""
        columns = 2 if columns > 1 else 1
        if columns != self.columns:
            self.columns = columns
            self._place()

    @property
    def right(self) -> int:
        """The right margin: the parallels' labels and the colour bars."""
        return LABELS_RIGHT + self.columns * COLUMN + 8

    def room(self) -> QtCore.QRect:
        """The widget less the margins: the most the map can take."""
        return QtCore.QRect(LEFT, TOP, max(self.width() - LEFT - self.right, 16),
                            max(self.height() - TOP - BOTTOM, 16))

    def room_aspect(self) -> float:
        r = self.room()
        return r.width() / r.height()

    def map_area(self) -> QtCore.QRect:
        """Where the map goes: :meth:`room` at :attr:`aspect`, centred."""
        room = self.room()
        if self.aspect is None:
            return room
        w, h = room.width(), room.height()
        if w / h > self.aspect:
            w = max(int(round(h * self.aspect)), 16)
        else:
            h = max(int(round(w / self.aspect)), 16)
        x = room.left() + (room.width() - w) // 2
        y = room.top() + (room.height() - h) // 2
        return QtCore.QRect(x, y, w, h)

    def _place(self) -> None:
        r = self.map_area()
        if self.plotter is not None and self.plotter.geometry() != r:
            self.plotter.setGeometry(r)
        self.overlay.setGeometry(r)
        self.overlay.raise_()
        self.refresh()

    def resizeEvent(self, event):  # noqa: N802 (Qt API)
        super().resizeEvent(event)
        self._place()

    def map_rect(self) -> QtCore.QRectF:
        return QtCore.QRectF(self.plotter.geometry() if self.plotter is not None else self.map_area())

    def export_map_rect(self) -> QtCore.QRectF:
        """The map's place in an export at 1× (:meth:`render_image` is cut to :meth:`used_rect`)."""
        u = self.used_rect()
        return self.map_rect().translated(-u.left(), -u.top())

    def used_rect(self) -> QtCore.QRect:
        """The map with its margins: what an export shows."""
        r = self.map_rect().toRect()
        return QtCore.QRect(r.left() - LEFT, r.top() - TOP, r.width() + LEFT + self.right,
                            r.height() + TOP + BOTTOM).intersected(self.rect())

    # -- painting ----------------------------------------------------------------------------------
    def paintEvent(self, event):  # noqa: N802 (Qt API)
        p = QtGui.QPainter(self)
        try:
            p.fillRect(self.rect(), QtGui.QColor("white"))
            self.paint_decorations(p, self.provider())
        finally:
            p.end()

    def paint_decorations(self, p: QtGui.QPainter, deco: Decorations) -> None:
        """Labels, scale bar and colour bars around :meth:`map_rect` (logical pixels)."""
        p.setFont(frame_font())
        p.setRenderHint(QtGui.QPainter.Antialiasing, True)
        p.setRenderHint(QtGui.QPainter.TextAntialiasing, True)
        fm = QtGui.QFontMetricsF(p.font())
        r = self.map_rect()
        p.setPen(QtGui.QPen(QtGui.QColor("black"), 1.0))
        p.setBrush(QtCore.Qt.NoBrush)
        p.drawRect(r.adjusted(-0.5, -0.5, 0.5, 0.5))
        _paint_labels(p, fm, r, deco.labels)
        if deco.scale_px > 0:
            paint_scale_bar(p, QtCore.QPointF(r.left(), r.bottom() + 4 + fm.height() + 6),
                            deco.scale_km, deco.scale_px)
        legends = deco.legends[:2 * self.columns]
        if legends:
            rows = min(len(legends), 2) if self.columns == 1 else (1 if len(legends) <= 2 else 2)
            h = r.height() / rows
            for i, lg in enumerate(legends):
                col, row = (0, i) if self.columns == 1 else (i, 0) if rows == 1 else (i // 2, i % 2)
                cell = QtCore.QRectF(r.right() + LABELS_RIGHT + 8 + col * COLUMN,
                                     r.top() + row * h + 4, COLUMN - 4, h - 8)
                paint_colour_bar(p, cell, lg)

    # -- export ------------------------------------------------------------------------------------
    def render_image(self, map_image: np.ndarray, scale: int = 1, caption: str | None = None) -> QtGui.QImage:
        """The frame as an image at ``scale``× with ``map_image`` (h, w, 3) — the VTK view
        rendered at that scale — in the map's place, and ``caption`` wrapped below; cut to
        :meth:`used_rect`."""
        s = int(scale)
        used = self.used_rect()
        w, h = used.width(), used.height()
        font = frame_font()
        cap_h = 0
        if caption:
            fm = QtGui.QFontMetricsF(font)
            box = fm.boundingRect(QtCore.QRectF(0, 0, w - 16, 1e4), QtCore.Qt.TextWordWrap, caption)
            cap_h = int(np.ceil(box.height())) + 8
        img = QtGui.QImage(w * s, (h + cap_h) * s, QtGui.QImage.Format_RGB888)
        img.fill(QtGui.QColor("white"))
        m = np.ascontiguousarray(map_image[..., :3], dtype=np.uint8)
        qmap = QtGui.QImage(m.data, m.shape[1], m.shape[0], 3 * m.shape[1], QtGui.QImage.Format_RGB888)
        p = QtGui.QPainter(img)
        try:
            p.scale(s, s)
            p.translate(-used.left(), -used.top())
            r = self.map_rect()
            p.drawImage(r, qmap)
            deco = self.provider()
            self.paint_decorations(p, deco)
            p.save()
            p.translate(r.topLeft())
            paint_overlay(p, QtCore.QRectF(0, 0, r.width(), r.height()), deco)
            p.restore()
            if caption:
                p.setFont(font)
                p.setPen(QtGui.QColor("black"))
                p.drawText(QtCore.QRectF(used.left() + 8, used.top() + h + 2, w - 16, cap_h - 4),
                           QtCore.Qt.TextWordWrap | QtCore.Qt.AlignLeft | QtCore.Qt.AlignTop, caption)
        finally:
            p.end()
        return img


def _import_view() -> None:
    import pyvistaqt  # noqa: F401 (pyvista, vtk, matplotlib with it)


def _paint_labels(p: QtGui.QPainter, fm: QtGui.QFontMetricsF, r: QtCore.QRectF, labels) -> None:
    """Graticule labels with their ticks on the four edges of ``r``; a label that would overlap
    the previous one on its edge is left out."""
    last = {"bottom": -1e9, "top": -1e9, "left": 1e9, "right": 1e9}
    for edge, frac, text in sorted(labels, key=lambda t: (t[0], t[1])):
        w = fm.horizontalAdvance(text)
        if edge in ("bottom", "top"):
            x = r.left() + frac * r.width()
            if x - w / 2 < last[edge] + 4:
                continue
            if edge == "bottom":
                p.drawLine(QtCore.QPointF(x, r.bottom()), QtCore.QPointF(x, r.bottom() + 4))
                box = QtCore.QRectF(x - w / 2 - 2, r.bottom() + 4, w + 4, fm.height())
            else:
                p.drawLine(QtCore.QPointF(x, r.top() - 4), QtCore.QPointF(x, r.top()))
                box = QtCore.QRectF(x - w / 2 - 2, r.top() - 4 - fm.height(), w + 4, fm.height())
            p.drawText(box, QtCore.Qt.AlignCenter, text)
            last[edge] = x + w / 2
        else:
            y = r.bottom() - frac * r.height()
            if last[edge] != 1e9 and y + fm.height() / 2 > last[edge] - 2:
                continue
            if edge == "left":
                p.drawLine(QtCore.QPointF(r.left() - 4, y), QtCore.QPointF(r.left(), y))
                box = QtCore.QRectF(r.left() - LEFT, y - fm.height() / 2, LEFT - 6, fm.height())
                align = QtCore.Qt.AlignRight | QtCore.Qt.AlignVCenter
            else:
                p.drawLine(QtCore.QPointF(r.right(), y), QtCore.QPointF(r.right() + 4, y))
                box = QtCore.QRectF(r.right() + 6, y - fm.height() / 2, LABELS_RIGHT - 6, fm.height())
                align = QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter
            p.drawText(box, align, text)
            last[edge] = y - fm.height() / 2


class MapOverlay(QtWidgets.QWidget):
    """A transparent widget over the VTK view, painting :func:`paint_overlay` (the VTK view is a
    QOpenGLWidget, which Qt composites under its siblings)."""

    def __init__(self, frame: MapFrame):
        super().__init__(frame)
        self.frame = frame
        self.setAttribute(QtCore.Qt.WA_TransparentForMouseEvents)
        self.setAttribute(QtCore.Qt.WA_NoSystemBackground)
        self.setAttribute(QtCore.Qt.WA_TranslucentBackground)

    def paintEvent(self, event):  # noqa: N802 (Qt API)
        p = QtGui.QPainter(self)
        try:
            paint_overlay(p, QtCore.QRectF(self.rect()), self.frame.provider())
        finally:
            p.end()


BANNER_STYLES = {"info": ("#ffffff", "#333333"), "stale": ("#fff1c2", "#8a5a00")}


def arrow_points(r: QtCore.QRectF, north: float) -> tuple[QtCore.QPointF, QtCore.QPointF]:
    """(tail, tip) of the north arrow in ``r``: :data:`ARROW_PX` long, turned ``north`` radians
    clockwise from up, about a centre near the top-right corner."""
    c = QtCore.QPointF(r.right() - ARROW_INSET - ARROW_PX / 2, r.top() + ARROW_INSET + ARROW_PX / 2 + 10)
    dx, dy = math.sin(north) * ARROW_PX / 2, -math.cos(north) * ARROW_PX / 2
    return QtCore.QPointF(c.x() - dx, c.y() - dy), QtCore.QPointF(c.x() + dx, c.y() + dy)


def paint_overlay(p: QtGui.QPainter, r: QtCore.QRectF, deco: Decorations) -> None:
    """What is painted over the map itself in ``r`` (logical pixels): the north arrow and the
    banner."""
    p.setFont(frame_font())
    p.setRenderHint(QtGui.QPainter.Antialiasing, True)
    p.setRenderHint(QtGui.QPainter.TextAntialiasing, True)
    fm = QtGui.QFontMetricsF(p.font())
    if deco.north is not None and math.isfinite(deco.north):
        tail, tip = arrow_points(r, deco.north)
        ux, uy = (tip.x() - tail.x()) / ARROW_PX, (tip.y() - tail.y()) / ARROW_PX
        head = [tip, QtCore.QPointF(tip.x() - 9 * ux + 5 * uy, tip.y() - 9 * uy - 5 * ux),
                QtCore.QPointF(tip.x() - 9 * ux - 5 * uy, tip.y() - 9 * uy + 5 * ux)]
        halo = QtGui.QPen(QtGui.QColor(255, 255, 255, 220), 5.0)
        halo.setCapStyle(QtCore.Qt.RoundCap)
        p.setPen(halo)  # readable over dark water
        p.drawLine(tail, tip)
        p.setPen(QtGui.QPen(QtGui.QColor("black"), 2.0))
        p.drawLine(tail, tip)
        p.setBrush(QtGui.QColor("black"))
        p.drawPolygon(QtGui.QPolygonF(head))
        n_at = QtCore.QPointF(tip.x() + 9 * ux, tip.y() + 9 * uy)
        box = QtCore.QRectF(n_at.x() - 8, n_at.y() - fm.height() / 2, 16, fm.height())
        p.setPen(QtCore.Qt.NoPen)
        p.setBrush(QtGui.QColor(255, 255, 255, 200))
        p.drawEllipse(box.center(), 6.5, 6.5)
        p.setPen(QtGui.QColor("black"))
        p.drawText(box, QtCore.Qt.AlignCenter, "N")
    if deco.banner:
        fill, ink = BANNER_STYLES.get(deco.banner_kind, BANNER_STYLES["info"])
        width = min(r.width() - 2 * (ARROW_INSET + ARROW_PX + 8), fm.horizontalAdvance(deco.banner) + 16)
        width = max(width, min(r.width() - 16, 160))
        box = fm.boundingRect(QtCore.QRectF(0, 0, width - 12, 1e4), QtCore.Qt.TextWordWrap, deco.banner)
        rect = QtCore.QRectF(r.center().x() - width / 2, r.top() + 6, width, box.height() + 8)
        p.setPen(QtGui.QPen(QtGui.QColor(ink), 1.0))
        p.setBrush(QtGui.QColor(fill))
        p.drawRoundedRect(rect, 3, 3)
        p.drawText(rect.adjusted(6, 4, -6, -4), QtCore.Qt.TextWordWrap | QtCore.Qt.AlignCenter, deco.banner)
