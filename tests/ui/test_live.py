"""The live explorer (issue 16): stale state marked, passes shown as they land, a new slider value
superseding a job at its next pass, the Full mesh question, the hydrostatic-consistency layer."""

from __future__ import annotations

import os
import re
import threading

import numpy as np
import pytest
from qtpy import QtCore, QtWidgets

from meshviz.core.errors import Cancelled
from meshviz.core.params import COARSE, FINE

from .conftest import WEST_BRITAIN, wait_idle, window

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def win(qapp):
    """The loop does not need the whole sea: a quarter of its coarse mesh per run."""
    yield from window(qapp, bbox=WEST_BRITAIN)


def _current(win):
    """The mesh shown is the finished mesh of the panel's values and nothing is pending."""
    r = win.result
    return (r is not None and r.params.metric == win.param_panel.params and not win.runner.busy
            and not win.debounce.isActive() and not win.tasks.busy() and win.mesh.pass_geometry is None)


def wait_current(qtbot, win, timeout=None):
    """The issue's check: until result.params.metric equals param_panel.params and runner /
    tasks / debounce are idle (the bound: 180 s on a quiet machine, scaled to this one)."""
    from tests.ui.conftest import ms

    qtbot.waitUntil(lambda: _current(win), timeout=timeout or ms(180.0))
    assert win.wait_idle()


def _mesh_opacity(win):
    return win.layers["mesh"].shown_opacity()


def test_stale_mesh_is_dimmed_and_named_until_the_new_one_lands(win, qtbot):
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
    wait_current(qtbot, win)
    assert win.mesh.banner() == (None, "")
    assert _mesh_opacity(win) and all(o == pytest.approx(1.0) for o in _mesh_opacity(win))
    before = win.result
    win.param_panel.set_value("s", 0.25)  # display units, as a user types it
    qtbot.waitUntil(lambda: win.runner.busy, timeout=60_000)
    # while the job runs: the old mesh is dimmed, the banner names the values it was made with
    assert win.result is before
    text, kind = win.decorations().banner, win.decorations().banner_kind
    assert kind == "stale" and "previous parameters" in text and "s 0.3 (now 0.25)" in text
    assert "meshing the new values" in text
    assert all(o == pytest.approx(0.35) for o in _mesh_opacity(win))
    assert win.layers["boundary"].shown_opacity()[0] == pytest.approx(0.35)
    assert win.layers["bathymetry"].shown_opacity()[0] == pytest.approx(1.0)  # not the mesh's
    assert win.hist_panel.stale.isVisibleTo(win.hist_panel) and "s 0.3" in win.hist_panel.stale.text()
    assert win.hist_panel.beta.note == "previous parameters"
    assert win.hist_panel.stats.text().startswith("previous parameters")
    assert "s=0.3," in win.hist_panel.stats.text()  # never a mesh without its parameters
    assert "other parameters: s 0.3 (now 0.25)" in win.caption_text()
    # the banner is painted over the map: amber pixels in its top band
    img = win.map_image()
    r = win.frame.export_map_rect()
    band = img[int(r.top()) + 4:int(r.top()) + 40, int(r.left()):int(r.right())].reshape(-1, 3).astype(int)
    amber = np.abs(band - np.array([0xff, 0xf1, 0xc2])).sum(axis=1) < 12
    assert amber.sum() > 500
    wait_current(qtbot, win)
    # landed: nothing dimmed, no banner, the histograms are the new mesh's
    assert win.result.params.metric.s == 0.25
    assert win.mesh.banner() == (None, "") and win.decorations().banner is None
    assert all(o == pytest.approx(1.0) for o in _mesh_opacity(win))
    assert not win.hist_panel.stale.isVisibleTo(win.hist_panel) and win.hist_panel.beta.note == ""
    assert "s=0.25," in win.hist_panel.stats.text()
    img = win.map_image()
    band = img[int(r.top()) + 4:int(r.top()) + 40, int(r.left()):int(r.right())].reshape(-1, 3).astype(int)
    assert (np.abs(band - np.array([0xff, 0xf1, 0xc2])).sum(axis=1) < 12).sum() < 50


def _independent_density(prepared, metric) -> float:
    """(4/√3) Σ dA / (h∥ h⊥) over the sea nodes, the true cell area from the Jacobian's
    determinant (the core uses the conformal scale factor k², J being k × a rotation)."""
    g = prepared.grid
    det = np.abs(np.linalg.det(g.jac))  # projected m² per true m²
    og = metric.on_grid
    dens = (4.0 / np.sqrt(3.0)) * g.dx * g.dy / det / (og.h_par * og.h_perp)
    return float(dens[prepared.sea_mask].sum())


