"""Dock panels: design parameters (slider ⇄ spinbox), layers, element info."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

from qtpy import QtCore, QtGui, QtWidgets

from meshviz.core.errors import ParameterError
from meshviz.core.params import MetricParams

from ..layers import LAYER_NAMES
from .colormaps import CHOICES

SLIDER_STEPS = 1000


@dataclass(frozen=True)
class Knob:
    """A design parameter in display units: value_display = value_core × scale.

    ``lo``..``hi`` is the slider's range; the spin box accepts ``valid`` (the values the core
    accepts, in display units), so a parameter file's value beyond the slider is shown as it is.
    """

    field: str
    label: str
    unit: str
    scale: float
    lo: float
    hi: float
    log: bool
    valid: tuple[float, float] = (1e-6, 1e9)


KNOBS = (
    Knob("D_star", "D*", "m", 1.0, 1.0, 500.0, True),
    Knob("h_star", "h*", "km", 1e-3, 0.1, 100.0, True),
    Knob("s", "s", "", 1.0, 0.01, 1.0, True),
    Knob("h_min", "h_min", "km", 1e-3, 0.1, 100.0, True),
    Knob("h_max", "h_max", "km", 1e-3, 0.5, 300.0, True),
    Knob("depth_min", "depth_min", "m", 1.0, 0.1, 200.0, True),
    Knob("max_anisotropy", "max anisotropy", "", 1.0, 1.0, 50.0, True, (1.0, 1e9)),
)

#: Significant digits a slider value is rounded to and a spin box shows. One slider step is a
#: relative change of ≥ 0.46 % (every knob is logarithmic): 4 digits resolve it, so no step is
#: lost to rounding.
DIGITS = 4


def round_sig(v: float, digits: int = DIGITS) -> float:
    """``v`` rounded to ``digits`` significant digits (0 stays 0)."""
    if v == 0 or not math.isfinite(v):
        return v
    return round(v, digits - 1 - int(math.floor(math.log10(abs(v)))))


def to_slider(k: Knob, v: float) -> int:
    v = min(max(v, k.lo), k.hi)
    if k.log:
        f = (math.log(v) - math.log(k.lo)) / (math.log(k.hi) - math.log(k.lo))
    else:
        f = (v - k.lo) / (k.hi - k.lo)
    return int(round(f * SLIDER_STEPS))


def from_slider(k: Knob, i: int) -> float:
    f = i / SLIDER_STEPS
    if k.log:
        return math.exp(math.log(k.lo) + f * (math.log(k.hi) - math.log(k.lo)))
    return k.lo + f * (k.hi - k.lo)


class SigSpinBox(QtWidgets.QDoubleSpinBox):
    """A spin box that keeps 8 decimals and shows :data:`DIGITS` significant digits."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.setDecimals(8)
        self.setStepType(QtWidgets.QAbstractSpinBox.AdaptiveDecimalStepType)

    def textFromValue(self, value: float) -> str:  # noqa: N802 (Qt API)
        return f"{round_sig(value):.{DIGITS}g}"

    def valueFromText(self, text: str) -> float:  # noqa: N802 (Qt API)
        try:
            return float(text)
        except ValueError:
            return self.value()

    def validate(self, text, pos):
        try:
            float(text)
            return (QtGui.QValidator.Acceptable, text, pos)
        except ValueError:
            return (QtGui.QValidator.Intermediate, text, pos)

    #: The widest texts it shows (DIGITS significant digits): Qt sizes a spin box from the texts
    #: of its minimum and maximum, which here are short ("1e-06", "1e+09"), and then clipped
    #: "0.08551".
    WIDEST = ("0.0008888", "8888", "-0.008888", "8.888e+05")

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 (Qt API)
        hint = super().sizeHint()
        fm = self.fontMetrics()
        text_w = max(fm.horizontalAdvance(t) for t in self.WIDEST) + 6
        opt = QtWidgets.QStyleOptionSpinBox()
        self.initStyleOption(opt)
        size = self.style().sizeFromContents(QtWidgets.QStyle.CT_SpinBox, opt,
                                             QtCore.QSize(text_w, hint.height()), self)
        return QtCore.QSize(max(hint.width(), size.width()), hint.height())

    def minimumSizeHint(self) -> QtCore.QSize:  # noqa: N802 (Qt API)
        return self.sizeHint()


