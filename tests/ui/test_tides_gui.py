"""The tides layer, the tide panel and opening a tidal file, in a real window under Xvfb."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.params import COARSE
from tests import synthetic_tides as syn

pytestmark = pytest.mark.gui


@pytest.fixture
def window(qtbot, tmp_path):
    from meshviz.ui.app import MainWindow, WindowOptions

    bathy, model = syn.channel_case()
    path = tmp_path / "bathy.nc"
    syn.write_bathymetry(bathy, path)
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, **syn.CHANNEL_CASE_SIZES))
    w = MainWindow(params, WindowOptions(bathymetry=path, layers="bathymetry,tides,ellipses",
                                         auto_mesh=False, interactive_errors=False))
    qtbot.addWidget(w)
    w.show()
    assert w.wait_idle()  # the metric is computed by a worker
    syn.write_fes(model, tmp_path / "fes")
    return w, tmp_path / "fes"


def test_open_tidal_file_shows_ellipses_and_slider_changes_the_metric(window, qtbot):
    w, fes = window
    assert w.layers["tides"].scalars() is None  # no tides yet
    before = w.metric_field.density(w.prepared.sea_mask)
    assert w.tides.open(fes)  # read by a worker
    assert w.wait_idle()
    speeds = w.layers["tides"].scalars()
    assert speeds is not None and speeds.max() == pytest.approx(1.0, abs=0.02)  # m/s, coloured
    assert type(w.metric_field).__name__ == "TidalMetric"
    mid = w.metric_field.density(w.prepared.sea_mask)
    assert mid > 1.5 * before  # r = 5 on the southern shelf
    w.tides.panel.spin.setValue(0.5)  # through the spin box, as a user would
    assert w.wait_idle()
    assert w.params.tides.tidal_fraction == pytest.approx(0.5)
    assert w.tides.panel.slider.value() == w.tides.panel._to_slider(0.5)
    assert w.metric_field.density(w.prepared.sea_mask) > 1.3 * mid
    img = w.map_image()
    assert img.std() > 5  # something is drawn
    layer = w.layers["tides"]
    w.set_layer_opacity("tides", 0.5)
    assert all(abs(a.GetProperty().GetOpacity() - 0.5) < 1e-9 for a in layer.actors)
    w.set_layer_cmap("tides", "viridis")
    assert layer.cmap == "viridis"
    w.set_layer_visible("tides", False)
    assert not any(a.GetVisibility() for a in layer.actors)


def test_a_bad_tidal_file_is_reported_and_nothing_changes(window, tmp_path):
    w, _ = window
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    before, prepared = w.metric_field, w.prepared
    w.tides.open(bad)  # read by a worker; the failure comes back as an error
    assert w.wait_idle()
    assert w.errors and "bad.nc" in w.errors[-1]
    assert w.metric_field is before and w.prepared is prepared


def test_mesh_with_tides_in_the_worker(window, qtbot):
    w, fes = window
    assert w.tides.open(fes)
    assert w.wait_idle()
    with qtbot.waitSignal(w.mesh_shown, timeout=120_000) as blocker:
        w.start_mesh()
    r = blocker.args[0]
    # MMG2D got paper ∩ tidal; the headline gauges stay against the paper's metric
    assert type(r.mesher_metric).__name__ == "TidalMetric"
    assert type(r.metric).__name__ == "MetricField" and r.quality_mesher.label == "paper ∩ tidal"
    assert "against the mesher's (paper ∩ tidal)" in w.hist_panel.stats.text()
    # the captions and the status say the tides are on
    assert "tides on (m2, tidal_fraction 0.25)" in w.caption_text()
    assert "tides on" in w.status_label.text() and "tides on" in w.hist_panel.stats.text()
    assert w.wait_idle()
    assert np.isfinite(w.layers["ellipses"].scalars()).all()
