"""QPainter histograms of β_e, γ_f, HC_e / s and Δt_e: the mesh shown, with lighter overlays behind it.

The overlay is the previous mesh's histogram, or the A and B meshes of the comparison panel.
The gauges' bins are the core's (:data:`meshviz.core.gauges.quality.HIST_BINS`), so these bars are the
``histogram`` of report.json; HC_e / s (eq. 4 over its target s) is binned on
:data:`meshviz.ui.model.geometry.HC_BINS`, with a line at 1; the time step Δt_e at Courant number 1
(:mod:`meshviz.core.gauges.cfl`) on the log-spaced :data:`meshviz.ui.model.geometry.CFL_BINS`, with a line at
the mesh's dt_max. The values are computed off the GUI
thread (:func:`meshviz.ui.model.geometry.build_geometry`). While the mesh shown was made with other
parameters than the panel's, the panel says so (:meth:`HistogramPanel.set_stale`).
"""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from meshviz.core.gauges.cfl import NEAR_LIMIT
from meshviz.core.gauges.quality import HIST_BINS

from ..model.geometry import CFL_BINS, HC_BINS, gauges_of
from ..model.labels import describe_params


class HistogramWidget(QtWidgets.QWidget):
    """Bars of a normalised distribution over ``bins``; overlays drawn behind in lighter colours.

    ``log``: the bins are log-spaced and the axis is drawn in log10 of the value (each bin as
    wide as the others, ticks at the decades).
    """

    def __init__(self, title: str, colour: str = "#1f6fb4", parent=None, bins=HIST_BINS,
                 marker: float | None = None, log: bool = False):
        super().__init__(parent)
        self.title = title
        self.note = ""  #: appended to the title ("previous parameters")
        self.bins = np.asarray(bins, float)
        self.log = bool(log)
        self.marker = marker  #: a value marked by a vertical line (HC / s = 1, dt_max)
        self.colour = QtGui.QColor(colour)
        self.current: np.ndarray | None = None
        self.previous: np.ndarray | None = None
        self.overlays: list[tuple[str, np.ndarray, QtGui.QColor]] = []
        # small enough for four in the dock without the window outgrowing a 1024 px screen
        self.setMinimumSize(220, 92)

    def set_histogram(self, hist: np.ndarray, keep_previous: bool = True) -> None:
        """Show ``hist`` (normalised, len(HIST_BINS) − 1 bins); the one shown so far becomes the
        light overlay when ``keep_previous``."""
        if keep_previous and self.current is not None:
            self.previous = self.current
        self.current = np.asarray(hist, float)
        self.update()

    def set_overlays(self, overlays) -> None:
        """``[(label, hist, colour)]`` drawn behind the current bars instead of the previous one."""
        self.overlays = [(lab, np.asarray(h, float), QtGui.QColor(c)) for lab, h, c in overlays]
        self.update()

    def clear(self) -> None:
        self.current = self.previous = None
        self.overlays = []
        self.update()

    def heading(self, metrics) -> str:
        """The title with the note when both fit the widget's width, else the title alone (the
        panel's state line above the histograms names what is shown in full), elided if it must."""
        width = self.width() - 4
        text = self.title + (f" — {self.note}" if self.note else "")
        if metrics.horizontalAdvance(text) <= width:
            return text
        return metrics.elidedText(self.title, QtCore.Qt.ElideRight, width)

    def paintEvent(self, event):  # noqa: N802 (Qt API)
        p = QtGui.QPainter(self)
        p.setRenderHint(QtGui.QPainter.Antialiasing, False)
        r = self.rect().adjusted(30, 18, -8, -20)
        p.fillRect(self.rect(), QtGui.QColor("white"))
        p.setPen(QtGui.QColor("black"))
        p.drawText(QtCore.QRectF(0, 0, self.width(), 16), QtCore.Qt.AlignCenter, self.heading(p.fontMetrics()))
        p.drawRect(r)
        if self.overlays:
            behind = [(h, self._light(c), 0.0) for _, h, c in self.overlays]
        elif self.previous is not None:
            behind = [(self.previous, self._light(self.colour), 0.0)]
        else:
            behind = []
        layers = behind + ([(self.current, self.colour, 0.2)] if self.current is not None else [])
        if layers:
            top = max(float(h.max()) for h, _, _ in layers) or 1.0
            n = len(self.bins) - 1
            bw = r.width() / n
            for _k, (h, col, shrink) in enumerate(layers):
                if shrink == 0.0 and len(behind) > 1:  # several overlays: outlines, side by side
                    p.setPen(QtGui.QPen(col.darker(130), 1.5))
                    p.setBrush(QtCore.Qt.NoBrush)
                    pts = [QtCore.QPointF(r.left() + i * bw + dx * bw, r.bottom() - r.height() * v / top)
                           for i, v in enumerate(h) for dx in (0.0, 1.0)]
                    p.drawPolyline(pts)
                    continue
                p.setPen(QtCore.Qt.NoPen)
                p.setBrush(col)
                for i, v in enumerate(h):
                    hh = r.height() * v / top
                    x = r.left() + i * bw + shrink * bw
                    p.drawRect(QtCore.QRectF(x, r.bottom() - hh, bw * (1 - 2 * shrink), hh))
            p.setPen(QtGui.QColor("black"))
            p.drawText(QtCore.QRectF(0, r.top() - 2, 28, 14), QtCore.Qt.AlignRight, f"{top:.1f}")
        if self.marker is not None:
            xm = r.left() + self.axis_fraction(self.marker) * r.width()
            p.setPen(QtGui.QPen(QtGui.QColor("black"), 1.0, QtCore.Qt.DashLine))
            p.drawLine(QtCore.QPointF(xm, r.top()), QtCore.QPointF(xm, r.bottom()))
        p.setPen(QtGui.QColor("black"))
        for v in self.ticks():
            x = r.left() + self.axis_fraction(v) * r.width()
            p.drawText(QtCore.QRectF(x - 15, r.bottom() + 2, 30, 14), QtCore.Qt.AlignCenter,
                       _tick_text(v, self.log))
        x = r.right()
        for lab, _, c in reversed(self.overlays):
            w = p.fontMetrics().horizontalAdvance(lab) + 6
            x -= w
            p.setPen(c.darker(130))
            p.drawText(QtCore.QRectF(x, r.top() + 2, w, 14), QtCore.Qt.AlignCenter, lab)
        p.end()

    def axis_fraction(self, value: float) -> float:
        """Where ``value`` falls along the axis, 0 (first bin's edge) .. 1 (last bin's edge)."""
        lo, hi, v = float(self.bins[0]), float(self.bins[-1]), float(value)
        if self.log:
            lo, hi, v = np.log10(lo), np.log10(hi), np.log10(max(v, 1e-300))
        return float(np.clip((v - lo) / (hi - lo), 0.0, 1.0))

    def ticks(self) -> list[float]:
        """Values labelled under the axis: both ends and the middle, or every decade (log)."""
        lo, hi = float(self.bins[0]), float(self.bins[-1])
        if self.log:
            return [10.0 ** k for k in range(int(np.ceil(np.log10(lo) - 1e-9)),
                                             int(np.floor(np.log10(hi) + 1e-9)) + 1)]
        return [lo + t * (hi - lo) for t in (0.0, 0.5, 1.0)]

    @staticmethod
    def _light(c: QtGui.QColor) -> QtGui.QColor:
        light = QtGui.QColor(c).lighter(170)
        light.setAlpha(150)
        return light