class ParameterPanel(QtWidgets.QWidget):
    """Slider + spinbox per parameter, bound both ways; emits valid :class:`MetricParams` only.

    An invalid combination (ParameterError from MetricParams, e.g. h_min > h_max) turns the
    message line red and emits ``invalid(message)``; nothing is applied.
    """

    params_changed = QtCore.Signal(object)  # MetricParams
    min_dt_changed = QtCore.Signal(object)  # seconds, or None: no time step asked (--min-dt)
    invalid = QtCore.Signal(str)
    preset_requested = QtCore.Signal(str)
    remesh_requested = QtCore.Signal()
    #: A slider was let go after a drag (the values it passed through were emitted already).
    released = QtCore.Signal()

    def __init__(self, params: MetricParams, parent=None):
        super().__init__(parent)
        self._params = params
        self.values = {k.field: getattr(params, k.field) * k.scale for k in KNOBS}
        self.sliders: dict[str, QtWidgets.QSlider] = {}
        self.spins: dict[str, QtWidgets.QDoubleSpinBox] = {}
        outer = QtWidgets.QVBoxLayout(self)
        form = QtWidgets.QGridLayout()
        for row, k in enumerate(KNOBS):
            lab = QtWidgets.QLabel(f"{k.label}" + (f" ({k.unit})" if k.unit else ""))
            sl = QtWidgets.QSlider(QtCore.Qt.Horizontal)
            sl.setRange(0, SLIDER_STEPS)
            sl.setObjectName(f"slider_{k.field}")
            sp = SigSpinBox()
            sp.setObjectName(f"spin_{k.field}")
            sp.setRange(*k.valid)
            sp.setKeyboardTracking(False)
            sl.valueChanged.connect(lambda i, k=k: self._slider_moved(k, i))
            sl.sliderReleased.connect(self.released.emit)
            sp.valueChanged.connect(lambda v, k=k: self._spin_changed(k, v))
            self.sliders[k.field], self.spins[k.field] = sl, sp
            form.addWidget(lab, row, 0)
            form.addWidget(sl, row, 1)
            form.addWidget(sp, row, 2)
        # the time step the mesh must allow (MesherParams.min_dt): 0 asks for none
        self.min_dt = SigSpinBox()
        self.min_dt.setObjectName("spin_min_dt")
        self.min_dt.setRange(0.0, 1e5)
        self.min_dt.setKeyboardTracking(False)
        self.min_dt.setToolTip("a time step the mesh must allow at Courant 1, s: the metric MMG2D is "
                               "handed is floored at Δt·√(gD); 0 = none (meshviz mesh --min-dt)")
        self.min_dt.valueChanged.connect(lambda v: self.min_dt_changed.emit(float(v) if v > 0 else None))
        form.addWidget(QtWidgets.QLabel("min Δt (s)"), len(KNOBS), 0)
        form.addWidget(self.min_dt, len(KNOBS), 2)
        outer.addLayout(form)
        buttons = QtWidgets.QHBoxLayout()
        self.coarse_button = QtWidgets.QPushButton("Coarse")
        self.fine_button = QtWidgets.QPushButton("Fine")
        self.remesh_button = QtWidgets.QPushButton("Remesh")
        self.coarse_button.setToolTip("Table 1, coarse column")
        self.fine_button.setToolTip("Table 1, fine column (slow: see the predicted size)")
        self.coarse_button.clicked.connect(lambda: self.preset_requested.emit("coarse"))
        self.fine_button.clicked.connect(lambda: self.preset_requested.emit("fine"))
        self.remesh_button.clicked.connect(self.remesh_requested.emit)
        for b in (self.coarse_button, self.fine_button, self.remesh_button):
            buttons.addWidget(b)
        outer.addLayout(buttons)
        self.auto = QtWidgets.QCheckBox("remesh automatically on change")
        self.auto.setChecked(True)
        outer.addWidget(self.auto)
        self.message = QtWidgets.QLabel("")
        self.message.setObjectName("paramMessage")
        self.message.setWordWrap(True)
        self.message.setMinimumHeight(48)
        self.message.setAlignment(QtCore.Qt.AlignTop | QtCore.Qt.AlignLeft)
        outer.addWidget(self.message)
        outer.addStretch(1)
        self.set_params(params, emit=False)

    # -- public ------------------------------------------------------------------------------------
    @property
    def params(self) -> MetricParams:
        """The last valid parameters."""
        return self._params

    def set_params(self, params: MetricParams, emit: bool = True) -> None:
        self._params = params
        for k in KNOBS:
            self.values[k.field] = getattr(params, k.field) * k.scale
            self._show(k)
        self._set_message("")
        if emit:
            self.params_changed.emit(params)

    def set_min_dt(self, seconds: float | None) -> None:
        """Show ``seconds`` (None: 0, none asked) in the min Δt field without emitting."""
        self.min_dt.blockSignals(True)
        self.min_dt.setValue(seconds or 0.0)
        self.min_dt.blockSignals(False)

    @property
    def dragging(self) -> bool:
        """Whether a slider is held by the mouse (its values stream in as it moves)."""
        return any(sl.isSliderDown() for sl in self.sliders.values())

    def set_fine_prediction(self, elements: int | None) -> None:
        """Tooltip of the Fine button with the size the density integral predicts for it on the
        bathymetry loaded (derived, not quoted from the README)."""
        if elements is None:
            text = "Table 1, fine column (slow)"
        else:
            text = f"Table 1, fine column (≈ {elements / 1e6:.2f} M elements predicted here: slow)"
        self.fine_button.setToolTip(text)

    def set_value(self, field: str, display_value: float) -> None:
        """Set one parameter in display units (as the user would); validates and emits."""
        k = next(k for k in KNOBS if k.field == field)
        self.values[field] = display_value
        self._show(k)
        self._apply()

    # -- internals ---------------------------------------------------------------------------------
    def _show(self, k: Knob) -> None:
        sl, sp = self.sliders[k.field], self.spins[k.field]
        for w in (sl, sp):
            w.blockSignals(True)
        sl.setValue(to_slider(k, self.values[k.field]))
        sp.setValue(self.values[k.field])
        for w in (sl, sp):
            w.blockSignals(False)

    def _slider_moved(self, k: Knob, i: int) -> None:
        v = round_sig(from_slider(k, i))
        self.values[k.field] = v
        sp = self.spins[k.field]
        sp.blockSignals(True)
        sp.setValue(v)
        sp.blockSignals(False)
        self._apply()

    def _spin_changed(self, k: Knob, v: float) -> None:
        self.values[k.field] = v
        sl = self.sliders[k.field]
        sl.blockSignals(True)
        sl.setValue(to_slider(k, v))
        sl.blockSignals(False)
        self._apply()

    def _apply(self) -> None:
        kw = {k.field: self.values[k.field] / k.scale for k in KNOBS}
        try:
            p = replace(self._params, **kw)
        except ParameterError as exc:
            self._set_message(str(exc), error=True)
            self.invalid.emit(str(exc))
            return
        self._set_message("")
        if p != self._params:
            self._params = p
            self.params_changed.emit(p)

    def _set_message(self, text: str, error: bool = False) -> None:
        self.message.setText(text)
        self.message.setStyleSheet("color: #c00000; font-weight: bold;" if error else "")
        for k in KNOBS:
            bad = error and re.search(rf"(?<![\w*]){re.escape(k.field)}(?![\w*])", text) is not None
            self.spins[k.field].setStyleSheet("background: #ffd0d0;" if bad else "")


