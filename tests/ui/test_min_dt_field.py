"""The parameter panel's "min Δt" field (MesherParams.min_dt, ``meshviz mesh --min-dt``)."""

import pytest

from meshviz.core.params import COARSE


@pytest.fixture
def panel(qtbot):
    from meshviz.ui.widgets.panels import ParameterPanel

    p = ParameterPanel(COARSE.metric)
    qtbot.addWidget(p)
    return p


def test_the_field_emits_seconds_or_none(panel, qtbot):
    got = []
    panel.min_dt_changed.connect(got.append)
    panel.min_dt.setValue(45.0)
    panel.min_dt.setValue(0.0)
    assert got == [45.0, None]
    panel.set_min_dt(30.0)  # shown, not emitted (a parameter file's value)
    assert panel.min_dt.value() == 30.0 and got == [45.0, None]
    assert panel.params == COARSE.metric  # the metric's knobs untouched


def test_the_window_takes_it_into_the_mesher_s_parameters(qtbot, monkeypatch):
    """The controller puts the field's value into the run's MesherParams (the remesh then meshes
    with the floored metric) and a parameter file's value back into the field."""
    from types import SimpleNamespace

    from meshviz.ui.controllers.metricfield import MetricController

    calls = []
    window = SimpleNamespace(params=COARSE, add_dock=lambda *a: None, status=lambda *a, **k: None,
                             mesh=SimpleNamespace(parameters_changed=lambda: calls.append("changed")))
    c = MetricController(window, auto_mesh=False)
    qtbot.addWidget(c.panel)
    c.panel.min_dt.setValue(60.0)
    assert window.params.mesher.min_dt == 60.0 and calls == ["changed"]
    c.panel.min_dt.setValue(0.0)
    assert window.params.mesher.min_dt is None
    assert window.params.metric == COARSE.metric
