"""The map reads like a chart (issue 16, item 7): graticule spacing from the view with labels on
four sides, degrees and minutes when zoomed in, a north arrow, no-data distinct from land, the map
filling its frame in every camera; and the small findings of item 8."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from qtpy import QtWidgets

from meshviz.ui.layers import NODATA_COLOUR

from .conftest import wait_idle

pytestmark = pytest.mark.gui


def _colour_count(img, rgb, tol=12):
    target = (np.asarray(rgb) * 255 + 0.5).astype(int)
    return int((np.abs(img.reshape(-1, 3).astype(int) - target).sum(axis=1) <= tol).sum())


def test_graticule_labels_on_four_sides_and_minutes_when_zoomed(win, qtbot):
    win.show_only(["bathymetry", "boundary", "graticule"])
    win.set_camera("full")
    wait_idle(qtbot, win)
    deco = win.decorations()
    assert {e for e, _, _ in deco.labels} == {"bottom", "top", "left", "right"}
    full = {t for _, _, t in deco.labels}
    assert {"10°W", "0°", "50°N", "55°N"} <= full and not any("′" in t for t in full)
    lon_step, lat_step = win.layers["graticule"].step
    assert lon_step in (2.0, 5.0) and lat_step in (2.0, 5.0)  # not 10° over the whole box
    win.set_camera("hebridean-slope")
    wait_idle(qtbot, win)
    deco = win.decorations()
    zoomed = {t for _, _, t in deco.labels}
    assert {e for e, _, _ in deco.labels} == {"bottom", "top", "left", "right"}
    assert any(re.fullmatch(r"\d+°\d\d′[NW]", t) for t in zoomed), zoomed
    assert win.layers["graticule"].step[0] < 1.0 and win.layers["graticule"].step[1] < 1.0
    # labels are painted in all four margins of the export
    img = win.map_image()
    r = win.frame.export_map_rect()
    x0, x1, y0, y1 = int(r.left()), int(r.right()), int(r.top()), int(r.bottom())
    dark = img.astype(int).sum(axis=-1) < 200
    assert dark[y0:y1, : x0 - 6].sum() > 100 and dark[y0:y1, x1 + 6: x1 + 50].sum() > 100
    assert dark[y1 + 5: y1 + 18, x0:x1].sum() > 100 and dark[max(y0 - 16, 0): y0 - 5, x0:x1].sum() > 100


def _true_north_angle(projector, lon, lat):
    """Screen angle of true north, clockwise from up, by a finite step north in pyproj (not the
    Jacobian the map uses)."""
    x0, y0 = projector.forward(np.array([lon]), np.array([lat]))
    x1, y1 = projector.forward(np.array([lon]), np.array([lat + 1e-3]))
    return math.atan2(float(x1[0] - x0[0]), float(y1[0] - y0[0]))


def test_north_arrow_points_to_true_north(win, qtbot, monkeypatch):
    import meshviz.ui.app as appmod
    from meshviz.ui.cameras import lonlat_box_to_xy
    from meshviz.ui.widgets.mapframe import arrow_points

    win.show_only(["bathymetry", "boundary", "graticule"])
    proj = win.prepared.projector
    # far west of the projection's central meridian, where north leans most
    win.frame_box(lonlat_box_to_xy(proj, (-19.5, -15.5, 58.5, 61.0)))
    wait_idle(qtbot, win)
    vb = win.view_box_km()
    cx, cy = 0.5 * (vb[0] + vb[1]) * 1e3, 0.5 * (vb[2] + vb[3]) * 1e3
    lon, lat = proj.inverse(np.array([cx]), np.array([cy]))
    expect = _true_north_angle(proj, float(lon[0]), float(lat[0]))
    assert abs(math.degrees(expect)) > 10  # a real test of the direction
    assert win.decorations().north == pytest.approx(expect, abs=math.radians(0.2))
    with_arrow = win.map_image()
    monkeypatch.setattr(appmod, "north_angle", lambda *a: None)
    without = win.map_image()
    diff = np.abs(with_arrow.astype(int) - without.astype(int)).sum(axis=-1) > 60
    r = win.frame.export_map_rect()
    ys, xs = np.nonzero(diff)
    assert len(xs) > 60
    # every changed pixel is in the map's top-right corner
    assert xs.min() > r.right() - 80 and ys.max() < r.top() + 90
    # the shaft (the changed pixels within 11 px of the arrow's centre: not the head, not the
    # N) lies along the expected direction, not the grid's up nor the mirror image
    tail, tip = arrow_points(r, expect)
    c = np.array([0.5 * (tail.x() + tip.x()), 0.5 * (tail.y() + tip.y())])
    p = np.column_stack([xs, ys]) + 0.5 - c
    shaft = p[np.hypot(p[:, 0], p[:, 1]) < 11]
    assert len(shaft) > 30
    w, v = np.linalg.eigh(np.cov(shaft.T))
    ax = v[:, np.argmax(w)]  # the shaft's axis, screen x right, y down
    drawn = math.atan2(ax[0], -ax[1])
    off = (math.degrees(drawn - expect) + 90) % 180 - 90  # an axis: modulo 180°
    assert abs(off) < 3, (math.degrees(drawn), math.degrees(expect))
    # and it points that way: the head (a filled triangle) is at the tip's end

    def ink(pt, rad=6):
        return int(diff[int(pt.y()) - rad:int(pt.y()) + rad + 1, int(pt.x()) - rad:int(pt.x()) + rad + 1].sum())

    assert ink(tip) > 1.5 * ink(tail)


def test_no_data_is_not_land(win, qtbot):
    from meshviz.ui.layers import LAND_GREY, NODATA_COLOUR

    win.show_only(["bathymetry"])
    win.set_camera("full")
    wait_idle(qtbot, win)
    img = win.vtk_image()
    assert np.abs(np.subtract(LAND_GREY, NODATA_COLOUR)).sum() * 255 > 60
    assert _colour_count(img, LAND_GREY) > 2000 and _colour_count(img, NODATA_COLOUR) > 2000
    # at a point beyond the bathymetry's box (21°W is west of its 20°W) and on land
    ren = win.plotter.renderer
    h = img.shape[0]

    def pixel(lon, lat):
        x, y = win.prepared.projector.forward(np.array([lon]), np.array([lat]))
        ren.SetWorldPoint(x[0] * 1e-3, y[0] * 1e-3, 0.0, 1.0)
        ren.WorldToDisplay()
        dx, dy, _ = ren.GetDisplayPoint()
        return img[h - 1 - int(round(dy)), int(round(dx))].astype(int)

    nodata = (np.asarray(NODATA_COLOUR) * 255 + 0.5).astype(int)
    land = (np.asarray(LAND_GREY) * 255 + 0.5).astype(int)
    assert np.abs(pixel(-21.0, 62.5) - nodata).sum() <= 12
    assert np.abs(pixel(2.0, 47.0) - land).sum() <= 12  # central France
    # the bathymetry legend names both
    lg = win.layers["bathymetry"].legend()
    assert [name for name, _ in lg.swatches] == ["land", "no data"]
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])


def test_the_map_fills_its_frame_in_every_camera(win, qtbot):
    from meshviz.ui.cameras import BOOKMARKS

    win.show_only(["bathymetry"])
    for name in BOOKMARKS:
        win.set_camera(name)
        wait_idle(qtbot, win)
        img = win.vtk_image()
        white = (img.reshape(-1, 3) >= 254).all(axis=1).mean()
        assert white < 0.002, f"{name}: {100 * white:.2f} % of the map is blank"
        # the map takes the whole room beside the docks, and the frame's rectangle is the map's
        room, rect = win.frame.room(), win.frame.map_rect()
        assert (rect.width(), rect.height()) == (room.width(), room.height()), name
        assert rect.width() == img.shape[1] and rect.height() == img.shape[0]
        # past the grid's edge (the full extent is wider than the grid) the map says "no data"
        if name == "full":
            nodata = np.round(np.array(NODATA_COLOUR) * 255)
            share = (np.abs(img.reshape(-1, 3) - nodata) <= 2).all(axis=1).mean()
            assert 0.0 < share < 0.6
    win.set_camera("full")
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])


def test_small_findings(win, qtbot, tmp_path, monkeypatch):
    from meshviz.ui.model.describe import format_info

    # the element panel prints the hemisphere as the readout does
    text = format_info({"element": 1, "vertices": [1, 2, 3], "beta": 0.9, "b": [1, 1, 1],
                        "gamma": [1, 1, 1], "lonlat": (-9.031, 57.25), "depth": 100.0,
                        "h_par": 6e3, "h_perp": 3e3})
    assert "9.031°W 57.250°N" in text and "−9.031" not in text and "-9.031" not in text
    # the spin box shows 0.08551 whole
    panel = win.param_panel
    old = panel.params
    panel.auto.setChecked(False)
    try:
        panel.set_value("s", 0.08551)
        spin = panel.spins["s"]
        qtbot.wait(50)
        assert spin.text() == "0.08551"
        room = spin.lineEdit().width()
        assert room >= spin.fontMetrics().horizontalAdvance("0.08551"), room
    finally:
        panel.set_params(old)
        wait_idle(qtbot, win)
        panel.auto.setChecked(True)
    # an unknown CRS in a parameter file names the file
    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical", lambda *a, **k: calls.append(a))
    p = tmp_path / "crs.toml"
    p.write_text('[domain]\ncrs = "EPSG:99999999"\n')
    assert not win.load_params_file(p)
    assert "crs.toml" in calls[-1][2] and "EPSG:99999999" in calls[-1][2]


def test_prism_colour_bar_labels():
    from meshviz.ui.widgets.prismwindow import label_format

    assert label_format(5.0, 2390.0) % 2390.0 == "2390" and label_format(5.0, 2390.0) % 342.0 == "342"
    assert label_format(0.0, 3.2) % 0.5 == "0.50" and label_format(1.0, 45.0) % 12.34 == "12.3"


def test_gui_help_lists_the_cameras(capsys):
    from meshviz.cli import main
    from meshviz.ui.cameras import BOOKMARKS

    assert main(["gui", "--help"]) == 0
    out = re.sub(r"-\s+", "-", " ".join(capsys.readouterr().out.split()))  # argparse wraps at "-"
    for name in BOOKMARKS:
        assert name in out, name
