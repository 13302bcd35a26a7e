"""Headless ``launch(LaunchOptions(..., screenshot=PATH))``."""

import pytest

pytestmark = pytest.mark.gui

PNG = b"\x89PNG\r\n\x1a\n"


def _size(path):
    data = path.read_bytes()
    assert data[:8] == PNG
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_launch_screenshot_no_mesh(qapp, tmp_path):
    from meshviz.ui.launch import LaunchOptions, launch

    out = tmp_path / "bathy.png"
    assert launch(LaunchOptions(layers="bathymetry,boundary", camera="irish-sea", screenshot=out)) == 0
    w, h = _size(out)
    assert w > 200 and h > 200
    out2 = tmp_path / "bathy2.png"  # the same camera: the map has the same shape
    assert launch(LaunchOptions(layers=["lengthscale", "boundary"], camera="irish-sea", screenshot=out2, scale=2)) == 0
    w2, h2 = _size(out2)
    assert (w2, h2) == (2 * w, 2 * h)


def test_launch_screenshot_with_mesh(qapp, tmp_path):
    from meshviz.ui.launch import LaunchOptions, launch

    out = tmp_path / "mesh.png"
    assert launch(LaunchOptions(layers="beta,hc,boundary", camera="anton-dohrn", screenshot=out)) == 0  # --layers hc
    w, h = _size(out)
    assert w > 200 and h > 200


def test_launch_rejects_bad_arguments(qapp, tmp_path):
    from meshviz.core.errors import MeshvizError
    from meshviz.ui.launch import LaunchOptions, launch

    with pytest.raises(MeshvizError):
        launch(LaunchOptions(layers="nope", screenshot=tmp_path / "x.png"))
    with pytest.raises(MeshvizError):
        launch(LaunchOptions(camera="atlantis", screenshot=tmp_path / "x.png"))
    with pytest.raises(MeshvizError):
        launch(LaunchOptions(preset="medium", screenshot=tmp_path / "x.png"))


def test_the_window_is_up_before_the_bathymetry_is_read(qapp, tmp_path):
    """The constructor returns at once; the bathymetry is read by a worker, the map saying so."""
    import os

    if os.environ.get("QT_QPA_PLATFORM") == "offscreen":
        pytest.skip("the VTK view is blank offscreen: run under xvfb-run")
    from meshviz.ui.app import MainWindow, WindowOptions

    win = MainWindow(options=WindowOptions(interactive_errors=False, auto_mesh=False))
    try:
        win.show()
        qapp.processEvents()
        assert win.prepared is None and win.loading.busy
        assert win.decorations().banner.startswith("opening ")
        assert win.loading.progress.isVisible()
        assert win.wait_loaded()
        assert win.prepared is not None and win.decorations().banner is None
        assert not win.loading.progress.isVisible()
    finally:
        win.close()
        qapp.processEvents()


def test_a_bad_bathymetry_at_launch_is_one_error(qapp, tmp_path):
    from meshviz.core.errors import MeshvizError
    from meshviz.ui.launch import LaunchOptions, launch

    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(MeshvizError, match="bad.nc"):
        launch(LaunchOptions(bathymetry=bad, layers="bathymetry", screenshot=tmp_path / "x.png"))
    assert not (tmp_path / "x.png").exists()