class LayerPanel(QtWidgets.QWidget):
    """One row per layer: visible checkbox, opacity slider, colormap box."""

    visibility_changed = QtCore.Signal(str, bool)
    opacity_changed = QtCore.Signal(str, float)
    cmap_changed = QtCore.Signal(str, str)

    def __init__(self, layers: dict, parent=None):
        super().__init__(parent)
        grid = QtWidgets.QGridLayout(self)
        self.checks, self.opacities, self.cmaps = {}, {}, {}
        for row, name in enumerate(LAYER_NAMES):
            layer = layers[name]
            cb = QtWidgets.QCheckBox(name)
            cb.setObjectName(f"layer_{name}")
            cb.setToolTip(layer.label)
            cb.setChecked(layer.visible)
            cb.toggled.connect(lambda on, n=name: self.visibility_changed.emit(n, on))
            op = QtWidgets.QSlider(QtCore.Qt.Horizontal)
            op.setRange(0, 100)
            op.setValue(int(layer.opacity * 100))
            op.setToolTip("opacity")
            op.valueChanged.connect(lambda v, n=name: self.opacity_changed.emit(n, v / 100.0))
            grid.addWidget(cb, row, 0)
            grid.addWidget(op, row, 1)
            self.checks[name], self.opacities[name] = cb, op
            if layer.has_cmap:
                box = QtWidgets.QComboBox()
                box.addItems(CHOICES if layer.cmap in CHOICES else [layer.cmap, *CHOICES])
                box.setCurrentText(layer.cmap)
                box.currentTextChanged.connect(lambda t, n=name: self.cmap_changed.emit(n, t))
                grid.addWidget(box, row, 2)
                self.cmaps[name] = box
        grid.setRowStretch(len(LAYER_NAMES), 1)

    def set_checked(self, name: str, on: bool) -> None:
        cb = self.checks[name]
        cb.blockSignals(True)
        cb.setChecked(on)
        cb.blockSignals(False)


