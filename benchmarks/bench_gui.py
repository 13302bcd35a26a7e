"""Not a test: timings of the explorer (run under xvfb-run with the venv python).

    xvfb-run -a -s "-screen 0 1920x1200x24" .venv/bin/python benchmarks/bench_gui.py \
        [--base DIR] [--steps N] [--big] [--region] [--close]

Prints, side by side in one run:

- the machine and the OpenGL renderer (Mesa llvmpipe under Xvfb: software GL);
- the yardstick (/work/shared/tools/yardstick.py: one bare MMG2D pass of ~46 k triangles, median
  of 3), at the start and at the end of the run;
- start: seconds from launching a fresh interpreter to the window painted on screen, to the
  bathymetry loaded and to the first mesh shown (``--base DIR``: the same for the code in DIR,
  e.g. an export of main, interleaved);
- metric layers after a slider move (coarse): time from the parameter change to the layers drawn,
  median of 9, and the longest gap of a 20 ms heartbeat timer on the GUI thread during a burst of
  10 slider changes (how long the GUI thread was blocked);
- the live remesh: ``--steps`` slider steps on coarse (s, h_min and D* by ±20 %, in turn), each
  timed from the parameter change to the first mesh of the new values on the map (a landed pass
  or the finished run) and to the loop idle (the finished mesh shown, nothing running), as
  multiples of the yardstick; the longest heartbeat gap on the GUI thread during them; the
  window's RSS after them (its MMG2D children aside);
- panning frame rates with the coarse mesh;
- ``--memory``: the window's memory per element of a mesh (RSS before and after meshing
  h_min = h* = 3 km, ≈ 177 k elements, with the mesh, β and HC layers shown);
- ``--big``: a structured synthetic mesh of 1.71 M and of 4.35 M triangles (Table 1's fine size and
  the fine preset's) panned at the full view (drawn as a texture) and zoomed to the Hebrides
  (geometry of the cells in view), wireframe and β faces;
- ``--view-first``: the view-first table (benchmarks/bench_viewfirst.py): per named camera and
  slider step, the seconds to the mesh of the new values covering the view and to the whole sea,
  as multiples of the yardstick and of a cold run;
- ``--region``: "Mesh this view" with the fine parameters over the Irish Sea camera (wall time);
- ``--close``: closing the window 15 s into a fine mesh: time until every job thread has ended.
"""

import os
import platform
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402


def pan_fps(win, frames=40):
    cam = win.plotter.camera
    fx, fy, fz = cam.GetFocalPoint()
    px, py, pz = cam.GetPosition()
    step = cam.GetParallelScale() / 50
    win.plotter.render()
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(frames):
        d = step * (i % 20 - 10)
        cam.SetFocalPoint(fx + d, fy, fz)
        cam.SetPosition(px + d, py, pz)
        win.plotter.render()
    dt = (time.perf_counter() - t0) / frames
    cpu = (time.process_time() - c0) / frames
    cam.SetFocalPoint(fx, fy, fz)
    cam.SetPosition(px, py, pz)
    return 1.0 / dt, dt, cpu


def rss_mb() -> float:
    import psutil

    return psutil.Process().memory_info().rss / 2**20


def machine(win) -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    caps = win.plotter.ren_win.ReportCapabilities()
    gl = next((ln.split(":", 1)[1].strip() for ln in caps.splitlines() if "renderer string" in ln), "?")
    glv = next((ln.split(":", 1)[1].strip() for ln in caps.splitlines() if "version string" in ln), "?")
    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}; OpenGL renderer: "
            f"{gl} ({glv}); load average {os.getloadavg()[0]:.1f}")


def synthetic(win, n_triangles: int):
    """A structured triangulation of the sea's projected box with about ``n_triangles``."""
    from meshviz.ui.model.geometry import build_geometry
    from tests.ui.synthetic import structured_result

    return build_geometry(structured_result(win.prepared, win.params, n_triangles))


