"""The view first: after a slider step the sea in view is meshed and shown before the whole sea,
named as such in the banner, the histograms and the stats; a drag follows the slider with one
view job at a time; the whole sea then replaces it.

Driven as a user drives the window: ``set_camera(name)``, ``param_panel.set_value(field, value)``,
then waits for events (the view shown, the runners idle), never for times.
"""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.remesh import ViewResult
from meshviz.ui.cameras import view_box

from .conftest import WEST_BRITAIN, make_current, wait_idle, window

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def win(qapp):
    """The west of Britain: a sea many times its views (north-channel, hebridean-slope lie
    inside it), a quarter of the whole sea's cost for every whole-sea run."""
    yield from window(qapp, bbox=WEST_BRITAIN)


@pytest.fixture()
def held_sea(monkeypatch):
    """A gate (an Event, open at first) the whole sea's job waits at before it meshes: a test
    closes it before a step, so which lands first does not depend on the machine's speed (on
    this sea the whole sea may take no longer than a view; benchmarks/bench_viewfirst.py
    measures the times)."""
    import threading

    import meshviz.ui.controllers.remesh as meshmod
    from meshviz.core.errors import Cancelled
    from meshviz.core.pipeline import iter_run

    gate = threading.Event()
    gate.set()

    def held_cold(prepared, params, tiling, cancel):
        while not gate.wait(0.05):
            if cancel():
                raise Cancelled("meshing cancelled")
        return (yield from iter_run(prepared, params, cancel, tiling=tiling))

    monkeypatch.setattr(meshmod, "cold_job", held_cold)
    yield gate
    gate.set()


def _in_view(mesh, box):
    x0, x1, y0, y1 = box
    c = mesh.points[mesh.triangles].mean(axis=1)
    return (c[:, 0] >= x0) & (c[:, 0] <= x1) & (c[:, 1] >= y0) & (c[:, 1] <= y1)


def _spans(mesh, box) -> bool:
    x0, x1, y0, y1 = box
    p = mesh.points
    return p[:, 0].min() <= x0 and p[:, 0].max() >= x1 and p[:, 1].min() <= y0 and p[:, 1].max() >= y1


def _idle(win) -> bool:
    m = win.mesh
    return not (m.runner.busy or m.view_runner.busy or m.debounce.isActive() or m.pending or win.tasks.busy())


def test_a_step_shows_the_view_first_then_the_whole_sea(win, qtbot, held_sea):
    make_current(qtbot, win)
    win.set_camera("north-channel")
    wait_idle(qtbot, win)
    box = view_box(win.plotter)
    seen = []
    win.view_shown.connect(seen.append)
    old = win.param_panel.params
    held_sea.clear()
    try:
        win.param_panel.set_value("s", 0.24)
        target = win.param_panel.params
        # the view first: a mesh of the new values spanning the view, its labels saying so
        qtbot.waitUntil(lambda: bool(seen), timeout=300_000)
        view = seen[0]
        assert isinstance(view, ViewResult) and view.params.metric == target
        assert _spans(view.meshed.mesh, box)
        # shown at once, the whole sea held: the labels say what it is
        text, kind = win.mesh.banner()
        assert text.startswith("view mesh of the current parameters") and kind == "stale"
        assert win.hist_panel.beta.note == "view mesh, current parameters"
        assert win.hist_panel.stats.text().startswith("view mesh, current parameters")
        assert "view mesh of the current parameters" in win.hist_panel.stale.text()
        # the patch in colour, the rest of the previous mesh dimmed around it
        assert [p.dim for p in win.pieces] == [True, False]
        assert win.result is view and win.mesh.runner.busy  # the whole sea is being meshed meanwhile
        held_sea.set()
        # then the whole sea of the new values, and nothing left running
        qtbot.waitUntil(lambda: _idle(win) and win.result is win.full_geometry.result
                        and win.result.params.metric == target, timeout=300_000)
        final = win.result
        assert not isinstance(final, ViewResult)
        assert win.mesh.banner() == (None, "") and win.hist_panel.beta.note == ""
        assert not win.hist_panel.stale.isVisibleTo(win.hist_panel)
        # the view was the mesh the whole-sea run makes there (its β within 0.02 in the view)
        a, b = _in_view(view.mesh, box), _in_view(final.mesh, box)
        assert abs(view.quality.beta[a].mean() - final.quality.beta[b].mean()) <= 0.02
    finally:
        win.view_shown.disconnect(seen.append)
        win.param_panel.set_params(old)
        make_current(qtbot, win)
        win.set_camera("full")


