"""The tide panel (tidal_fraction, open a tidal file) and the window's tide state (section 5).

The tides layer itself (M2 current ellipses) is :mod:`meshviz.ui.layers.currents`.
"""

from __future__ import annotations

from dataclasses import replace

from qtpy import QtCore, QtWidgets

from meshviz.core.errors import ParameterError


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
    from meshviz.core.metric.tides.prepare import with_tides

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
        window.add_dock("Tides", self.panel, QtCore.Qt.LeftDockWidgetArea)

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
        w = self.window
        tp = replace(w.params.tides, path=str(path), format=fmt,
                     constituent=constituent or w.params.tides.constituent)
        w.status(f"reading tides from {path}…")
        w.tasks.submit("tides", _tides_job, w.prepared, tp, on_done=self._opened,
                       on_error=lambda m: w.report_error("Cannot open tidal file", m))
        return True

    def _opened(self, output) -> None:
        base, prepared, tp = output
        w = self.window
        if base is not w.prepared:
            return  # another bathymetry was opened meanwhile
        w.runner.cancel()
        w.prepared = prepared
        w.params = replace(w.params, tides=tp)
        self.panel.set_state(tp.tidal_fraction, tp.path)
        w.refresh(("tides",))
        w.set_metric_params(w.params.metric)

    def set_fraction(self, value: float) -> None:
        w = self.window
        try:
            tp = replace(w.params.tides, tidal_fraction=float(value))
        except ParameterError as exc:
            w.status(f"invalid tidal_fraction: {exc}", error=True)
            return
        w.params = replace(w.params, tides=tp)
        if tp.enabled:
            w.set_metric_params(w.params.metric)
