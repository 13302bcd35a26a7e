"""Compare two parameter sets: keep a mesh as A or B, toggle the map between them, save reports.

The panel only holds widgets and emits requests; the window keeps the two meshes (their
:class:`~meshviz.ui.model.geometry.MeshGeometry`) and draws the one chosen, with both histograms
overlaid (:meth:`meshviz.ui.widgets.histogram.HistogramPanel.set_overlays`).
"""

from __future__ import annotations

from qtpy import QtCore, QtWidgets

from ..model.geometry import gauges_of

SLOTS = ("A", "B")


def describe(geometry) -> str:
    """One line: parameters that matter and the gauges of a kept mesh."""
    r = geometry.result
    mp = r.params.metric
    q = gauges_of(r)
    return (f"D*={mp.D_star:g} m h*={mp.h_star / 1e3:g} km s={mp.s:g} "
            f"h {mp.h_min / 1e3:g}–{mp.h_max / 1e3:g} km: {r.mesh.n_elements:,} el., "
            f"β {q.beta.mean():.3f} γ {q.gamma.mean():.3f}")


class ComparePanel(QtWidgets.QWidget):
    """Buttons: keep current as A / B, show current / A / B, save A / B report.json."""

    keep_requested = QtCore.Signal(str)   # "A" / "B"
    show_requested = QtCore.Signal(str)   # "current" / "A" / "B"
    save_requested = QtCore.Signal(str)   # "A" / "B"

    def __init__(self, parent=None):
        super().__init__(parent)
        grid = QtWidgets.QGridLayout(self)
        self.show_buttons = {}
        self.labels = {}
        group = QtWidgets.QButtonGroup(self)
        group.setExclusive(True)
        for row, name in enumerate(("current", *SLOTS)):
            b = QtWidgets.QRadioButton(name)
            b.setObjectName(f"show_{name}")
            b.setEnabled(name == "current")
            b.toggled.connect(lambda on, n=name: on and self.show_requested.emit(n))
            group.addButton(b)
            grid.addWidget(b, row, 0)
            self.show_buttons[name] = b
            if name in SLOTS:
                keep = QtWidgets.QPushButton(f"keep as {name}")
                keep.setObjectName(f"keep_{name}")
                keep.clicked.connect(lambda _=False, n=name: self.keep_requested.emit(n))
                save = QtWidgets.QPushButton("report…")
                save.setObjectName(f"save_{name}")
                save.setToolTip(f"save the report.json of {name}")
                save.setEnabled(False)
                save.clicked.connect(lambda _=False, n=name: self.save_requested.emit(n))
                grid.addWidget(keep, row, 1)
                grid.addWidget(save, row, 2)
                lab = QtWidgets.QLabel("—")
                lab.setWordWrap(True)
                lab.setObjectName(f"slot_{name}")
                grid.addWidget(lab, row + len(SLOTS) + 1, 0, 1, 3)
                self.labels[name] = lab
                self.show_buttons[f"save_{name}"] = save
        self.show_buttons["current"].setChecked(True)

    def set_slot(self, name: str, geometry) -> None:
        self.labels[name].setText(f"{name}: {describe(geometry)}" if geometry is not None else "—")
        self.show_buttons[name].setEnabled(geometry is not None)
        self.show_buttons[f"save_{name}"].setEnabled(geometry is not None)

    def set_showing(self, name: str) -> None:
        b = self.show_buttons[name]
        b.blockSignals(True)
        b.setChecked(True)
        b.blockSignals(False)
