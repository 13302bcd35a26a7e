"""The main window on the bundled asset: layers, sliders, worker, errors, picking, files."""

import numpy as np
import pytest
from qtpy import QtCore, QtWidgets

from meshviz.core.params import COARSE, FINE
from meshviz.ui.controllers.remesh import DEBOUNCE_MS
from meshviz.ui.layers import LAYER_NAMES
from meshviz.ui.widgets.panels import KNOBS

from .conftest import WEST_BRITAIN, make_current, wait_idle, wait_mesh, window

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def win(qapp):
    """The bundled asset cut to the west of Britain (a quarter of the whole sea's elements):
    nothing here needs the whole sea, which tests/ui/test_launch.py opens as a user does."""
    yield from window(qapp, bbox=WEST_BRITAIN)

# Slider → the grid layer that must change when it moves
KNOB_LAYER = {"D_star": "hpar", "h_star": "hpar", "s": "hperp", "h_min": "hpar",
              "h_max": "hpar", "depth_min": "lengthscale", "max_anisotropy": "anisotropy"}

_state = {}


def _diff(a, b):
    h, w = min(a.shape[0], b.shape[0]), min(a.shape[1], b.shape[1])
    return np.abs(a[:h, :w].astype(int) - b[:h, :w].astype(int))


def test_window_opens_and_first_mesh(win, qtbot):
    assert set(win.layers) == set(LAYER_NAMES)
    d = win.layers["bathymetry"].scalars()
    assert np.isfinite(d).sum() > 1000
    assert win.layers["boundary"].scalars()["coast"] > 100
    wait_mesh(qtbot, win)
    r = win.result
    assert r.mesh.n_elements > 10_000
    assert win.hist_panel.beta.current is not None
    assert "vertices" in win.hist_panel.stats.text()
    assert win.layers["mesh"].scalars().shape[0] == r.mesh.n_vertices
    assert win.layers["mesh"].modes() == ["geometry"]  # 80 k edges: within the LOD budget
    _state["first"] = r
    _state["first_hist"] = win.hist_panel.beta.current.copy()
    _state["img_first"] = win.map_image()


@pytest.mark.parametrize("knob", [k.field for k in KNOBS])
def test_slider_updates_metric_layer(win, qtbot, knob):
    layer = KNOB_LAYER[knob]
    win.set_layer_visible(layer, True)
    wait_idle(qtbot, win)
    before = win.layers[layer].scalars().copy()
    slider = win.param_panel.sliders[knob]
    old = slider.value()
    slider.setFocus()
    shown = []
    win.metric_shown.connect(shown.append)
    try:
        qtbot.keyClick(slider, QtCore.Qt.Key_PageUp)
        assert slider.value() > old
        spin = win.param_panel.spins[knob]
        assert abs(spin.value() - win.param_panel.values[knob]) < 1e-9
        # the metric is computed by a worker: the slot returned before it was done
        qtbot.waitUntil(lambda: len(shown) == 1, timeout=30_000)
    finally:
        win.metric_shown.disconnect(shown.append)
    after = win.layers[layer].scalars()
    changed = ~np.isclose(before, after, equal_nan=True)
    assert changed.any(), f"{knob}: {layer} did not change"
    assert win.metric_field.params == win.param_panel.params
    assert win.debounce.isActive() or win.runner.busy
    win.set_layer_visible(layer, False)


def test_mesh_and_histogram_follow_sliders(win, qtbot):
    wait_mesh(qtbot, win)
    qtbot.waitUntil(lambda: win.result is not _state["first"], timeout=90_000)
    r = win.result
    assert r.params.metric == win.param_panel.params
    assert r.mesh.n_vertices != _state["first"].mesh.n_vertices
    assert win.hist_panel.beta.previous is not None
    assert not np.allclose(win.hist_panel.beta.current, _state["first_hist"])
    img = win.map_image()
    assert img.shape == _state["img_first"].shape  # the map view keeps its size
    assert _diff(img, _state["img_first"]).sum() > 0


def test_invalid_parameters_not_applied(win, qtbot):
    good = win.param_panel.params
    n_before = win.runner.generation
    win.param_panel.spins["h_min"].setValue(150.0)  # > h_max
    assert win.param_panel.params == good
    assert "h_min" in win.param_panel.message.text()
    assert "c00000" in win.param_panel.message.styleSheet()
    assert "invalid" in win.status_label.text()
    assert win.runner.generation == n_before and not win.debounce.isActive()
    # back to a valid value: the message clears
    win.param_panel.spins["h_min"].setValue(good.h_min * 1e-3)
    assert win.param_panel.message.text() == ""
    win.cancel_mesh()


def test_fine_preset_is_not_meshed_automatically(win, qtbot):
    from meshviz.ui.controllers.remesh import AUTO_MESH_LIMIT

    win.param_panel.auto.setChecked(True)
    try:
        win.apply_preset("fine")
        wait_idle(qtbot, win)
        assert win.metric_field.params == FINE.metric
        assert "Remesh" in win.status_label.text()
        # the Fine button's tooltip quotes the size predicted here, derived from the data
        n = win.metric_field.density(win.prepared.sea_mask)
        assert f"{n / 1e6:.2f} M" in win.param_panel.fine_button.toolTip()
        qtbot.wait(2 * DEBOUNCE_MS)
        assert not win.runner.busy and not win.debounce.isActive()
        assert win.metric_field.density(win.prepared.sea_mask) > AUTO_MESH_LIMIT
    finally:
        win.param_panel.auto.setChecked(False)
        win.apply_preset("coarse")
        wait_idle(qtbot, win)
        win.cancel_mesh()


