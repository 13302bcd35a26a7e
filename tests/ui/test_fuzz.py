"""A seeded fuzz of the explorer (issue 11): random slider, spin-box, preset, layer, camera,
remesh, mesh-this-view, compare, parameter-file, cancel and pick actions, with the invariants

- no exception in a Qt slot (pytest-qt fails the test on one),
- no stale mesh is ever shown: a mesh shown is the result of the newest meshing request,
- the histograms always match the mesh shown (recomputed here from its gauges),
- nothing above AUTO_MESH_LIMIT predicted elements (the fine preset) is meshed by itself,
- the parameter panel always shows the parameters in use.
"""

import numpy as np
import pytest
from qtpy import QtWidgets

from meshviz.core.gauges.quality import HIST_BINS
from meshviz.core.metric.paper import MetricField
from meshviz.core.params import COARSE

from .conftest import WEST_BRITAIN, settle, window

pytestmark = pytest.mark.gui

SEEDS = (11, 12, 13)
ACTIONS = 45
#: Boxes inside WEST_BRITAIN for "Mesh this view".
SMALL_BOXES = ((-9.0, -5.0, 55.5, 58.0), (-6.0, -3.0, 53.0, 55.0), (-11.0, -8.0, 51.0, 54.0))
PARAM_FILES = (
    "[metric]\nh_min = 7000.0\n",
    "metric = 5\n",
    b"\x80",
    '[domain]\ncrs = "EPSG:99999999"\n',
    "[metric]\nh_min = true\n",
    "[metric]\nh_max = 400000.0\n",
    "[metric]\nh_min = 50000.0\nh_max = 1000.0\n",
    'preset = "coarse"\n',
)


def _hist(v):
    h, _ = np.histogram(np.clip(v, 0.0, 1.0), bins=HIST_BINS, density=True)
    return h


class Monitor:
    """Records meshing requests and checks every mesh shown."""

    def __init__(self, win):
        from meshviz.ui.controllers.remesh import AUTO_MESH_LIMIT

        self.win, self.limit = win, AUTO_MESH_LIMIT
        self.requests, self.shown, self.explicit = [], 0, False
        self.auto_sizes = []
        self._start = win.runner.start
        win.runner.start = self.start
        win.mesh_shown.connect(self.on_shown)

    def start(self, kind, request, make, finish=None):
        prepared, params, box = request
        if not self.explicit:  # started by the debounce timer after a parameter change
            mf = MetricField(prepared.grid, params.metric)
            if box is None:
                n = mf.density(prepared.sea_mask)
            else:
                from meshviz.core.region import region_density

                n = region_density(prepared, mf, box)
            self.auto_sizes.append(n)
            assert n <= self.limit, f"meshed {n:,.0f} predicted elements by itself"
        self.requests.append((kind, params, box))
        return self._start(kind, request, make, finish)

    def on_shown(self, result):
        self.shown += 1
        kind, params, box = self.requests[-1]
        assert result.params.metric == params.metric, "a stale mesh was shown"
        assert (box is None) == (self.win.region_geometry is None or self.win.region is None)
        self.check_histograms()

    def check_histograms(self):
        from meshviz.ui.model.geometry import gauges_of

        g = self.win.shown_geometry()
        if g is None:
            return
        q = gauges_of(g.result)
        assert np.allclose(self.win.hist_panel.beta.current, _hist(q.beta))
        assert np.allclose(self.win.hist_panel.gamma.current, _hist(q.gamma))
        assert self.win.hist_panel.geometry_shown is g


def _panel_shows_params(win):
    from meshviz.ui.widgets.panels import KNOBS

    for k in KNOBS:
        shown = win.param_panel.spins[k.field].value()
        used = getattr(win.param_panel.params, k.field) * k.scale
        assert shown == pytest.approx(used, rel=1e-7, abs=1e-9) or win.param_panel.message.text(), k.field


@pytest.fixture(scope="module")
def fwin(qapp):
    """The invariants hold for any sea: the west of Britain, a quarter of the whole sea's cost."""
    yield from window(qapp, interactive_errors=False, size=(1100, 800), bbox=WEST_BRITAIN)


