"""Not a test: the explorer's view-first remesh, per named camera, beside the yardstick.

    xvfb-run -a -s "-screen 0 1920x1200x24" .venv/bin/python benchmarks/bench_viewfirst.py \
        [--cameras hebridean-slope,anton-dohrn,north-channel,irish-sea] [--steps s,h_min,D_star]

For each camera and slider step (s × 0.8, h_min × 1.2, D* × 0.8 on coarse; the window's values
put back between steps), driven as a user drives the window — ``set_camera(name)``, then
``param_panel.set_value(field, value)`` — it times, from the change:

- **view**: until the mesh shown is of the panel's values (``result.params.metric``), its points
  span the view box (:func:`meshviz.ui.cameras.view_box`); the mean β (eq. 8, paper's metric)
  of its elements in the view is printed beside that of a cold run's there, for the reader to
  hold against the issue's 0.02 (the time is not dropped when it misses);
- **sea**: until nothing runs (sea and view runners, tasks, debounce) with a whole-sea mesh of
  the new values shown;

then a cold run of the same values (``iter_run`` in the same process, no window work) and one
bare MMG2D pass (../shared/tools/yardstick.py), so that every time is also a ratio. It prints the
machine, the date and the commit first. The counts, β and γ inside the view of the view mesh and
of the finished mesh are printed beside the times (the finished mesh is a cold run of the
values: it is the independent reference).
"""

import argparse
import dataclasses
import datetime
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
os.environ.setdefault("QT_API", "pyside6")

import numpy as np  # noqa: E402

STEPS = {"s": 0.8, "h_min": 1.2, "D_star": 0.8}
#: The named cameras of the view-first table (the issue's four).
CAMERAS = ("hebridean-slope", "anton-dohrn", "north-channel", "irish-sea")
DISPLAY = {"s": 1.0, "h_min": 1e-3, "D_star": 1.0}  # the panel's units (km for sizes)