def test_a_drag_follows_the_slider_one_view_job_at_a_time(win, qtbot):
    """While a slider is held its values stream in: the view follows them with at most one job
    running and one waiting (never a queue), the whole sea waits for the release."""
    make_current(qtbot, win)
    win.set_camera("hebridean-slope")
    wait_idle(qtbot, win)
    panel, mesh = win.param_panel, win.mesh
    slider = panel.sliders["s"]
    old = panel.params
    seen = []
    win.view_shown.connect(seen.append)
    try:
        slider.setSliderDown(True)
        assert panel.dragging
        start = slider.value()
        for k in range(1, 9):
            slider.setValue(start - 3 * k)  # towards smaller s, one value after another
            alive = [j for j in mesh.view_runner.alive() if not j.cancel_event.is_set()]
            assert len(alive) <= 1  # one view job at a time, the newest values waiting
            assert not mesh.runner.busy  # the whole sea waits for the release
        last = panel.params
        qtbot.waitUntil(lambda: bool(seen) and seen[-1].params.metric == last and not mesh.view_runner.busy,
                        timeout=300_000)
        assert not mesh.runner.busy and not mesh.debounce.isActive()
        # fewer views than values: the ones passed while a job ran were skipped, not queued
        assert 1 <= len(seen) < 8
        assert all(v.params.metric != old for v in seen)
        slider.setSliderDown(False)  # letting go: Qt emits sliderReleased
        qtbot.waitUntil(lambda: _idle(win) and win.result is win.full_geometry.result
                        and win.result.params.metric == last, timeout=300_000)
    finally:
        win.view_shown.disconnect(seen.append)
        slider.setSliderDown(False)
        panel.set_params(old)
        make_current(qtbot, win)
        win.set_camera("full")


def test_at_the_full_extent_the_whole_sea_goes_at_once(win, qtbot):
    make_current(qtbot, win)
    win.set_camera("full")
    wait_idle(qtbot, win)
    assert not win.mesh.view_first()
    assert win.mesh.request_view() == 0
    assert np.isfinite(win.result.quality.beta).all()


def test_a_pan_while_the_whole_sea_is_meshed_meshes_the_new_view_first(win, qtbot, held_sea):
    make_current(qtbot, win)
    win.set_camera("hebridean-slope")
    wait_idle(qtbot, win)
    seen = []
    win.view_shown.connect(seen.append)
    old = win.param_panel.params
    held_sea.clear()
    try:
        win.param_panel.set_value("h_min", 7.0)
        qtbot.waitUntil(lambda: bool(seen) and win.mesh.runner.busy, timeout=300_000)
        first = view_box(win.plotter)
        assert tuple(seen[0].view_box) == tuple(first)
        win.set_camera("north-channel")  # a pan while the whole sea is being meshed
        box = view_box(win.plotter)
        qtbot.waitUntil(lambda: any(tuple(v.view_box) == tuple(box) for v in seen), timeout=300_000)
        v = next(v for v in seen if tuple(v.view_box) == tuple(box))
        assert v.params.metric == win.param_panel.params and _spans(v.meshed.mesh, box)
        assert win.result is v and win.mesh.runner.busy  # shown before the whole sea
        held_sea.set()
        qtbot.waitUntil(lambda: _idle(win) and win.result is win.full_geometry.result
                        and win.result.params.metric == win.param_panel.params, timeout=300_000)
    finally:
        held_sea.set()
        win.view_shown.disconnect(seen.append)
        win.param_panel.set_params(old)
        make_current(qtbot, win)
        win.set_camera("full")