@pytest.mark.parametrize("seed", SEEDS)
def test_fuzz(fwin, qtbot, tmp_path, monkeypatch, seed):
    from meshviz.ui.cameras import BOOKMARKS
    from meshviz.ui.layers import LAYER_NAMES
    from meshviz.ui.widgets.panels import KNOBS, SLIDER_STEPS

    win = fwin
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical", lambda *a, **k: None)
    rng = np.random.default_rng(seed)
    mon = Monitor(win)
    files = []
    for i, text in enumerate(PARAM_FILES):
        p = tmp_path / f"p{i}.toml"
        p.write_bytes(text if isinstance(text, bytes) else text.encode())
        files.append(p)

    def explicit(fn, *a):
        mon.explicit = True
        try:
            return fn(*a)
        finally:
            mon.explicit = False

    def small_enough():
        return win.predicted is not None and win.predicted <= mon.limit and not win.tasks.busy("metric")

    actions = {
        "slider": lambda: _slide(win, rng, KNOBS[rng.integers(len(KNOBS))].field, SLIDER_STEPS),
        "spin": lambda: (lambda k: win.param_panel.spins[k.field].setValue(
            float(np.exp(rng.uniform(np.log(k.lo), np.log(k.hi))) if k.log else rng.uniform(k.lo, k.hi))))(
            KNOBS[rng.integers(len(KNOBS))]),
        "preset": lambda: win.apply_preset("fine" if rng.random() < 0.25 else "coarse"),
        "layer": lambda: (lambda n: win.set_layer_visible(n, not win.layers[n].visible))(
            LAYER_NAMES[rng.integers(len(LAYER_NAMES))]),
        "camera": lambda: win.set_camera(list(BOOKMARKS)[rng.integers(len(BOOKMARKS))]),
        "pan": lambda: _pan(win, rng),
        "remesh": lambda: small_enough() and explicit(win.start_mesh),
        "view": lambda: small_enough() and explicit(win.mesh_view, SMALL_BOXES[rng.integers(len(SMALL_BOXES))]),
        "keep": lambda: win.keep_slot("AB"[rng.integers(2)]) if win.full_geometry else None,
        "show": lambda: win.show_slot(("current", "A", "B")[rng.integers(3)]),
        "file": lambda: win.load_params_file(files[rng.integers(len(files))]),
        "auto": lambda: win.param_panel.auto.setChecked(not win.param_panel.auto.isChecked()),
        "cancel": lambda: win.cancel_mesh(),
        "pick": lambda: win.readout_at_lonlat(float(rng.uniform(-20, 13)), float(rng.uniform(43, 63))),
        "settle": lambda: settle(win, qtbot, 4.0),
    }
    names = list(actions)
    weights = np.array([6, 4, 1, 2, 1, 2, 1, 1, 1, 1, 1, 1, 1, 2, 3], float)
    for _ in range(ACTIONS):
        name = names[rng.choice(len(names), p=weights / weights.sum())]
        actions[name]()
        qtbot.wait(int(rng.integers(0, 250)))
        _panel_shows_params(win)
    # settle: back to the coarse preset and its mesh, then the final checks
    win.param_panel.auto.setChecked(True)
    win.show_slot("current")
    win.apply_preset("coarse")
    qtbot.waitUntil(lambda: not win.tasks.busy("metric") and not win.debounce.isActive()
                    and not win.runner.busy, timeout=120_000)
    assert win.wait_idle()
    assert win.params.metric == COARSE.metric == win.param_panel.params
    assert win.result is not None and win.result.params.metric == COARSE.metric
    mon.check_histograms()
    assert mon.shown >= 1
    print(f"seed {seed}: {len(mon.requests)} meshing requests, {mon.shown} meshes shown, "
          f"{len(mon.auto_sizes)} automatic (largest {max(mon.auto_sizes, default=0):,.0f} predicted)")
    win.runner.start = mon._start
    win.mesh_shown.disconnect(mon.on_shown)


def _slide(win, rng, field: str, steps: int) -> None:
    """A drag of a few steps (mostly) or a jump anywhere on the slider."""
    sl = win.param_panel.sliders[field]
    if rng.random() < 0.8:
        sl.setValue(int(np.clip(sl.value() + rng.integers(-40, 41), 0, steps)))
    else:
        sl.setValue(int(rng.integers(0, steps + 1)))


def _pan(win, rng):
    cam = win.plotter.camera
    fx, fy, fz = cam.GetFocalPoint()
    px, py, pz = cam.GetPosition()
    d = cam.GetParallelScale() * rng.uniform(-0.5, 0.5, 2)
    cam.SetFocalPoint(fx + d[0], fy + d[1], fz)
    cam.SetPosition(px + d[0], py + d[1], pz)
    cam.SetParallelScale(cam.GetParallelScale() * float(np.exp(rng.uniform(-0.7, 0.7))))
    win.plotter.render()