def _tick_text(v: float, log: bool) -> str:
    """A tick label; on a log axis thousands as k (``10k``, not ``10000``, fits a tick's room)."""
    if log and v >= 1000:
        return f"{v / 1000:g}k"
    return f"{v:g}"


class HistogramPanel(QtWidgets.QWidget):
    """β, γ, HC / s and Δt_e histograms and the mesh figures beside them."""

    def __init__(self, parent=None):
        super().__init__(parent)
        lay = QtWidgets.QVBoxLayout(self)
        self.stale = QtWidgets.QLabel("")
        self.stale.setObjectName("histogramStale")
        self.stale.setWordWrap(True)
        self.stale.setStyleSheet("background: #fff1c2; color: #8a5a00; padding: 3px;")
        self.stale.setVisible(False)
        self.beta = HistogramWidget("β_e (eq. 8)", "#1f6fb4")
        self.gamma = HistogramWidget("γ_f (eq. 10)", "#b4441f")
        self.hc = HistogramWidget("HC_e / s (eq. 4)", "#6a3d9a", bins=HC_BINS, marker=1.0)
        self.cfl = HistogramWidget("Δt_e s, Courant 1 (line: Δt_max)", "#b8860b", bins=CFL_BINS, log=True)
        self.stats = QtWidgets.QLabel("no mesh yet")
        self.stats.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
        self.stats.setObjectName("histogramStats")
        self.stats.setWordWrap(True)
        for w in (self.stale, self.beta, self.gamma, self.hc, self.cfl, self.stats):
            lay.addWidget(w)
        lay.addStretch(1)
        self.geometry_shown = None
        self._title = ""
        self._note = ""

    @property
    def widgets(self) -> tuple:
        return (self.beta, self.gamma, self.hc, self.cfl)

    def show_geometry(self, geometry, keep_previous: bool = True, title: str = "") -> None:
        """Histograms and figures of ``geometry`` (:class:`~meshviz.ui.model.geometry.MeshGeometry`)."""
        self.geometry_shown = geometry
        self._title = title
        self.beta.set_histogram(geometry.hist_beta, keep_previous)
        self.gamma.set_histogram(geometry.hist_gamma, keep_previous)
        if geometry.hist_hc is not None:
            self.hc.set_histogram(geometry.hist_hc, keep_previous)
        if geometry.hist_cfl is not None:
            self.cfl.marker = geometry.dt_max
            self.cfl.set_histogram(geometry.hist_cfl, keep_previous)
        self._set_stats(stats_text(geometry.result, self._head(), geometry))

    def _set_stats(self, text: str) -> None:
        # a wrapped QLabel in a dock gets one line's height (clipped): ask for its lines' at this width
        self.stats.setText(text)
        margins = self.layout().contentsMargins()
        width = self.width() - margins.left() - margins.right()
        self.stats.setMinimumHeight(self.stats.heightForWidth(width) if width > 50 else 0)

    def set_state(self, note: str | None, text: str | None = None) -> None:
        """Name what the figures show: ``note`` in a few words ("view mesh, current parameters",
        "previous parameters"; None or "" for the finished mesh of the panel's values) on every
        histogram and the stats, ``text`` (the map's banner) on the state line above them."""
        for w in self.widgets:
            w.note = note or ""
            w.update()
        self.stale.setText(text or "")
        self.stale.setVisible(bool(text))
        self._note = note or ""
        if self.geometry_shown is not None:
            self._set_stats(stats_text(self.geometry_shown.result, self._head(), self.geometry_shown))

    def _head(self) -> str:
        """The stats' first line: the state and the title of what is shown."""
        note = self._note
        if note and self._title:
            return f"{note} ({self._title})"
        return note or self._title

    def set_overlays(self, slots: dict) -> None:
        """A / B overlays: ``{"A": geometry or None, "B": …}``."""
        colours = {"A": "#2a9d3a", "B": "#8a2be2"}
        ob = [(k, g.hist_beta, colours[k]) for k, g in slots.items() if g is not None]
        og = [(k, g.hist_gamma, colours[k]) for k, g in slots.items() if g is not None]
        oh = [(k, g.hist_hc, colours[k]) for k, g in slots.items()
              if g is not None and g.hist_hc is not None]
        self.beta.set_overlays(ob)
        self.gamma.set_overlays(og)
        self.hc.set_overlays(oh)
        self.cfl.set_overlays([(k, g.hist_cfl, colours[k]) for k, g in slots.items()
                               if g is not None and g.hist_cfl is not None])

    def clear(self) -> None:
        for w in self.widgets:
            w.clear()
        self.cfl.marker = None
        self.set_state(None)
        self._set_stats("no mesh yet")
        self.geometry_shown = None


