"""The sea (meshviz.core.geo.sea) from a hand-made grid: the water connected to the open ocean,
islands as holes (largest first, clockwise), water bodies apart from it dropped with their area,
small islands dropped by area, the sea's area; checked with pyproj's geodesic areas and shapely
on the lon/lat polygons drawn by hand. (Which segments are open: test_domain_tags.py.)"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest
import shapely

from meshviz.core.errors import DomainError
from meshviz.core.geo.projection import Projector, utm_crs
from meshviz.core.geo.sea import extract_domain
from meshviz.core.inputs.bathymetry import Bathymetry

GEOD = pyproj.Geod(ellps="WGS84")
STEP = 0.05


def _grid():
    """0.05° over 10°W–4°W, 50°–54°N: sea west of 5.5°W; a square island 8.5–7.5°W × 51.5–52.5°N,
    a smaller one 9.3–9.1°W × 53.0–53.2°N; a lake on land at 5–4.5°W × 52–52.5°N."""
    lon = np.round(np.arange(-10.0, -4.0 + 1e-9, STEP), 10)
    lat = np.round(np.arange(50.0, 54.0 + 1e-9, STEP), 10)
    LON, LAT = np.meshgrid(lon, lat)
    z = np.where(LON < -5.5 - 1e-9, -50.0, 30.0)
    big = (LON > -8.5 + 1e-9) & (LON < -7.5 - 1e-9) & (LAT > 51.5 + 1e-9) & (LAT < 52.5 - 1e-9)
    small = (LON > -9.3 + 1e-9) & (LON < -9.1 - 1e-9) & (LAT > 53.0 + 1e-9) & (LAT < 53.2 - 1e-9)
    lake = (LON > -5.0 + 1e-9) & (LON < -4.5 - 1e-9) & (LAT > 52.0 + 1e-9) & (LAT < 52.5 - 1e-9)
    z = np.where(big | small, 20.0, z)
    z = np.where(lake, -10.0, z)
    return Bathymetry(lon, lat, z, "hand", "elevation")


def _area(poly) -> float:
    a, _ = GEOD.geometry_area_perimeter(shapely.geometry.polygon.orient(shapely.segmentize(poly, 0.01), 1.0))
    return abs(a)


@pytest.fixture(scope="module")
def sea():
    b = _grid()
    return b, extract_domain(b, Projector(utm_crs(-7.0, 52.0)))


def test_the_sea_is_the_water_connected_to_the_open_ocean(sea):
    b, dom = sea
    ext = shapely.Polygon(dom.exterior.lonlat)
    # the 0 m isobath lies where the elevation interpolates to 0 between the last water node
    # (−5.55°, −50 m) and the first land node (−5.5°, +30 m): 5/8 of the cell east, −5.51875°
    box = shapely.box(-10.0, 50.0, -5.51875, 54.0)
    assert ext.symmetric_difference(box).area < 1e-4 * box.area
    assert shapely.LinearRing(dom.exterior.lonlat).is_ccw
    # the lake is not part of it, and is counted
    assert not ext.contains(shapely.Point(-4.75, 52.25))
    assert dom.dropped_bodies == 1
    # a quarter of a cell beyond its outer water nodes (−10 m against +30 m), corners cut
    lake = shapely.box(-4.9625, 52.0375, -4.5375, 52.4625)
    assert dom.dropped_bodies_area == pytest.approx(_area(lake), rel=0.01)


def test_islands_are_holes_largest_first_and_clockwise(sea):
    _, dom = sea
    assert len(dom.islands) == 2
    big, small = (shapely.Polygon(r.lonlat) for r in dom.islands)
    assert big.contains(shapely.Point(-8.0, 52.0)) and small.contains(shapely.Point(-9.2, 53.1))
    assert dom.islands[0].area > dom.islands[1].area
    assert all(not shapely.LinearRing(r.lonlat).is_ccw for r in dom.islands)
    for r in dom.islands:
        assert r.area == pytest.approx(_area(shapely.Polygon(r.lonlat)), rel=1e-6)
    # the sea's area: its outline less the islands, each by pyproj
    assert dom.area == pytest.approx(_area(shapely.Polygon(dom.exterior.lonlat)) - sum(r.area for r in dom.islands),
                                     rel=1e-6)
    # in projected metres the same polygon
    assert len(dom.polygon.interiors) == 2
    xy = np.column_stack(dom.projector.forward(np.array([-6.5, -8.0, -5.0]), np.array([51.0, 52.0, 52.25])))
    assert dom.contains(xy).tolist() == [True, False, False]  # sea, island, lake


def test_small_islands_are_dropped_by_area_and_come_back(sea):
    _, dom = sea
    small_area = dom.islands[1].area
    assert len(dom.with_min_island_area(small_area).islands) == 2  # "smaller than" drops: not equal
    fewer = dom.with_min_island_area(small_area * 1.01)
    assert len(fewer.islands) == 1 and fewer.dropped_islands == 1
    assert fewer.area == pytest.approx(dom.area + small_area)
    again = fewer.with_min_island_area(0.0)
    assert len(again.islands) == 2


def test_a_grid_of_land_has_no_sea():
    b = Bathymetry(np.arange(0.0, 1.01, 0.5), np.arange(0.0, 1.01, 0.5), np.full((3, 3), 5.0), "dry", "e")
    with pytest.raises(DomainError, match="holds no sea"):
        extract_domain(b, Projector(utm_crs(0.5, 0.5)))