def _measured_rate(n: float) -> float:
    """MMG2D output elements per second at n elements: log-log interpolation of the passes
    measured on this machine kind (VERIFIED.md: 46 k → 50 k/s ... 3.0 M → 18 k/s)."""
    pts = np.array([[46e3, 50e3], [192e3, 34e3], [754e3, 24e3], [3.0e6, 18e3]])
    return float(np.exp(np.interp(np.log(n), np.log(pts[:, 0]), np.log(pts[:, 1]))))


def _seconds(text: str) -> float:
    m = re.search(r"expected time: ≈ ([\d.]+) (s|min|h)", text)
    return float(m.group(1)) * {"s": 1, "min": 60, "h": 3600}[m.group(2)]


def test_full_mesh_asks_above_the_limit_with_the_predicted_cost(win, qtbot, monkeypatch):
    from meshviz.core.meshing.tiling import TilingParams, tile_count
    from meshviz.ui.controllers.remesh import AUTO_MESH_LIMIT

    asked = []
    answer = {"value": QtWidgets.QMessageBox.No}
    monkeypatch.setattr(QtWidgets.QMessageBox, "question",
                        lambda parent, title, text, *a: asked.append(text) or answer["value"])
    wait_current(qtbot, win)
    win.param_panel.auto.setChecked(False)
    try:
        win.apply_preset("fine")
        wait_idle(qtbot, win)
        assert not win.runner.busy
        gen = win.runner.generation
        qtbot.mouseClick(win.mesh.clear_view_button, QtCore.Qt.LeftButton)  # "Full mesh"
        assert len(asked) == 1 and not win.runner.busy and win.runner.generation == gen
        text = asked[0]
        n_shown = int(re.search(r"predicted elements: ≈ ([\d,]+)", text).group(1).replace(",", ""))
        n = _independent_density(win.prepared, win.prepared.metric(FINE.metric))
        assert n > AUTO_MESH_LIMIT and n_shown == pytest.approx(n, rel=2e-3)
        # tiles: max_passes full passes of each tile (never split), the tiles over the cores
        tiles = tile_count(win.prepared.metric(FINE.metric), TilingParams(), n)
        assert tiles > 1
        expect = FINE.mesher.max_passes * n / _measured_rate(n / tiles) / min(os.cpu_count(), tiles)
        assert _seconds(text) == pytest.approx(expect, rel=0.15)
        gb = float(re.search(r"expected memory: ≈ ([\d.]+) GB", text).group(1))
        # at least the fine run's own measured peak (2.57 GB tiled for 4.5 M elements), scaled
        assert 2.57 * n / 4.5e6 <= gb <= 2.57 * n / 4.5e6 + 1e-9 * 2e3 * n
        assert "not started" in win.status_label.text()
        # the Remesh button asks the same
        qtbot.mouseClick(win.param_panel.remesh_button, QtCore.Qt.LeftButton)
        assert len(asked) == 2 and not win.runner.busy
    finally:
        win.apply_preset("coarse")
        wait_idle(qtbot, win)
        win.param_panel.auto.setChecked(True)
    # below the limit it does not ask
    qtbot.mouseClick(win.mesh.clear_view_button, QtCore.Qt.LeftButton)
    assert len(asked) == 2 and win.runner.busy
    wait_current(qtbot, win)


def _bilinear(g, x, y):
    """Depth at (x, y) projected metres from the grid's nodes, written out here."""
    fi, fj = (x - g.x[0]) / g.dx, (y - g.y[0]) / g.dy
    i, j = int(np.floor(fi)), int(np.floor(fj))
    tx, ty = fi - i, fj - j
    d = g.depth
    return ((1 - tx) * (1 - ty) * d[j, i] + tx * (1 - ty) * d[j, i + 1]
            + (1 - tx) * ty * d[j + 1, i] + tx * ty * d[j + 1, i + 1])