def stats_text(result, title: str = "", geometry=None) -> str:
    """The figures under the histograms: counts, predicted count, β and γ mean and worst, the
    share within eq. (5)'s target and, with the ``geometry`` shown, dt_max and how many
    elements are within 1.2 × it."""
    q = gauges_of(result)
    m = result.mesh
    head = f"{title}\n" if title else ""
    paper = "the paper's metric (eqs 2–7)"
    lines = [f"{head}vertices {m.n_vertices:,}   elements {m.n_elements:,}   edges {len(q.edges):,}",
             f"made with {describe_params(result.params)}",
             f"predicted elements {result.predicted_elements:,}",
             f"against {paper}:" if q.label == "paper" else f"against the {q.label} metric:",
             f"β  mean {q.beta.mean():.3f}   worst {q.beta.min():.3f}",
             f"γ  mean {q.gamma.mean():.3f}   worst {q.gamma.min():.3f}"]
    other = getattr(result, "quality_mesher", None)
    if other is not None and other is not q:
        lines.append(f"against the mesher's ({other.label}): β {other.beta.mean():.3f}, "
                     f"γ {other.gamma.mean():.3f}")
    h = getattr(result, "hydrostatic", None)
    if isinstance(h, dict) and "share_le_s" in h:
        lines.append(f"eq. 4: HC ≤ s in {100 * h['share_le_s']:.1f} % of elements")
    if geometry is not None and getattr(geometry, "dt_max", None) is not None:
        lines.append(f"dt_max {geometry.dt_max:.3g} s at Courant 1; "
                     f"{len(geometry.cfl_limiting):,} elements within {NEAR_LIMIT:g} × dt_max")
    return "\n".join(lines)