def heartbeat_gaps(app, win, fn):
    """Run ``fn`` (which processes events), with a 20 ms QTimer beating: the longest gap, s."""
    from qtpy import QtCore

    beats = []
    t = QtCore.QTimer()
    t.setInterval(20)
    t.timeout.connect(lambda: beats.append(time.perf_counter()))
    t.start()
    fn()
    t.stop()
    g = np.diff(beats)
    return (float(g.max()), float(np.median(g))) if len(g) else (float("nan"), float("nan"))


YARDSTICK = Path("/work/shared/tools/yardstick.py")

#: The child of the start measurement: argv[1] is the parent's time.time() just before it was
#: spawned; prints the seconds to the window painted, the bathymetry loaded, the first mesh shown.
START_CHILD = r"""
import sys, time
t0 = float(sys.argv[1])
import meshviz.ui.qtcompat
from qtpy import QtCore, QtWidgets
app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
from meshviz.ui.app import MainWindow
painted = []
class Watch(QtCore.QObject):
    def eventFilter(self, obj, ev):
        if ev.type() == QtCore.QEvent.Paint and not painted:
            painted.append(time.time())
        return False
watch = Watch()
win = MainWindow()
win.frame.installEventFilter(watch)
win.show()
while not painted:
    app.processEvents(QtCore.QEventLoop.AllEvents, 10)
shown = painted[0] - t0
if hasattr(win, "wait_loaded"):
    win.wait_loaded()
loaded = time.time() - t0
win.wait_for_mesh()
print(f"{shown:.3f} {loaded:.3f} {time.time() - t0:.3f}")
win.close()
"""