def test_hydrostatic_consistency_layer(win, qtbot):
    from meshviz.ui.app import parse_layers
    from meshviz.ui.model.geometry import HC_BINS, normalised_histogram
    from meshviz.ui.model.raster import map_colours
    from meshviz.ui.widgets import colormaps

    assert parse_layers("hc,boundary") == ("hc", "boundary")  # --layers hc
    wait_current(qtbot, win)
    g = win.shown_geometry()
    r = g.result
    mp = r.params.metric
    hc = g.hc_over_s
    m = r.mesh
    # eq. (4) by hand on a few elements: the node depths' range over their mean, each floored
    # at depth_min, over s
    for e in (0, 17, 1234, 4321, len(m.triangles) - 1):
        d = [max(_bilinear(r.prepared.grid, *m.points[v]), mp.depth_min) for v in m.triangles[e]]
        assert hc[e] == pytest.approx((max(d) - min(d)) / (sum(d) / 3) / mp.s, rel=1e-9)
    # the share within the target is the report's "HC ≤ s" figure
    assert (hc <= 1.0).mean() == pytest.approx(r.hydrostatic["share_le_s"], abs=1e-12)
    # the histogram in the dock
    assert np.allclose(win.hist_panel.hc.current, normalised_histogram(hc, HC_BINS))
    assert win.hist_panel.hc.marker == 1.0
    # the layer: a diverging map centred at 1 (log scale, 1/4 .. 4)
    win.show_only(["hc", "boundary"])
    wait_idle(qtbot, win)
    layer = win.layers["hc"]
    assert layer.actors and layer.legend().log and layer.legend().clim == (0.25, 4.0)
    colours = layer.cell_colours(g)(np.arange(len(hc)))
    table = colormaps.table(layer.cmap)
    assert np.array_equal(colours[hc >= 4.0][:1], table[-1:]) or not (hc >= 4.0).any()
    mid = map_colours(np.array([1.0]), table, (0.25, 4.0), log=True)[0]
    assert np.array_equal(mid, table[len(table) // 2]) or np.array_equal(mid, table[len(table) // 2 - 1])
    img = win.vtk_image()
    assert img.std() > 10
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])


class FakeWarm:
    """``iter_warm``'s contract for the controller, from real meshes, with a gate the test
    holds between passes: pass 1 is one MMG2D pass started from the previous mesh with the new
    metric; then it waits for ``gate`` (cancel polled); pass 2 (final) is a cold run's mesh,
    whose RunResult it returns."""

    def __init__(self):
        self.calls = []
        self.gate = threading.Event()
        self.passes = []

    def __call__(self, previous, params, cancel=None, tiling=None):
        self.calls.append((previous, params))
        return self._run(previous, params, cancel)

    def _run(self, previous, params, cancel):
        from meshviz.core.mesh import MeshArrays
        from meshviz.core.meshing.mesher import finished_mesh
        from meshviz.core.meshing.mmg import mmg_pass
        from meshviz.core.pipeline import iter_run
        from meshviz.core.progress import MeshLanded

        prepared, mesh = previous.prepared, previous.mesh
        tensor = prepared.metric(params.metric).tensor_at(mesh.points)
        first = finished_mesh(prepared.domain(params.metric), mmg_pass(MeshArrays.of(mesh), tensor))
        self.passes.append(first)
        yield MeshLanded("warm", 1, 2, first.n_vertices, first.n_elements, 0.0, "pass 1",
                         mesh=first, number=1, final=False, params=params)
        while not self.gate.wait(0.05):
            if cancel is not None and cancel():
                raise Cancelled("meshing cancelled")
        result = yield from iter_run(prepared, params, cancel)
        self.passes.append(result.mesh)
        yield MeshLanded("warm", 2, 2, result.mesh.n_vertices, result.mesh.n_elements, 0.0, "pass 2",
                         mesh=result.mesh, number=2, final=True, params=params)
        return result