def test_cancel_mid_run_and_stale_result(win, qtbot):
    shown = []
    win.mesh_shown.connect(shown.append)
    old = win.result
    win.param_panel.auto.setChecked(False)
    try:
        win.param_panel.set_params(COARSE.metric)  # back to Table 1 (no auto remesh)
        win.start_mesh()
        qtbot.waitUntil(lambda: "boundary" in win.status_label.text()
                        or "triangulation" in win.status_label.text()
                        or "pass" in win.status_label.text(), timeout=30_000)
        assert win.cancel_button.isVisible()
        at_click = win.result  # the mesh before, or a pass of this job that landed already
        qtbot.mouseClick(win.cancel_button, QtCore.Qt.LeftButton)
        assert not win.runner.busy
        assert "cancelled" in win.status_label.text()
        # the cancelled job ends within one pass; nothing it makes after the click is shown
        assert win.runner.wait(60_000)
        qtbot.wait(200)
        assert shown == [] and win.result is at_click
        assert at_click is old or at_click.params.metric == COARSE.metric
        # a new request supersedes a running one (generation counter)
        gen_a = win.start_mesh()
        qtbot.wait(100)
        win.param_panel.set_params(COARSE.metric.__class__(**{**COARSE.metric.__dict__, "h_min": 8000.0}), emit=False)
        win.set_metric_params(win.param_panel.params)
        gen_b = win.start_mesh()
        assert gen_b > gen_a
        wait_mesh(qtbot, win)
        qtbot.waitUntil(lambda: len(shown) == 1, timeout=90_000)
        assert win.result.params.metric.h_min == 8000.0
        assert len(shown) == 1
    finally:
        win.param_panel.auto.setChecked(True)
        win.mesh_shown.disconnect(shown.append)
    _state["img_second"] = win.map_image()


def test_bad_bathymetry_file_dialog(win, qtbot, tmp_path, monkeypatch):
    bad = tmp_path / "bad.nc"
    bad.write_text("this is not netCDF\n")
    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical",
                        lambda *a, **k: calls.append(a) or QtWidgets.QMessageBox.Ok)
    prepared = win.prepared
    win.open_bathymetry(bad)  # in the background; the failure comes back as a dialog
    qtbot.waitUntil(lambda: len(calls) == 1, timeout=10_000)
    assert "bad.nc" in calls[0][2]
    assert "Cannot open bathymetry" in win.status_label.text()
    assert win.prepared is prepared
    # still works: a slider moves the metric layer
    win.set_layer_visible("hpar", True)
    wait_idle(qtbot, win)
    before = win.layers["hpar"].scalars().copy()
    win.param_panel.auto.setChecked(False)
    try:
        qtbot.keyClick(win.param_panel.sliders["h_star"], QtCore.Qt.Key_PageDown)
        wait_idle(qtbot, win)
        assert not np.allclose(before, win.layers["hpar"].scalars(), equal_nan=True)
    finally:
        win.param_panel.auto.setChecked(True)
        win.cancel_mesh()
        win.set_layer_visible("hpar", False)


def test_pick_element(win, qtbot):
    r = win.result
    e = 1234
    c = r.mesh.points[r.mesh.triangles[e]].mean(axis=0)
    info = win.pick_xy(*c)
    assert info["element"] == e
    assert info["beta"] == pytest.approx(r.quality.beta[e])
    assert len(info["b"]) == 3 and len(info["gamma"]) == 3
    assert "β_e" in win.info_panel.text()
    # through the interactor: a click (press + release) at the centroid's display position
    ren = win.plotter.renderer
    win.set_camera("full")
    e2 = 4321
    c2 = r.mesh.points[r.mesh.triangles[e2]].mean(axis=0) * 1e-3
    ren.SetWorldPoint(c2[0], c2[1], 0.0, 1.0)
    ren.WorldToDisplay()
    dx, dy, _ = ren.GetDisplayPoint()
    iren = win.plotter.iren.interactor
    iren.SetEventPosition(int(round(dx)), int(round(dy)))
    win._on_press(None, None)
    win._on_release(None, None)
    assert win.picked is not None
    p = r.mesh.points[r.mesh.triangles[win.picked["element"]]].mean(axis=0)
    assert np.hypot(*(p - c2 * 1e3)) < 50e3  # within a pixel or two at full view


def test_camera_bookmarks(win):
    from meshviz.ui.cameras import BOOKMARKS, view_box

    proj = win.prepared.projector
    for name, box in BOOKMARKS.items():
        win.set_camera(name)
        x0, x1, y0, y1 = view_box(win.plotter)
        if box is None:
            continue
        cx, cy = proj.forward(0.5 * (box[0] + box[1]), 0.5 * (box[2] + box[3]))
        assert x0 < cx < x1 and y0 < cy < y1
        assert (x1 - x0) < 1_000_000
    win.set_camera("full")


