"""The ``tides`` layer (M2 current ellipses) and the tide panel (tidal_fraction, open a file).

The layer draws the constituent's current ellipses from the prepared tidal field on a
decimated grid, scaled so the largest fits one grid step, coloured by the semi-major axis
(m/s). The combined metric's ellipses are the ``ellipses`` layer, which draws whatever metric
is live (bathymetric ∩ tidal when tides are loaded).
"""

from __future__ import annotations

import numpy as np
import pyvista as pv
from qtpy import QtCore, QtWidgets

from . import KM
from .ellipses import N_POINTS

Z_TIDES = 0.25


class TidesLayer:
    """Adapter for the ``tides`` layer; mixes into :class:`meshviz.ui.layers.Layer`."""

    name = "tides"
    label = "M2 current ellipses"
    default_cmap = "plasma"
    has_cmap = True
    target = 1_500  #: ellipses drawn over the sea

    def update(self, scene) -> None:
        field = getattr(scene.prepared, "tides", None)
        self.close()
        self.poly = None
        if field is None:
            return
        field = field[1]
        g = scene.prepared.grid
        sea = scene.prepared.sea_mask & field.valid
        step = max(1, int(np.sqrt(max(sea.sum(), 1) / self.target)))
        jj, ii = np.meshgrid(np.arange(0, g.shape[0], step), np.arange(0, g.shape[1], step), indexing="ij")
        keep = sea[jj, ii]
        jj, ii = jj[keep], ii[keep]
        if not len(jj):
            return
        major = field.major[jj, ii]
        scale = 0.5 * step * g.dx / max(float(np.percentile(major, 98)), 1e-9)  # m per (m/s)
        # true east/north ellipses carried into the projection by the grid's Jacobian
        off = field.outlines(g.jac, jj, ii, scale, N_POINTS)
        x = g.x[ii][:, None] + off[..., 0]
        y = g.y[jj][:, None] + off[..., 1]
        k = len(jj)
        pts = np.column_stack([x.ravel() * KM, y.ravel() * KM, np.full(k * N_POINTS, Z_TIDES)])
        conn = np.arange(k * N_POINTS).reshape(k, N_POINTS)
        poly = pv.PolyData(pts, lines=np.column_stack([np.full(k, N_POINTS + 1), conn, conn[:, :1]]).ravel())
        poly.cell_data["speed"] = major
        self.poly = poly
        self.bar_title = "M2 major (m/s)"
        actor = self.plotter.add_mesh(poly, scalars="speed", cmap=self.cmap, clim=(0.0, float(major.max())),
                                      line_width=2.0, name=self.name, lighting=False, reset_camera=False,
                                      render=False, show_scalar_bar=True,
                                      scalar_bar_args={"title": self.bar_title, "vertical": True,
                                                       "n_labels": 3, "fmt": "%.2f"})
        self._finish(actor)

    def set_cmap(self, name: str) -> None:
        self.cmap = name
        if self.poly is not None and self.actors:
            self.actors[0].mapper.lookup_table.cmap = name

    def scalars(self):
        return None if self.poly is None else np.asarray(self.poly.cell_data["speed"])


