"""Not a test: timings of the GUI (run under xvfb-run with the venv python).

    xvfb-run -a -s "-screen 0 1280x1024x24" .venv/bin/python benchmarks/bench_gui.py [--big]

Prints the metric-layer update time after a parameter change, the frame time of panning the
map with the coarse mesh shown, and with ``--big`` the same for a ~1.7 M triangle synthetic mesh.
"""

import sys
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import meshviz.ui.qtcompat  # noqa: E402,F401
from qtpy import QtWidgets  # noqa: E402


def pan_fps(win, frames=40):
    cam = win.plotter.camera
    fx, fy, fz = cam.GetFocalPoint()
    px, py, pz = cam.GetPosition()
    step = cam.GetParallelScale() / 50
    win.plotter.render()
    t0 = time.perf_counter()
    for i in range(frames):
        d = step * (i % 20 - 10)
        cam.SetFocalPoint(fx + d, fy, fz)
        cam.SetPosition(px + d, py, pz)
        win.plotter.render()
    dt = (time.perf_counter() - t0) / frames
    return 1.0 / dt, dt


def main():
    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from meshviz.ui.app import MainWindow

    win = MainWindow()
    win.show()
    app.processEvents()
    win.set_camera("full")
    win.wait_for_mesh()
    win.param_panel.auto.setChecked(False)
    r = win.result
    print(f"coarse mesh: {r.mesh.n_vertices} vertices, {r.mesh.n_elements} triangles")
    for layer in ("hpar", "hperp", "lengthscale"):
        win.set_layer_visible(layer, True)
    times, core = [], []
    for i in range(5):
        mp = replace(win.params.metric, h_star=win.params.metric.h_star * 1.03)
        win.set_metric_params(mp)  # fresh parameters: nothing cached
        times.append(win.last_metric_seconds)
        mp2 = replace(mp, h_star=mp.h_star * 1.001)
        t0 = time.perf_counter()
        win.prepared.metric(mp2).on_grid
        core.append(time.perf_counter() - t0)
    print(f"metric update (3 grid layers visible + bathymetry, incl. render): "
          f"median {np.median(times) * 1e3:.0f} ms; of which core on_grid ≈ {np.median(core) * 1e3:.0f} ms")
    for layer in ("hpar", "hperp", "lengthscale"):
        win.set_layer_visible(layer, False)
    for layers in (("bathymetry", "mesh", "boundary"), ("beta", "boundary"),
                   ("mesh", "ellipses", "boundary")):
        win.show_only(layers)
        fps, dt = pan_fps(win)
        print(f"pan, coarse, {'+'.join(layers)}: {fps:.1f} fps ({dt * 1e3:.1f} ms/frame), "
              f"view {win.plotter.window_size}")
    if "--big" in sys.argv:
        # ~1.7 M triangles: a structured triangulation of the sea's bounding box
        g = win.prepared.grid
        nx, ny = 925, 925
        x = np.linspace(g.x[0], g.x[-1], nx)
        y = np.linspace(g.y[0], g.y[-1], ny)
        X, Y = np.meshgrid(x, y)
        pts = np.column_stack([X.ravel(), Y.ravel()])
        i = np.arange(nx - 1)[None, :] + nx * np.arange(ny - 1)[:, None]
        i = i.ravel()
        tri = np.concatenate([np.column_stack([i, i + 1, i + nx + 1]),
                              np.column_stack([i, i + nx + 1, i + nx])])
        e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        e.sort(axis=1)
        edges = np.unique(e, axis=0)
        mesh = SimpleNamespace(points=pts, triangles=tri, n_vertices=len(pts), n_elements=len(tri))
        q = SimpleNamespace(edges=edges, beta=np.random.default_rng(0).random(len(tri)),
                            gamma=np.random.default_rng(1).random(len(edges)))
        fake = SimpleNamespace(mesh=mesh, quality=q)
        from meshviz.ui.layers import Scene

        sc = Scene(win.prepared, win.metric_field, fake)
        t0 = time.perf_counter()
        win.layers["mesh"].update(sc)
        win.layers["beta"].update(sc)
        print(f"big mesh: {len(tri):,} triangles, {len(edges):,} edges; layer build "
              f"{time.perf_counter() - t0:.1f} s")
        for name in ("mesh", "beta"):
            win.show_only([name])
            win.layers[name].set_visible(True)
            fps, dt = pan_fps(win, 10)
            print(f"pan, big, {name}: {fps:.2f} fps ({dt * 1e3:.0f} ms/frame)")
    win.close()


if __name__ == "__main__":
    main()
