"""The numpy rasterisers of the level-of-detail layers, the graticule and legend arithmetic (no window)."""

import numpy as np
import pytest

from meshviz.ui.model.lonlatlines import choose_step, edge_labels, label, lines, view_steps
from meshviz.ui.model.raster import map_colours, raster_segments, raster_triangles
from meshviz.ui.widgets.legend import nice_length, scale_bar_length, ticks

RED = np.array([255, 0, 0, 255], np.uint8)


def test_triangle_pixel_centre_rule():
    # 4 × 4 image over [0, 4]²: pixel (j, i) centred at (i + .5, j + .5).
    xy = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]])
    img = raster_triangles(xy, np.array([[0, 1, 2]]), RED[None], (0, 4, 0, 4), (4, 4))
    hit = img[..., 3] > 0
    # centres with x + y <= 4 are inside (on the hypotenuse too): i + j <= 3
    expect = np.add.outer(np.arange(4), np.arange(4)) <= 3
    assert np.array_equal(hit, expect)
    # clockwise gives the same pixels
    img2 = raster_triangles(xy, np.array([[0, 2, 1]]), RED[None], (0, 4, 0, 4), (4, 4))
    assert np.array_equal(img2[..., 3] > 0, expect)


def test_sub_pixel_triangle_vanishes_and_row_zero_is_bottom():
    xy = np.array([[0.1, 0.1], [0.3, 0.1], [0.1, 0.3], [0.0, 3.0], [4.0, 3.0], [0.0, 4.0]])
    img = raster_triangles(xy, np.array([[0, 1, 2], [3, 4, 5]]), np.stack([RED, RED]),
                           (0, 4, 0, 4), (4, 4))
    assert img[0, 0, 3] == 0             # contains no pixel centre
    assert img[3, 0, 3] == 255           # the top row (y in 3..4) is row 3
    assert img[..., 3].sum() // 255 == 2  # centres (0.5, 3.5) and (1.5, 3.5) only


def test_segments_dda_and_clipping():
    xy = np.array([[0.5, 0.5], [3.5, 0.5], [0.5, 0.5], [0.5, 3.5], [-100.0, 2.5], [100.0, 2.5]])
    img = raster_segments(xy, np.array([[0, 1], [2, 3], [4, 5]]), RED, (0, 4, 0, 4), (4, 4))
    hit = img[..., 3] > 0
    expect = np.zeros((4, 4), bool)
    expect[0, :] = True   # the horizontal segment, row 0
    expect[:, 0] = True   # the vertical one, column 0
    expect[2, :] = True   # the long one, clipped to the image: every pixel of row 2
    assert np.array_equal(hit, expect)
    wide = raster_segments(xy[:2], np.array([[0, 1]]), RED, (0, 4, 0, 4), (4, 4), width=2)
    assert (wide[..., 3] > 0).sum() == 8  # rows 0 and 1


def test_map_colours():
    table = np.array([[0, 0, 0, 255], [255, 255, 255, 255]], np.uint8)
    c = map_colours(np.array([0.0, 0.2, 0.8, 1.0, np.nan, 5.0]), table, (0.0, 1.0))
    assert c[:, 0].tolist() == [0, 0, 255, 255, 0, 255]
    assert c[4, 3] == 0  # NaN is transparent


def test_graticule_labels_on_a_plain_grid():
    class Identity:  # x = lon·1e5, y = lat·1e5 metres
        def forward(self, lon, lat):
            return np.asarray(lon) * 1e5, np.asarray(lat) * 1e5

    assert choose_step(30.0) == 5.0 and choose_step(3.0) == 0.5 and choose_step(0.3) == 5 / 60
    gl = lines(Identity(), (-12.0, 2.0, 50.0, 60.0), 5.0)
    assert sorted(g.value for g in gl if g.kind == "lon") == [-10.0, -5.0, 0.0]
    assert sorted(g.value for g in gl if g.kind == "lat") == [50.0, 55.0, 60.0]
    labs = edge_labels(gl, (-11e5, 1e5, 51e5, 59e5))
    on = {edge: {t: round(f, 4) for e, f, t in labs if e == edge} for edge in ("bottom", "top", "left", "right")}
    # meridians at the bottom and the top, parallels on the left and the right
    assert on["bottom"] == on["top"] == {"10°W": round(1 / 12, 4), "5°W": 0.5, "0°": round(11 / 12, 4)}
    assert on["left"] == on["right"] == {"55°N": 0.5}
    # degrees and minutes off whole degrees
    assert label("lat", -3.5) == "3°30′S" and label("lon", 7.25) == "7°15′E"
    assert label("lon", -(3 + 5 / 60)) == "3°05′W" and label("lat", 57.0) == "57°N" and label("lon", 0.0) == "0°"
    # minute steps land on whole minutes (no 57.4999…)
    fine = lines(Identity(), (-6.1, -5.4, 57.05, 57.6), 10 / 60)
    assert [label("lat", g.value) for g in fine if g.kind == "lat"] == ["57°10′N", "57°20′N", "57°30′N"]
    assert [label("lon", g.value) for g in fine if g.kind == "lon"] == ["6°W", "5°50′W", "5°40′W", "5°30′W"]


def test_graticule_spacing_follows_the_view():
    class Identity:  # x = lon·1e5, y = lat·1e5 metres
        def forward(self, lon, lat):
            return np.asarray(lon) * 1e5, np.asarray(lat) * 1e5

        def inverse(self, x, y):
            return np.asarray(x) / 1e5, np.asarray(y) / 1e5

    # the whole box, 30° × 20° on 720 × 480 pixels: at most 720 / 60 = 12 meridians and
    # 480 / 60 = 8 parallels are labelled apart enough: 5° each (2° would give 15 and 10)
    assert view_steps(Identity(), (-20e5, 10e5, 43e5, 63e5), (720, 480)) == (5.0, 5.0)
    # zoomed to 1° × 0.5°: 5′ for both (2′ would give 30 meridians, 15 parallels)
    assert view_steps(Identity(), (-6e5, -5e5, 57e5, 57.5e5), (720, 480)) == (5 / 60, 5 / 60)
    # the same view on a quarter of the pixels: the labels need a coarser step
    assert view_steps(Identity(), (-6e5, -5e5, 57e5, 57.5e5), (180, 120)) == (20 / 60, 15 / 60)


def test_ticks_and_scale_bar():
    assert ticks(0.0, 1.0, False) == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    assert ticks(5.0, 5675.0, True) == [10.0, 100.0, 1000.0]
    assert nice_length(730.0) == 500.0 and nice_length(0.37) == 0.2
    km, px = scale_bar_length(1000.0, 500.0, 1.0)  # 2 km per pixel
    assert km == 200.0 and px == pytest.approx(100.0)
    km, px = scale_bar_length(1000.0, 500.0, 1.04)  # projected km are 4 % long here
    assert km == 200.0 and px == pytest.approx(104.0)