def test_a_camera_set_before_the_layers_does_not_clip_them(win, qtbot):
    # A camera framed before the first layer exists keeps VTK's default clipping range
    # (0.01-1000 m of a camera ~24 000 km above the plan): every layer was clipped and the map
    # painted white (the docs' first screenshot). Set that state by hand and render.
    wait_idle(qtbot, win)
    win.set_camera("full")
    win.plotter.camera.SetClippingRange(0.01, 1000.01)
    img = win.vtk_image(1).reshape(-1, 3)
    white = (img >= 250).all(axis=1).mean()
    assert white < 0.2, white  # the bathymetry fills the frame


def test_layers_toggle_opacity_cmap(win, qtbot):
    make_current(qtbot, win)  # a stale mesh's layers are dimmed (tests/ui/test_live.py)
    for name in LAYER_NAMES:
        if name == "tides":
            continue  # drawn only once a tidal file is open: tests/ui/test_tides_gui.py
        win.set_layer_visible(name, True)
        wait_idle(qtbot, win)
        layer = win.layers[name]
        assert layer.actors and all(a.GetVisibility() for a in layer.actors), name
        win.set_layer_opacity(name, 0.5)
        assert all(abs(a.GetProperty().GetOpacity() - 0.5) < 1e-9 for a in layer.actors)
        win.set_layer_opacity(name, 1.0)
        if layer.has_cmap:
            win.set_layer_cmap(name, "viridis")
            wait_idle(qtbot, win)
            assert layer.actors
        win.set_layer_visible(name, False)
        assert not any(a.GetVisibility() for a in layer.actors), name
    assert win.layers["ellipses"].n_drawn > 300
    for name in ("bathymetry", "mesh", "boundary"):
        win.set_layer_visible(name, True)
    win.set_layer_cmap("bathymetry", "deep")


def test_screenshots_pixels(win, qtbot, tmp_path):
    from meshviz.ui.layers import COAST_COLOUR, OPEN_COLOUR

    make_current(qtbot, win)

    win.show_only(["bathymetry", "boundary"])
    win.set_camera("full")
    img = win.map_image()
    assert img.std() > 10
    px = img.reshape(-1, 3).astype(int)

    def present(rgb, tol=40, n=50):
        target = (np.array(rgb) * 255).astype(int)
        return int((np.abs(px - target).sum(axis=1) < tol).sum()) >= n

    assert present(COAST_COLOUR) and present(OPEN_COLOUR)
    # the deep-ocean end of cmocean 'deep' (dark blue-purple) is there
    import cmocean

    assert present(cmocean.cm.deep(0.95)[:3], tol=60)
    # the map differs between two parameter sets (first vs second mesh, mesh layer shown)
    diff = _diff(_state["img_first"], _state["img_second"])
    assert diff.sum() > 1000
    # PNG files at 1x / 2x and of the whole window
    assert win.save_map_screenshot(tmp_path / "m1.png", 1)
    assert win.save_map_screenshot(tmp_path / "m2.png", 2)
    from qtpy import QtGui

    a, b = QtGui.QImage(str(tmp_path / "m1.png")), QtGui.QImage(str(tmp_path / "m2.png"))
    assert b.width() == 2 * a.width() and b.height() == 2 * a.height()
    assert win.save_window_screenshot(tmp_path / "w.png")
    w = QtGui.QImage(str(tmp_path / "w.png"))
    assert w.width() > a.width()
    win.show_only(["bathymetry", "mesh", "boundary"])


def test_params_toml_and_export(win, tmp_path, monkeypatch):
    from meshviz.core.io import read_mesh

    p = tmp_path / "p.toml"
    assert win.save_params_file(p)
    from meshviz.ui.model.paramsio import load_params

    assert load_params(p) == win.params
    for suffix in (".vtu", ".msh", ".nc"):
        assert win.export_mesh(tmp_path / f"mesh{suffix}")
        assert read_mesh(tmp_path / f"mesh{suffix}")["n_elements"] == win.result.mesh.n_elements
    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical", lambda *a, **k: calls.append(a))
    assert not win.export_mesh(tmp_path / "mesh.xyz")
    bad = tmp_path / "bad.toml"
    bad.write_text("[metric]\nh_min = 50000.0\nh_max = 1000.0\n")
    assert not win.load_params_file(bad)
    assert len(calls) == 2
    assert win.param_panel.params == win.params.metric


def test_worker_error_dialog(win, qtbot, monkeypatch):
    from dataclasses import replace

    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical", lambda *a, **k: calls.append(a))
    good = win.params
    old = win.result
    win.params = replace(good, mesher=replace(good.mesher, max_elements=1000))
    try:
        win.start_mesh()
        qtbot.waitUntil(lambda: len(calls) == 1, timeout=30_000)
    finally:
        win.params = good
    assert "BudgetError" in calls[0][2]
    assert "Meshing failed" in win.status_label.text()
    assert not win.runner.busy and win.result is old
