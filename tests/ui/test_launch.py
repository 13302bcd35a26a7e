"""Headless ``launch(..., screenshot=PATH)``."""

import pytest

pytestmark = pytest.mark.gui

PNG = b"\x89PNG\r\n\x1a\n"


def _size(path):
    data = path.read_bytes()
    assert data[:8] == PNG
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_launch_screenshot_no_mesh(qapp, tmp_path):
    from meshviz.ui.launch import launch

    out = tmp_path / "bathy.png"
    assert launch(layers="bathymetry,boundary", camera="irish-sea", screenshot=out) == 0
    w, h = _size(out)
    assert w > 200 and h > 200
    out2 = tmp_path / "bathy2.png"
    assert launch(layers=["lengthscale", "boundary"], screenshot=out2, scale=2) == 0
    w2, h2 = _size(out2)
    assert (w2, h2) == (2 * w, 2 * h)


def test_launch_screenshot_with_mesh(qapp, tmp_path):
    from meshviz.ui.launch import launch

    out = tmp_path / "mesh.png"
    assert launch(layers="beta,boundary", camera="anton-dohrn", screenshot=out) == 0
    w, h = _size(out)
    assert w > 200 and h > 200


def test_launch_rejects_bad_arguments(qapp, tmp_path):
    from meshviz.core.errors import MeshvizError
    from meshviz.ui.launch import launch

    with pytest.raises(MeshvizError):
        launch(layers="nope", screenshot=tmp_path / "x.png")
    with pytest.raises(MeshvizError):
        launch(camera="atlantis", screenshot=tmp_path / "x.png")
    with pytest.raises(MeshvizError):
        launch(preset="medium", screenshot=tmp_path / "x.png")
