"""Open sea and coast: a boundary segment is open exactly when it lies on the bbox edge.

Checked by plain geometry (shapely distances of each segment's midpoint and ends to the bbox
outline) on a hand-made sea whose coast meets the bbox edges, on the sea after the opening of
narrow channels, and on the bundled ETOPO-5 sea (where 4–6 coast segments leave the bbox edge).
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from meshviz.core.geo.projection import Projector, utm_crs
from meshviz.core.geo.sea import extract_domain
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.mesh import COAST, OPEN
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare


def on_outline(ring_lonlat: np.ndarray, bbox, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Per segment i → i+1: (both ends and the midpoint lie on the bbox outline, the midpoint
    does), by shapely distances to the outline, degrees."""
    w, e, s, n = bbox
    outline = shapely.LinearRing([(w, s), (e, s), (e, n), (w, n)])
    a, b = ring_lonlat, np.roll(ring_lonlat, -1, axis=0)
    d = [shapely.distance(shapely.points(p), outline) for p in (a, b, 0.5 * (a + b))]
    return (d[0] < tol) & (d[1] < tol) & (d[2] < tol), d[2] < tol


@pytest.fixture(scope="module")
def hand_sea() -> Bathymetry:
    """Water west of 6°W over 10°W–5°W, 50°–54°N (0.1° grid), land east of it, one island
    around (−8°, 52°): the coast runs from the south edge to the north edge."""
    lon = np.round(np.linspace(-10.0, -5.0, 51), 10)
    lat = np.round(np.linspace(50.0, 54.0, 41), 10)
    LON, LAT = np.meshgrid(lon, lat)
    elev = np.where(LON < -6.02, -100.0, 20.0)
    elev = np.where(np.hypot(LON + 8.0, LAT - 52.0) < 0.35, 15.0, elev)
    return Bathymetry(lon, lat, elev, "hand-made sea", "elevation")


def test_open_exactly_on_the_bbox_edge_on_a_hand_made_sea(hand_sea):
    dom = extract_domain(hand_sea, Projector(utm_crs(-7.5, 52.0)))
    ext = dom.exterior
    lying, _ = on_outline(ext.lonlat, hand_sea.bbox, 1e-9)
    np.testing.assert_array_equal(ext.tags == OPEN, lying)
    # by hand: open along the whole west side (4°) and the south and north sides from 10°W to
    # the coast (its contour lies between the nodes at 6.1°W and 6.0°W: 3.9–4.0° each)
    seg = np.roll(ext.lonlat, -1, axis=0) - ext.lonlat
    length = np.hypot(seg[:, 0], seg[:, 1])
    open_len = length[ext.tags == OPEN].sum()
    assert 4.0 + 2 * 3.9 <= open_len <= 4.0 + 2 * 4.0
    # the coast: the meridian near 6°W from edge to edge (4° of latitude)
    assert length[ext.tags == COAST].sum() == pytest.approx(4.0, abs=0.05)
    assert len(dom.islands) == 1 and (dom.islands[0].tags == COAST).all()


def test_open_exactly_on_the_bbox_edge_after_the_opening(hand_sea):
    params = COARSE
    prepared = prepare(hand_sea, params)
    dom = prepared.domain(params.metric)  # opened by channel_factor · h_min: rings rebuilt
    lying, _ = on_outline(dom.exterior.lonlat, hand_sea.bbox, 1e-6)
    np.testing.assert_array_equal(dom.exterior.tags == OPEN, lying)
    assert (dom.exterior.tags == OPEN).sum() >= 3


@pytest.mark.parametrize("opened", [False, True])
def test_open_exactly_on_the_bbox_edge_on_the_asset(coarse_prepared, opened):
    dom = coarse_prepared.domain(COARSE.metric) if opened else coarse_prepared.sea
    ext = dom.exterior
    bbox = coarse_prepared.bathymetry.bbox
    lying, mid = on_outline(ext.lonlat, bbox, 1e-6)
    np.testing.assert_array_equal(ext.tags == OPEN, lying)
    # the segments that leave the bbox edge for the coast (one end on it) are coast
    w, e, s, n = bbox
    outline = shapely.LinearRing([(w, s), (e, s), (e, n), (w, n)])
    starts = shapely.distance(shapely.points(ext.lonlat), outline) < 1e-6
    leaving = (starts ^ np.roll(starts, -1)) & ~mid
    assert leaving.sum() >= 4 and (ext.tags[leaving] == COAST).all()
    for isl in dom.islands:
        assert (isl.tags == COAST).all()