class InfoPanel(QtWidgets.QLabel):
    """Text about the picked element."""

    def __init__(self, parent=None):
        super().__init__("click an element of the mesh", parent)
        self.setObjectName("infoPanel")
        self.setWordWrap(True)
        self.setAlignment(QtCore.Qt.AlignTop | QtCore.Qt.AlignLeft)
        self.setTextInteractionFlags(QtCore.Qt.TextSelectableByMouse)
        self.setMargin(6)
        self.setMinimumHeight(170)


class StatusLine(QtWidgets.QWidget):
    """One line of status text, red for an error, painted by itself.

    A QLabel asks its window for a new layout whenever its text changes (QWidget.updateGeometry),
    which with the docks is costly on the GUI thread (docs/performance.md), and a running mesh
    posts a message every half second. This widget only repaints.
    """

    def __init__(self, parent=None):
        super().__init__(parent)
        self._text = ""
        self.error = False
        self.setSizePolicy(QtWidgets.QSizePolicy.Expanding, QtWidgets.QSizePolicy.Fixed)
        self.setMinimumWidth(120)

    def text(self) -> str:
        return self._text

    def setText(self, text: str, error: bool = False) -> None:  # noqa: N802 (as QLabel's)
        self._text, self.error = str(text), bool(error)
        self.setToolTip(self._text)
        self.update()

    def sizeHint(self) -> QtCore.QSize:  # noqa: N802 (Qt API)
        return QtCore.QSize(200, self.fontMetrics().height() + 4)

    def paintEvent(self, event):  # noqa: N802 (Qt API)
        p = QtGui.QPainter(self)
        try:
            p.setPen(QtGui.QColor("#c00000") if self.error else self.palette().color(QtGui.QPalette.WindowText))
            text = self.fontMetrics().elidedText(self._text, QtCore.Qt.ElideRight, self.width() - 4)
            p.drawText(self.rect().adjusted(2, 0, -2, 0), QtCore.Qt.AlignLeft | QtCore.Qt.AlignVCenter, text)
        finally:
            p.end()