class TidesPanel(QtWidgets.QWidget):
    """tidal_fraction slider + spin box, the tidal file shown, and an "Open tidal file…" button."""

    fraction_changed = QtCore.Signal(float)
    open_requested = QtCore.Signal()

    STEPS = 100  #: slider positions over [LOW, HIGH]
    LOW, HIGH = 0.05, 1.0

    def __init__(self, fraction: float, path: str | None, parent=None):
        super().__init__(parent)
        lay = QtWidgets.QVBoxLayout(self)
        self.path_label = QtWidgets.QLabel()
        self.path_label.setWordWrap(True)
        lay.addWidget(self.path_label)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(QtWidgets.QLabel("tidal_fraction"))
        self.slider = QtWidgets.QSlider(QtCore.Qt.Horizontal)
        self.slider.setRange(0, self.STEPS)
        self.spin = QtWidgets.QDoubleSpinBox()
        self.spin.setRange(self.LOW, self.HIGH)
        self.spin.setSingleStep(0.01)
        self.spin.setDecimals(3)
        self.spin.setToolTip("r = tidal_fraction · major/minor (section 5), dimensionless")
        row.addWidget(self.slider, 1)
        row.addWidget(self.spin)
        lay.addLayout(row)
        self.open_button = QtWidgets.QPushButton("Open tidal file…")
        lay.addWidget(self.open_button)
        lay.addStretch(1)
        self.slider.valueChanged.connect(self._slid)
        self.spin.valueChanged.connect(self._spun)
        self.open_button.clicked.connect(self.open_requested)
        self.set_state(fraction, path)

    def set_state(self, fraction: float, path: str | None) -> None:
        for w in (self.slider, self.spin):
            w.blockSignals(True)
        self.spin.setValue(fraction)
        self.slider.setValue(self._to_slider(fraction))
        for w in (self.slider, self.spin):
            w.blockSignals(False)
        self.path_label.setText(f"tides: {path}" if path else "tides: none (bathymetry only)")

    def _to_slider(self, v: float) -> int:
        return int(round((v - self.LOW) / (self.HIGH - self.LOW) * self.STEPS))

    def _slid(self, i: int) -> None:
        v = self.LOW + (self.HIGH - self.LOW) * i / self.STEPS
        self.spin.blockSignals(True)
        self.spin.setValue(v)
        self.spin.blockSignals(False)
        self.fraction_changed.emit(float(self.spin.value()))

    def _spun(self, v: float) -> None:
        self.slider.blockSignals(True)
        self.slider.setValue(self._to_slider(v))
        self.slider.blockSignals(False)
        self.fraction_changed.emit(float(v))


class TidesController:
    """The window's tide state: the panel in a "Tides" dock, opening a tidal file, the slider.

    Reading a regional tidal file onto the grid takes well under a second, so it runs on the GUI
    thread (behind a wait cursor); meshing stays in the window's worker.
    """

    def __init__(self, window):
        self.window = window
        tp = window.params.tides
        self.panel = TidesPanel(tp.tidal_fraction, tp.path)
        self.panel.setFixedWidth(340)
        self.panel.fraction_changed.connect(self.set_fraction)
        self.panel.open_requested.connect(self.ask_open)
        dock = QtWidgets.QDockWidget("Tides", window)
        dock.setObjectName("dock_Tides")
        dock.setWidget(self.panel)
        window.addDockWidget(QtCore.Qt.LeftDockWidgetArea, dock)
        window.docks["Tides"] = dock

    def ask_open(self) -> None:
        path, _ = QtWidgets.QFileDialog.getOpenFileName(
            self.window, "Open tidal file (TPXO OTIS / atlas, FES, CF ellipses)", "",
            "Tidal files (*.nc Model_* grid* UV* u_*);;All files (*)")
        if path:
            self.open(path)

    def open(self, path, fmt: str | None = None, constituent: str | None = None) -> bool:
        """Read ``path`` onto the prepared grid and switch the metric to bathymetric ∩ tidal."""
        from dataclasses import replace

        from meshviz.core.errors import MeshvizError
        from meshviz.core.tides.prepare import with_tides

        w = self.window
        tp = replace(w.params.tides, path=str(path), format=fmt,
                     constituent=constituent or w.params.tides.constituent)
        QtWidgets.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            prepared = with_tides(w.prepared, tp)
        except (MeshvizError, OSError, ValueError) as exc:
            w.report_error("Cannot open tidal file", str(exc))
            return False
        finally:
            QtWidgets.QApplication.restoreOverrideCursor()
        w.runner.cancel()
        w.prepared = prepared
        w.params = replace(w.params, tides=tp)
        self.panel.set_state(tp.tidal_fraction, tp.path)
        w._update_layers(("tides",))
        w.set_metric_params(w.params.metric)
        return True

    def set_fraction(self, value: float) -> None:
        from dataclasses import replace

        from meshviz.core.errors import ParameterError

        w = self.window
        try:
            tp = replace(w.params.tides, tidal_fraction=float(value))
        except ParameterError as exc:
            w.status(f"invalid tidal_fraction: {exc}", error=True)
            return
        w.params = replace(w.params, tides=tp)
        if tp.enabled:
            w.set_metric_params(w.params.metric)