def yardstick() -> float:
    from bench_gui import YARDSTICK

    out = subprocess.run([sys.executable, str(YARDSTICK)], capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def stamp() -> str:
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                if ln.startswith("model name")), platform.processor())
    return (f"# {datetime.datetime.now(datetime.timezone.utc):%Y-%m-%dT%H:%MZ}, commit {commit}, {cpu}, "
            f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")


def in_view(mesh, box) -> np.ndarray:
    x0, x1, y0, y1 = box
    c = mesh.points[mesh.triangles].mean(axis=1)
    return (c[:, 0] >= x0) & (c[:, 0] <= x1) & (c[:, 1] >= y0) & (c[:, 1] <= y1)


def spans(mesh, box) -> bool:
    x0, x1, y0, y1 = box
    p = mesh.points
    return p[:, 0].min() <= x0 and p[:, 0].max() >= x1 and p[:, 1].min() <= y0 and p[:, 1].max() >= y1


def pump(app, until, timeout=600.0) -> float:
    t0 = time.perf_counter()
    from qtpy import QtCore

    while not until():
        app.processEvents(QtCore.QEventLoop.AllEvents, 20)
        time.sleep(0.002)
        if time.perf_counter() - t0 > timeout:
            raise TimeoutError("no state reached")
    return time.perf_counter() - t0


def idle(win) -> bool:
    m = win.mesh
    return not (m.runner.busy or m.view_runner.busy or m.debounce.isActive() or m.pending or win.tasks.busy())


def step(app, win, field: str, factor: float, cold_prepared):
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain
    from meshviz.ui.cameras import view_box

    base = getattr(win.param_panel.params, field)
    new = base * factor
    box = view_box(win.plotter)
    marks = {}
    t0 = time.perf_counter()
    win.param_panel.set_value(field, new * DISPLAY[field])
    target = win.param_panel.params

    def view_shown():
        r = win.result
        ok = r is not None and r.params.metric == target and spans(r.meshed.mesh, box)
        if ok and "view" not in marks:
            marks["view"] = (time.perf_counter() - t0, r)
        return ok

    pump(app, view_shown)
    pump(app, lambda: idle(win) and win.result.params.metric == target and win.result is win.full_geometry.result)
    t_sea = time.perf_counter() - t0
    t_view, shown = marks["view"]
    final = win.full_geometry.result
    t1 = time.perf_counter()
    params = dataclasses.replace(win.params, metric=target)
    drain(iter_run(cold_prepared, params))
    t_cold = time.perf_counter() - t1
    a, b = in_view(shown.mesh, box), in_view(final.mesh, box)
    beta_view, beta_final = float(shown.quality.beta[a].mean()), float(final.quality.beta[b].mean())
    win.param_panel.set_value(field, base * DISPLAY[field])  # back, for the next step
    pump(app, lambda: idle(win) and win.result is win.full_geometry.result
         and win.result.params.metric == win.param_panel.params)
    return {"view_s": t_view, "sea_s": t_sea, "cold_s": t_cold, "n_view": int(a.sum()), "n_final": int(b.sum()),
            "beta_view": beta_view, "beta_final": beta_final, "kind": type(shown).__name__}


def drag(app, win, field: str = "s", seconds: float = 6.0, every: float = 0.05):
    """Hold ``field``'s slider and move it one step every ``every`` s for ``seconds``: the view
    meshes shown while it moves (per second), the values they were of, the most view jobs alive
    at once; then the release and the whole sea."""
    from meshviz.ui.cameras import view_box

    panel = win.param_panel
    slider = panel.sliders[field]
    old = panel.params
    shown, alive = [], 0
    win.view_shown.connect(shown.append)
    slider.setSliderDown(True)
    start = slider.value()
    t0 = time.perf_counter()
    k = 0
    while time.perf_counter() - t0 < seconds:
        k += 1
        slider.setValue(start - k % 40)  # to and fro over 40 steps
        end = time.perf_counter() + every
        while time.perf_counter() < end:
            from qtpy import QtCore

            app.processEvents(QtCore.QEventLoop.AllEvents, 10)
            alive = max(alive, len([j for j in win.mesh.view_runner.alive() if not j.cancel_event.is_set()]))
    moving = time.perf_counter() - t0
    during = len(shown)
    slider.setSliderDown(False)
    pump(app, lambda: idle(win) and win.result is win.full_geometry.result
         and win.result.params.metric == panel.params)
    win.view_shown.disconnect(shown.append)
    box = view_box(win.plotter)
    spans_all = all(spans(v.meshed.mesh, box) for v in shown)
    panel.set_params(old)
    pump(app, lambda: idle(win) and win.result is win.full_geometry.result and win.result.params.metric == old)
    return {"values": k, "views": during, "per_second": during / moving, "max_alive": alive,
            "spans": spans_all}


def per_camera(app, win, cameras, steps) -> list[dict]:
    """:func:`step` for each camera and slider step, printed as they come (the window's first
    mesh already shown)."""
    from meshviz.core import COARSE, default_asset_path, load, prepare

    prepared = prepare(load(default_asset_path()), COARSE)
    rows = []
    for cam in cameras:
        win.set_camera(cam)
        pump(app, lambda: idle(win))
        for field in steps:
            r = step(app, win, field, STEPS[field], prepared)
            r.update(camera=cam, field=field)
            rows.append(r)
            print(f"{cam:16s} {field}×{STEPS[field]:g}: view {r['view_s']:.2f} s, sea {r['sea_s']:.2f} s, "
                  f"cold {r['cold_s']:.2f} s; in view n {r['n_view']}/{r['n_final']} "
                  f"β {r['beta_view']:.3f}/{r['beta_final']:.3f} ({r['kind']})", flush=True)
    return rows


def print_table(rows, yard: float) -> None:
    """The view-first table: per camera and step, the view's time as a multiple of the yardstick
    ``yard`` (s) and the whole sea's over a cold run of the same values."""
    print("| camera | step | view s | view × yardstick | sea / cold | in view: elements view/final | β view/final |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['camera']} | {r['field']} ×{STEPS[r['field']]:g} | {r['view_s']:.2f} | {r['view_s'] / yard:.2f} | "
              f"{r['sea_s'] / r['cold_s']:.2f} | {r['n_view']}/{r['n_final']} | "
              f"{r['beta_view']:.3f}/{r['beta_final']:.3f} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cameras", default=",".join(CAMERAS))
    ap.add_argument("--steps", default=",".join(STEPS))
    args = ap.parse_args()
    from qtpy import QtWidgets

    import meshviz.ui.qtcompat  # noqa: F401
    from meshviz.ui.app import MainWindow

    print(stamp(), flush=True)
    yard0 = yardstick()
    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    win = MainWindow()
    win.resize(1600, 1000)
    win.show()
    t0 = time.perf_counter()
    win.wait_loaded()
    pump(app, lambda: win.result is not None and idle(win))
    t_first = time.perf_counter() - t0
    from meshviz.core import COARSE, default_asset_path, load, prepare
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain

    t1 = time.perf_counter()
    drain(iter_run(prepare(load(default_asset_path()), COARSE), COARSE))
    print(f"first mesh at start: {t_first:.2f} s; a cold coarse run (load, prepare, mesh, gauges) in "
          f"this process: {time.perf_counter() - t1:.2f} s", flush=True)
    rows = per_camera(app, win, args.cameras.split(","), args.steps.split(","))
    win.set_camera("hebridean-slope")
    pump(app, lambda: idle(win))
    d = drag(app, win)
    print(f"\ndrag (hebridean-slope, s): {d['values']} values in 6 s, {d['views']} view meshes shown while "
          f"moving ({d['per_second']:.2f} per s), at most {d['max_alive']} view job alive, "
          f"each spanning the view: {d['spans']}", flush=True)
    yard1 = yardstick()
    yard = 0.5 * (yard0 + yard1)
    print(f"\nyardstick {yard0:.3f} / {yard1:.3f} s (start / end)")
    print_table(rows, yard)
    win.close()


if __name__ == "__main__":
    main()