def test_passes_are_shown_as_they_land_and_a_new_value_supersedes_at_the_next(win, qtbot, monkeypatch):
    import meshviz.ui.controllers.remesh as meshmod

    wait_current(qtbot, win)
    fake = FakeWarm()
    # the controller's warm job, in this process (the fake's gate is a thread event)
    monkeypatch.setattr(meshmod, "warm_job", lambda previous, params, tiling, cancel: fake(previous, params, cancel,
                                                                                          tiling))
    base = win.result
    shown = []
    win.mesh_shown.connect(shown.append)
    try:
        win.param_panel.set_value("h_min", 7.2)
        qtbot.waitUntil(lambda: win.mesh.pass_geometry is not None, timeout=120_000)
        # pass 1 landed: it is shown, dimmed, marked not final; the job goes on
        assert fake.calls[0][0] is base and win.mesh.last_start == ("full", "warm")
        g1 = win.mesh.pass_geometry
        assert g1.result.mesh is fake.passes[0] and win.pieces[0].geometry is g1
        text, kind = win.mesh.banner()
        assert kind == "stale" and text.startswith("pass 1 of the current parameters, not final")
        assert all(o == pytest.approx(0.35) for o in _mesh_opacity(win))
        # one state, one label: the histograms and the stats say what the banner says
        assert win.hist_panel.beta.note == "pass 1, current parameters, not final"
        assert win.hist_panel.stats.text().startswith("pass 1, current parameters, not final")
        assert "previous" not in win.hist_panel.stale.text()
        assert win.runner.busy and shown == []
        # a new value while the job waits: it is not cancelled now ...
        gen = win.runner.generation
        win.param_panel.set_value("h_min", 7.9)
        qtbot.waitUntil(lambda: not win.tasks.busy("metric") and not win.debounce.isActive(), timeout=60_000)
        assert win.runner.busy and win.runner.generation == gen and win.mesh.pending
        assert "pass 1 of the previous parameters: h_min 7.2 km (now 7.9 km)" in win.mesh.banner()[0]
        assert win.hist_panel.beta.note == "pass 1, previous parameters"
        # ... but at its next pass, and the next job starts from that pass's mesh
        fake.gate.set()
        qtbot.waitUntil(lambda: len(fake.calls) == 2, timeout=180_000)
        assert fake.calls[1][0].mesh is fake.passes[1]  # the finished work is kept
        assert fake.calls[1][0].params.metric.h_min == 7200.0
        assert fake.calls[1][1].metric.h_min == 7900.0
        wait_current(qtbot, win)
    finally:
        win.mesh_shown.disconnect(shown.append)
    # the superseded job's result was never shown; the newest values' was, with nothing stale
    assert [r.params.metric.h_min for r in shown] == [7900.0]
    assert win.mesh.banner() == (None, "") and all(o == pytest.approx(1.0) for o in _mesh_opacity(win))
    win.param_panel.set_params(COARSE.metric)
    wait_current(qtbot, win)


def test_a_slider_step_remeshes_warm_and_shows_the_passes(win, qtbot):
    wait_current(qtbot, win)
    base = win.result
    old_s = base.params.metric.s
    win.param_panel.set_value("s", round(old_s * 1.2, 4))
    # the core's warm remesh (meshviz.core.meshing.warm) lands its passes: each is shown, dimmed
    qtbot.waitUntil(lambda: win.mesh.pass_geometry is not None, timeout=180_000)
    assert win.mesh.last_start == ("full", "warm")
    g = win.mesh.pass_geometry
    assert g.result.params.metric == win.param_panel.params and g.result.mesh is not base.mesh
    text, kind = win.mesh.banner()
    assert kind == "stale" and text.startswith(f"pass {g.result.number} of the current parameters")
    assert all(o == pytest.approx(0.35) for o in _mesh_opacity(win))
    assert win.hist_panel.geometry_shown is g  # its gauges, against the paper's metric
    assert np.allclose(g.hist_beta, np.histogram(np.clip(g.result.quality.beta, 0, 1),
                                                 bins=np.linspace(0, 1, 51), density=True)[0])
    wait_current(qtbot, win)
    r = win.result
    assert r.meshed.warm["from"]["s"] == old_s  # adapted from the mesh shown, not meshed cold
    assert win.mesh.banner() == (None, "") and all(o == pytest.approx(1.0) for o in _mesh_opacity(win))
    win.param_panel.set_params(COARSE.metric)
    wait_current(qtbot, win)


def test_a_failed_warm_remesh_is_retried_cold(win, qtbot, monkeypatch):
    import meshviz.ui.controllers.remesh as meshmod
    from meshviz.core.errors import MeshingError

    wait_current(qtbot, win)

    def broken(previous, params, tiling=None, cancel=None):
        raise MeshingError("non-conforming mesh: an edge is shared by 4 triangles")
        yield  # a generator, as iter_warm

    monkeypatch.setattr(meshmod, "warm_job", broken)
    n_errors = len(win.errors)
    win.param_panel.set_value("D_star", 30.0)
    # the failure, not last_start: the window's first mesh already left last_start ("full", "cold")
    qtbot.waitUntil(lambda: win.mesh.warm_failure is not None, timeout=120_000)
    assert win.mesh.last_start == ("full", "cold")
    assert win.mesh.warm_failure.startswith("MeshingError: non-conforming mesh")
    wait_current(qtbot, win)
    assert len(win.errors) == n_errors  # no dialog: the cold run of the same values landed
    assert win.result.params.metric.D_star == 30.0 and win.result.meshed.warm is None
    monkeypatch.undo()
    win.param_panel.set_params(COARSE.metric)
    wait_current(qtbot, win)
