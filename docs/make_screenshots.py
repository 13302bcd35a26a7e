"""Not a test: regenerate the explorer's figures (under xvfb-run with the venv python).

    xvfb-run -a -s "-screen 0 1920x1200x24" .venv/bin/python docs/make_screenshots.py [--fine] [--explorer]

Writes docs/screenshots/*.png; ``--fine`` also meshes the fine parameters over the Irish Sea
camera ("Mesh this view", a few minutes); ``--explorer`` only the figures of docs/explorer.md
(the window, the chart, the HC and cfl layers, the stale banner). Look at every PNG before committing it.
"""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "screenshots"
sys.path.insert(0, str(ROOT))

HEADLESS = [  # (file, meshviz gui flags)
    ("coarse_mesh_ellipses_hebrides.png",
     "--layers bathymetry,mesh,ellipses,boundary,graticule --camera hebrides --scale 2"),
    ("coarse_lengthscale.png", "--layers lengthscale,boundary,graticule"),
    ("coarse_full_beta.png", "--layers beta,boundary,graticule --caption"),
    ("coarse_anton_dohrn_anisotropy.png", "--layers anisotropy,mesh,boundary,graticule --camera anton-dohrn"),
    ("coarse_fig4_hebridean_slope.png",
     "--layers bathymetry,mesh,ellipses,boundary,graticule --camera hebridean-slope --scale 2"),
    ("fine_fig4_hebridean_slope.png", "--preset fine --view-bbox -10.6 -8.3 56.2 57.9 "
     "--layers bathymetry,mesh,boundary,graticule --camera hebridean-slope --scale 2 --caption"),
]


def headless():
    for name, flags in HEADLESS:
        cmd = [sys.executable, "-m", "meshviz", "gui", *flags.split(), "--screenshot", str(OUT / name)]
        print(" ".join(cmd[1:]))
        subprocess.run(cmd, check=True, cwd=ROOT)


def interactive(fine: bool):
    import numpy as np
    from qtpy import QtWidgets

    import meshviz.ui.qtcompat  # noqa: F401

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from meshviz.core.params import FINE
    from meshviz.ui.app import MainWindow, WindowOptions

    win = MainWindow(options=WindowOptions(interactive_errors=False))
    for dock in win.docks.values():
        dock.hide()
    win.resize(1200, 900)
    win.show()
    app.processEvents()
    win.set_camera("full")
    win.wait_for_mesh()
    # prisms over the Hebrides, with a section across the shelf break at 57°N
    win.set_camera("hebrides")
    win.wait_idle()
    pw = win.open_prisms()
    pw.resize(1100, 900)
    win.wait_idle()
    pw.colour.setCurrentText("hc")
    proj = win.prepared.projector
    (x0, x1), (y0, y1) = proj.forward(np.array([-10.5, -7.0]), np.array([57.0, 57.0]))
    win.set_section((x0, y0), (x1, y1))
    win.wait_idle()
    pw.save_screenshot(OUT / "prisms_hebrides_hc.png")
    print("prisms_hebrides_hc.png:", pw.message.text())
    win.set_camera("hebrides")
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
    win.save_map_screenshot(OUT / "section_line_hebrides.png", 1)
    pw.close()
    win.clear_section()
    if fine:
        win.show_only(["bathymetry", "mesh", "beta", "boundary", "graticule"])
        win.param_panel.auto.setChecked(False)
        win.param_panel.set_params(FINE.metric)
        win.wait_idle()
        win.set_camera("irish-sea")
        win.wait_idle()
        win.mesh_view()
        win.wait_for_mesh(3600)
        r = win.result
        print(f"fine view mesh: {r.mesh.n_elements:,} elements, {r.seconds}")
        win.set_camera("irish-sea")
        win.save_map_screenshot(OUT / "fine_view_irish_sea.png", 1, caption=True)
        win.set_camera("full")
        win.save_map_screenshot(OUT / "fine_view_in_the_coarse_map.png", 1)
    win.close()


def explorer():
    """The figures of docs/explorer.md."""
    import time

    from qtpy import QtWidgets

    import meshviz.ui.qtcompat  # noqa: F401

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication([])
    from meshviz.ui.app import MainWindow, WindowOptions

    win = MainWindow(options=WindowOptions(interactive_errors=False))
    win.resize(1400, 900)
    win.show()
    app.processEvents()
    win.set_camera("full")
    win.wait_for_mesh()
    win.save_window_screenshot(OUT / "explorer_window.png")
    win.save_map_screenshot(OUT / "explorer_chart_full.png", 1)
    win.show_only(["hc", "boundary", "graticule"])
    win.set_camera("hebridean-slope")
    win.save_map_screenshot(OUT / "explorer_hc_hebridean_slope.png", 1)
    cfl_figure(win)
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
    win.set_camera("hebrides")
    win.wait_idle()
    win.param_panel.set_value("s", 0.25)
    while not win.runner.busy:  # the mesh for s = 0.25 is being made: the s = 0.3 one is stale
        app.processEvents()
        time.sleep(0.01)
    win.save_map_screenshot(OUT / "explorer_stale_banner.png", 1)
    win.wait_for_mesh()
    win.close()


def cfl_figure(win):
    """The cfl layer around the element that limits the time step, its outline in cyan."""
    from meshviz.ui.cameras import lonlat_box_to_xy

    g = win.shown_geometry()
    lon, lat = g.result.mesh.lonlat[g.triangles[g.cfl_limiting[0]]].mean(axis=0)
    win.show_only(["cfl", "mesh", "boundary", "graticule"])
    win.frame_box(lonlat_box_to_xy(win.prepared.projector, (lon - 0.6, lon + 0.6, lat - 0.35, lat + 0.35)))
    win.save_map_screenshot(OUT / "explorer_cfl_limiting.png", 1)
    print(f"explorer_cfl_limiting.png: dt_max {g.dt_max:.3g} s at {lon:.2f}°E {lat:.2f}°N, "
          f"{len(g.cfl_limiting)} elements within 1.2 × dt_max")


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    if "--explorer" in sys.argv:
        explorer()
        sys.exit(0)
    if "--no-headless" not in sys.argv:
        headless()
    interactive("--fine" in sys.argv)
    explorer()