def yardstick() -> float:
    """Median seconds of one bare MMG2D pass of ~46 k triangles (run in a child)."""
    out = subprocess.run([sys.executable, str(YARDSTICK)], capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def start_times(root: Path, repeat: int = 3) -> list[list[float]]:
    """[[painted, loaded, first mesh] s] of ``repeat`` fresh interpreters running the code in ``root``."""
    env = dict(os.environ, PYTHONPATH=str(root), QT_API="pyside6")
    out = []
    for _ in range(repeat):
        t0 = time.time()
        res = subprocess.run([sys.executable, "-c", START_CHILD, repr(t0)], capture_output=True,
                             text=True, env=env, cwd=str(root), check=True)
        out.append([float(v) for v in res.stdout.split()[-3:]])
    return out


def live_steps(app, win, steps: int):
    """Slider steps on coarse: s, h_min and D* by ±20 % in turn; per step (field, seconds to
    the first mesh of the new values shown, seconds to idle); and the longest GUI-thread gap."""
    from qtpy import QtCore

    from meshviz.ui.widgets.panels import KNOBS

    knobs = {k.field: k for k in KNOBS}
    beats, rows = [], []
    timer = QtCore.QTimer()
    timer.setInterval(20)
    # wall clock and the GUI thread's own CPU time: a long gap that the GUI thread spent
    # computing is a stall of its own; one it spent waiting is the machine's load (or the GIL)
    timer.timeout.connect(lambda: beats.append((time.perf_counter(), time.thread_time())))
    timer.start()
    gaps, busy = [], []
    for i in range(steps):
        field = ("s", "h_min", "D_star")[i % 3]
        up = (i // 3) % 2 == 0
        k = knobs[field]
        value = win.param_panel.values[field] * (1.2 if up else 1 / 1.2)
        beats.clear()
        t0 = time.perf_counter()
        win.param_panel.set_value(field, value)
        target = win.param_panel.params
        first = None
        while True:
            app.processEvents(QtCore.QEventLoop.AllEvents, 5)
            g = win.shown_geometry()
            now = time.perf_counter()
            if first is None and g is not None and g.result.params.metric == target:
                first = now - t0
            if (first is not None and not win.runner.busy and not win.mesh.view_runner.busy
                    and not win.debounce.isActive() and not win.tasks.busy() and win.mesh.pass_geometry is None
                    and win.result.params.metric == target):
                break
            if now - t0 > 600:
                raise RuntimeError(f"step {i} ({field}) did not finish in 600 s")
            time.sleep(0.002)
        rows.append((field, value / k.scale, first, time.perf_counter() - t0, win.mesh.last_start))
        if len(beats) > 1:
            b = np.array(beats)
            gaps.append(float(np.max(np.diff(b[:, 0]))))
            busy.append(float(np.max(np.diff(b[:, 1]))))
    timer.stop()
    return rows, (max(gaps) if gaps else float("nan")), (max(busy) if busy else float("nan"))


def main():
    from qtpy import QtWidgets

    import meshviz.ui.qtcompat  # noqa: F401

    steps = int(sys.argv[sys.argv.index("--steps") + 1]) if "--steps" in sys.argv else 21
    base = Path(sys.argv[sys.argv.index("--base") + 1]) if "--base" in sys.argv else None
    yard = [yardstick()]
    print(f"yardstick (one bare MMG2D pass, ~46 k triangles): {yard[0]:.3f} s, load average "
          f"{os.getloadavg()[0]:.1f}")
    root = Path(__file__).resolve().parents[1]
    runs = {"this branch": root} | ({f"base {base}": base} if base else {})
    times = {label: [] for label in runs}
    for _ in range(3):  # interleaved, one of each at a time
        for label, where in runs.items():
            times[label] += start_times(where, 1)
    for label, t in times.items():
        t = np.array(t)
        print(f"start ({label}), median of {len(t)}: window painted {np.median(t[:, 0]):.2f} s, "
              f"bathymetry loaded {np.median(t[:, 1]):.2f} s, first mesh shown {np.median(t[:, 2]):.1f} s "
              f"(max {t[:, 0].max():.2f} / {t[:, 1].max():.2f} / {t[:, 2].max():.1f} s)")

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from meshviz.ui.app import MainWindow
    from meshviz.ui.model.geometry import Piece

    win = MainWindow()
    win.resize(1640, 950)
    win.show()
    app.processEvents()
    win.set_camera("full")
    win.wait_for_mesh()
    print(machine(win))
    print(f"map view {tuple(win.plotter.window_size)} pixels")
    r = win.result
    print(f"coarse mesh: {r.mesh.n_vertices:,} vertices, {r.mesh.n_elements:,} triangles")
    rss_start = rss_mb()

    # -- the live remesh -----------------------------------------------------------------------------
    rows, gap, busy = live_steps(app, win, steps)
    for field, v, first, idle, how in rows:
        print(f"  slider step {field} → {v:g}: mesh of the new values shown {first:.2f} s, idle "
              f"{idle:.2f} s ({how[1]})")
    first = np.array([r[2] for r in rows])
    idle = np.array([r[3] for r in rows])
    print(f"live remesh, {len(rows)} slider steps on coarse: mesh of the new values shown median "
          f"{np.median(first):.2f} s (max {first.max():.2f}) = {np.median(first) / yard[0]:.1f}× the "
          f"yardstick; idle median {np.median(idle):.2f} s (max {idle.max():.2f}) = "
          f"{np.median(idle) / yard[0]:.1f}×; longest gap of a 20 ms heartbeat on the GUI thread "
          f"{gap * 1e3:.0f} ms, the GUI thread's own CPU time within one gap at most "
          f"{busy * 1e3:.0f} ms; load average {os.getloadavg()[0]:.1f}")
    print(f"RSS of the window: {rss_start:.0f} MB after the first mesh → {rss_mb():.0f} MB after "
          f"{len(rows) + 1} meshes (MMG2D children aside)")
    win.param_panel.set_params(replace(win.params.metric, s=0.3, h_min=6000.0, D_star=25.0))
    win.wait_for_mesh()

    if "--view-first" in sys.argv:  # the view-first table (benchmarks/bench_viewfirst.py's steps)
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from bench_viewfirst import CAMERAS, STEPS, per_camera, print_table, pump
        from bench_viewfirst import idle as all_idle

        pump(app, lambda: all_idle(win))
        vf = per_camera(app, win, CAMERAS, list(STEPS))
        print_table(vf, yard[0])
        win.set_camera("full")
        pump(app, lambda: all_idle(win))
    win.param_panel.auto.setChecked(False)
    for layer in ("hpar", "hperp", "lengthscale"):
        win.set_layer_visible(layer, True)
    win.wait_idle()

    # -- metric layers after a slider move ---------------------------------------------------------
    times, previews = [], []
    shown = []
    win.metric_shown.connect(shown.append)
    for _ in range(9):
        mp = replace(win.params.metric, h_star=win.params.metric.h_star * 1.03)  # nothing cached
        n = len(shown)
        win.last_preview_seconds = None
        win.param_panel.set_params(mp, emit=True)
        while len(shown) == n:
            app.processEvents()
            time.sleep(0.001)
        times.append(shown[-1])
        if win.last_preview_seconds is not None:
            previews.append(win.last_preview_seconds)
    print("metric layers after a slider move (3 grid layers + bathymetry): first drawn "
          + (f"(half-resolution preview) median {np.median(previews) * 1e3:.0f} ms, " if previews else "")
          + f"full resolution median {np.median(times) * 1e3:.0f} ms, max {max(times) * 1e3:.0f} ms "
          f"(the worker's metric {win._metric_seconds * 1e3:.0f} ms)")
    sl = win.param_panel.sliders["h_star"]

    def burst():  # a drag: a slider step every 50 ms, events processed all the while
        for _i in range(10):
            sl.setValue(sl.value() + 3)
            end = time.perf_counter() + 0.05
            while time.perf_counter() < end:
                app.processEvents()
                time.sleep(0.001)
        win.wait_idle()

    gap, med = heartbeat_gaps(app, win, burst)
    print(f"burst of 10 slider changes: longest gap of a 20 ms heartbeat on the GUI thread "
          f"{gap * 1e3:.0f} ms (median {med * 1e3:.0f} ms), load average {os.getloadavg()[0]:.1f}")
    rss0 = rss_mb()
    for i in range(48):
        mp = replace(win.params.metric, h_star=win.params.metric.h_star * (1.01 if i % 2 else 0.99))
        win.param_panel.set_params(mp, emit=True)
        win.wait_idle()
    print(f"RSS after 48 metric changes: {rss0:.0f} → {rss_mb():.0f} MB")
    for layer in ("hpar", "hperp", "lengthscale"):
        win.set_layer_visible(layer, False)
    win.param_panel.set_params(replace(win.params.metric, h_star=6000.0), emit=True)
    win.wait_idle()

    # -- panning -----------------------------------------------------------------------------------
    for layers in (("bathymetry",), ("bathymetry", "graticule"), ("bathymetry", "boundary"),
                   ("bathymetry", "mesh"), ("bathymetry", "mesh", "boundary", "graticule"),
                   ("beta", "boundary"), ("bathymetry", "mesh", "ellipses", "boundary")):
        win.show_only(layers)
        win.set_camera("full")
        win.wait_idle()
        fps, dt, cpu = pan_fps(win)
        print(f"pan, coarse, {'+'.join(layers)}: {fps:.1f} fps ({dt * 1e3:.0f} ms/frame wall, "
              f"{cpu * 1e3:.0f} ms CPU)")

    if "--memory" in sys.argv:
        import gc

        from meshviz.ui.model import memory

        win.param_panel.auto.setChecked(False)
        win.show_only(["bathymetry", "mesh", "beta", "hc", "boundary", "graticule"])
        win.param_panel.set_params(replace(win.params.metric, h_min=3000.0, h_star=3000.0), emit=True)
        win.wait_for_mesh()
        win.mesh.full_geometry = None  # no mesh held
        win.set_pieces()
        win.hist_panel.clear()
        win.wait_idle()
        gc.collect()
        memory.trim()
        r0 = rss_mb()
        win.start_mesh()
        win.wait_for_mesh()
        gc.collect()
        memory.trim()
        r1 = rss_mb()
        n = win.result.mesh.n_elements
        print(f"the window's memory for a mesh of {n:,} elements: {r0:.0f} → {r1:.0f} MB, "
              f"{(r1 - r0) * 2**20 / n:.0f} B per element")
        win.param_panel.set_params(replace(win.params.metric, h_min=6000.0, h_star=6000.0), emit=True)
        win.wait_for_mesh()

    if "--big" in sys.argv:
        for n in (1_714_057, 4_353_119):
            t0 = time.perf_counter()
            geom = synthetic(win, n)
            t1 = time.perf_counter()
            win.pieces = (Piece(geom),)
            for name, cam in (("mesh", "full"), ("beta", "full"), ("mesh", "hebrides"), ("beta", "hebrides")):
                win.show_only(["bathymetry", name, "graticule"])
                win.set_camera(cam)
                t2 = time.perf_counter()
                win.wait_idle(300)
                t3 = time.perf_counter()
                fps, dt, cpu = pan_fps(win, 30)
                print(f"pan, {len(geom.triangles):,} triangles ({len(geom.edges):,} edges), {name}, "
                      f"{cam}: {fps:.1f} fps ({dt * 1e3:.0f} ms/frame wall, {cpu * 1e3:.0f} ms CPU), drawn as "
                      f"{win.layers[name].modes()[0]} (ready {t3 - t2:.1f} s after the view settled)")
            print(f"  (geometry arrays built in {t1 - t0:.1f} s)")
            win.pieces = ()
            del geom
        win.set_pieces()

    if "--region" in sys.argv:
        import meshviz.ui.controllers.remesh as appmod
        from meshviz.core.params import FINE
        from meshviz.ui.cameras import BOOKMARKS

        win.show_only(["bathymetry", "beta", "boundary", "graticule"])
        win.param_panel.set_params(FINE.metric, emit=True)
        win.wait_idle()
        box = BOOKMARKS["irish-sea"]
        tiled = appmod.REGION_TILING
        for label, tiling in (("tiled (2 workers)", tiled), ("serial", None)):
            appmod.REGION_TILING = tiling
            t0 = time.perf_counter()
            win.mesh_view(box)
            win.wait_for_mesh(1200)
            dt = time.perf_counter() - t0
            rr = win.result
            print(f"mesh this view, fine, irish-sea camera box {box}, {label}: {rr.mesh.n_elements:,} "
                  f"elements in {dt:.1f} s (meshing {rr.seconds['mesh']['total']:.1f} s, gauges "
                  f"{rr.seconds['quality']:.1f} s), load average {os.getloadavg()[0]:.1f}")
        appmod.REGION_TILING = tiled

    if "--close" in sys.argv:
        from meshviz.core.params import FINE

        win.param_panel.set_params(FINE.metric, emit=True)
        win.wait_idle()
        win.start_mesh()
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 15:
            app.processEvents()
            time.sleep(0.05)
        t1 = time.perf_counter()
        win.close()
        app.processEvents()
        t2 = time.perf_counter()
        while win.runner.alive() and time.perf_counter() - t2 < 60:
            time.sleep(0.02)
        print(f"close during a fine mesh: window closed in {t2 - t1:.2f} s, every job thread "
              f"ended {time.perf_counter() - t2:.2f} s later ({len(win.runner.alive())} left)")
    else:
        win.close()
    yard.append(yardstick())
    print(f"yardstick at the end: {yard[1]:.3f} s (start {yard[0]:.3f} s), load average "
          f"{os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
