"""The ``tides`` layer (M2 current ellipses) and the tide panel (tidal_fraction, open a file).

The layer draws the constituent's current ellipses from the prepared tidal field on a
decimated grid, scaled so the largest fits one grid step, coloured by the semi-major axis
(m/s). The combined metric's ellipses are the ``ellipses`` layer, which draws whatever metric
is live (bathymetric ∩ tidal when tides are loaded).
"""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtWidgets

from . import KM, colormaps
from .ellipses import N_POINTS
from .layers.base import Layer, Legend
from .layers.mesh import _cells_actor
from .raster import map_colours

Z_TIDES = 0.25


class TidesLayer(Layer):
    """The ``tides`` layer: M2 current ellipses on a decimated grid (GUI thread: ~1 500 outlines)."""

    name = "tides"
    label = "M2 major (m/s)"
    default_cmap = "plasma"
    has_cmap = True
    target = 1_500  #: ellipses drawn over the sea

    def __init__(self, plotter):
        super().__init__(plotter)
        self.speed = None
        self.clim = None
        self._of = None

    def update(self, scene) -> None:
        field = getattr(scene.prepared, "tides", None)
        key = (scene.prepared, field, self.cmap)
        if self._of is not None and all(a is b for a, b in zip(self._of, key)):
            return
        self._of = key
        self.close()
        self.speed = None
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
        pts = np.column_stack([x.ravel() * KM, y.ravel() * KM, np.zeros(k * N_POINTS)])
        i = np.arange(k * N_POINTS).reshape(k, N_POINTS)
        segs = np.stack([i, np.roll(i, -1, axis=1)], axis=-1).reshape(-1, 2)
        self.clim = (0.0, float(max(major.max(), 1e-9)))
        colours = map_colours(np.repeat(major, N_POINTS), colormaps.table(self.cmap), self.clim)
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints

        vp = vtkPoints()
        vp.SetData(numpy_to_vtk(pts, deep=False))
        actor = _cells_actor(vp, segs, colours, None, 2.0, Z_TIDES)
        actor._keep.append(pts)
        self._add(actor)
        self.speed = major

    def set_cmap(self, name: str) -> None:
        super().set_cmap(name)  # redrawn with it by the next update

    def legend(self):
        if not (self.visible and self.actors and self.clim):
            return None
        return Legend(self.label, self.cmap, self.clim, False, "{:.2f}")

    def scalars(self):
        return self.speed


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


def _tides_job(post, prepared, tp):
    """Worker: the tidal field of ``tp`` on ``prepared``'s grid."""
    from meshviz.core.tides.prepare import with_tides

    return prepared, with_tides(prepared, tp), tp


class TidesController:
    """The window's tide state: the panel in a "Tides" dock, opening a tidal file, the slider.

    Reading a tidal file onto the grid runs on a worker, like everything heavy.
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
        """Read ``path`` onto the prepared grid (a worker) and switch the metric to
        bathymetric ∩ tidal; a failure is reported and changes nothing. Returns True once
        the request is made."""
        from dataclasses import replace

        w = self.window
        tp = replace(w.params.tides, path=str(path), format=fmt,
                     constituent=constituent or w.params.tides.constituent)
        w.status(f"reading tides from {path}…")
        w.tasks.submit("tides", _tides_job, w.prepared, tp, on_done=self._opened,
                       on_error=lambda m: w.report_error("Cannot open tidal file", m))
        return True

    def _opened(self, output) -> None:
        from dataclasses import replace

        base, prepared, tp = output
        w = self.window
        if base is not w.prepared:
            return  # another bathymetry was opened meanwhile
        w.runner.cancel()
        w.prepared = prepared
        w.params = replace(w.params, tides=tp)
        self.panel.set_state(tp.tidal_fraction, tp.path)
        w._refresh(("tides",))
        w.set_metric_params(w.params.metric)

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
