"""QPainter histograms of β_e and γ_f with the previous mesh's histogram overlaid (lighter)."""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

BINS = np.linspace(0.0, 1.0, 51)


def normalised_histogram(values: np.ndarray, bins: np.ndarray = BINS) -> np.ndarray:
    """Density on [0, 1] (unit area); values are clipped to the range first."""
    h, _ = np.histogram(np.clip(np.asarray(values, float), bins[0], bins[-1]), bins=bins,
                        density=True)
    return h


class HistogramWidget(QtWidgets.QWidget):
    """Bars of a normalised distribution on [0, 1]; ``previous`` drawn behind in a light colour."""

    def __init__(self, title: str, colour: str = "#1f6fb4", parent=None):
        super().__init__(parent)
        self.title = title
        self.colour = QtGui.QColor(colour)
        self.light = QtGui.QColor(colour).lighter(170)
        self.light.setAlpha(150)
        self.current: np.ndarray | None = None
        self.previous: np.ndarray | None = None
        self.setMinimumSize(220, 120)

    def set_values(self, values: np.ndarray) -> None:
        """Show the histogram of ``values``; the one shown so far becomes the overlay."""
        if self.current is not None:
            self.previous = self.current
        self.current = normalised_histogram(values)
        self.update()

    def clear(self) -> None:
        self.current = self.previous = None
        self.update()

    def paintEvent(self, event):  # noqa: N802 (Qt API)
        p = QtGui.QPainter(self)
        p.setRenderHint(QtGui.QPainter.Antialiasing, False)
        r = self.rect().adjusted(30, 18, -8, -20)
        p.fillRect(self.rect(), QtGui.QColor("white"))
        p.setPen(QtGui.QColor("black"))
        p.drawText(QtCore.QRectF(0, 0, self.width(), 16), QtCore.Qt.AlignCenter, self.title)
        p.drawRect(r)
        hists = [h for h in (self.previous, self.current) if h is not None]
        if hists:
            top = max(float(h.max()) for h in hists) or 1.0
            n = len(BINS) - 1
            bw = r.width() / n
            for h, col, shrink in ((self.previous, self.light, 0.0), (self.current, self.colour, 0.2)):
                if h is None:
                    continue
                p.setPen(QtCore.Qt.NoPen)
                p.setBrush(col)
                for i, v in enumerate(h):
                    hh = r.height() * v / top
                    x = r.left() + i * bw + shrink * bw
                    p.drawRect(QtCore.QRectF(x, r.bottom() - hh, bw * (1 - 2 * shrink), hh))
            p.setPen(QtGui.QColor("black"))
            p.drawText(QtCore.QRectF(0, r.top() - 2, 28, 14), QtCore.Qt.AlignRight, f"{top:.1f}")
        p.setPen(QtGui.QColor("black"))
        for t in (0.0, 0.5, 1.0):
            x = r.left() + t * r.width()
            p.drawText(QtCore.QRectF(x - 15, r.bottom() + 2, 30, 14), QtCore.Qt.AlignCenter, f"{t:g}")
        p.end()


class HistogramPanel(QtWidgets.QWidget):
    """β and γ histograms and the mesh figures beside them."""

    def __init__(self, parent=None):
        super().__init__(parent)
        lay = QtWidgets.QVBoxLayout(self)
        self.beta = HistogramWidget("shape gauge β_e (eq. 8)", "#1f6fb4")
        self.gamma = HistogramWidget("edge gauge γ_f (eq. 10)", "#b4441f")
        self.stats = QtWidgets.QLabel("no mesh yet")
        self.stats.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
        self.stats.setObjectName("histogramStats")
        self.stats.setWordWrap(True)
        for w in (self.beta, self.gamma, self.stats):
            lay.addWidget(w)
        lay.addStretch(1)

    def show_result(self, result) -> None:
        q = result.quality
        self.beta.set_values(q.beta)
        self.gamma.set_values(q.gamma)
        m = result.mesh
        h = result.hydrostatic
        self.stats.setText(
            f"vertices {m.n_vertices:,}   elements {m.n_elements:,}   edges {len(q.edges):,}\n"
            f"predicted elements {result.predicted_elements:,}\n"
            f"against the paper's metric (eqs 2–7):\n"
            f"β  mean {q.beta.mean():.3f}   worst {q.beta.min():.3f}\n"
            f"γ  mean {q.gamma.mean():.3f}   worst {q.gamma.min():.3f}\n"
            f"eq. 4: HC ≤ s in {100 * h['share_le_s']:.1f} % of elements"
        )
