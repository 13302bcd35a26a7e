"""Polar caps, boxes across a pole and near-polar boxes (issue 27): the CRS chosen for them, the
Jacobian where the east/north frame turns, and one planar sea with no boundary along 180°.

Checked against what does not come from meshviz: pyproj's own scale factors (Proj.get_factors)
for the Jacobian, and the geodesic area of the cap's circle (pyproj.Geod) for the sea.
"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.geo.projection import Projector, default_crs
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.mesh import OPEN
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare


@pytest.mark.parametrize("bbox, cell, epsg", [
    ((-20, 13, 43, 63), (0, 0), 32630),             # the paper's box: UTM of its centre, as before
    ((-30, 30, 70, 84), (0, 0), 32631),             # near-polar, within UTM: UTM
    ((-180, 179.917, 80, 89.958), (1 / 12, 1 / 12), 32661),  # a cap of a global 5′ grid
    ((-180, 180, -90, -60), (0, 0), 32761),         # the Antarctic
    ((170, 190, 85, 90), (0, 0), 32661),            # a box across the pole's meridians
    ((0, 60, 80, 86), (0, 0), 32661),               # beyond UTM's 84°N
    ((0, 200, 10, 30), (0, 0), 32661),              # wider than 180°
])
def test_the_crs_chosen(bbox, cell, epsg):
    assert default_crs(bbox, cell).to_epsg() == epsg


@pytest.mark.parametrize("bbox, why", [
    ((-180, 180, 60, 80), "spans all 360° of longitude but reaches no pole"),
    ((-180, 180, -90, 90), "reaches both poles"),
    ((0, 200, -10, 30), "needs a polar projection .* but crosses the equator: give a --crs"),
    ((-10, 10, -5, 88), "crosses the equator"),
])
def test_boxes_no_planar_map_fits_are_refused(bbox, why):
    with pytest.raises(ParameterError, match=why):
        default_crs(bbox)


def test_the_jacobian_up_to_the_pole():
    """|J| at points up to 1 mm from the pole against pyproj's own scale factor k (a conformal
    CRS: J = k R, both singular values k): within 1e-6."""
    p = Projector(pyproj.CRS.from_epsg(32661))
    lon = np.array([0.0, 45.0, 135.0, -90.0, 179.99, 10.0, 70.0])
    lat = np.array([85.0, 89.9, 89.95, 89.99, 89.999, 89.99999, 89.9999999])
    J = p.jacobian(lon, lat)
    k = pyproj.Proj(p.crs).get_factors(lon, lat).meridional_scale
    s = np.linalg.svd(J, compute_uv=False)
    np.testing.assert_allclose(s, np.column_stack([k, k]), rtol=1e-6)


def _cap(south_cap: bool = False) -> Bathymetry:
    """A global 1° × 0.5° grid's polar part, cell-centred (it stops half a cell short of the
    pole): 3000 m deep, with an island at 85°N 30°E (north) or land round the pole (south)."""
    lon = np.arange(0.0, 360.0, 1.0)
    if south_cap:
        lat = np.arange(-89.75, -59.9, 0.5)
    else:
        lat = np.arange(60.25, 90.0, 0.5)
    LON, LAT = np.meshgrid(lon, lat)
    z = np.full(LON.shape, -3000.0)
    if south_cap:
        z = np.where(LAT < -78 + 3 * np.sin(np.radians(3 * LON)), 1500.0, z)
    else:
        z = np.where(np.hypot((LON - 30) * np.cos(np.radians(85)), LAT - 85) < 1.0, 200.0, z)
    return Bathymetry(lon, lat, z, "cap", "elevation")


def _circle_area(lat: float) -> float:
    lon = np.linspace(-180, 180, 3601)[:-1]
    area, _ = pyproj.Geod(ellps="WGS84").polygon_area_perimeter(lon, np.full(lon.size, lat))
    return abs(area)


def test_a_polar_cap_is_one_sea_without_a_seam():
    """The cap from 75°N, read across the 0°/360° seam and up to (half a cell short of) the
    pole: one disc in UPS North, its edge the circle of its first row, all open, labelled open-south; the
    island its one hole; no boundary along any meridian (the seam) and none at the pole; the
    sea's area that of the circle minus the island."""
    cap = _cap().subset((-180, 180, 75, 90))
    prepared = prepare(cap, COARSE)
    sea = prepared.sea
    assert prepared.projector.crs.to_epsg() == 32661
    ext = sea.exterior
    assert (ext.tags == OPEN).all()
    south = cap.bbox[2]  # the grid's first row inside the box
    np.testing.assert_allclose(ext.lonlat[:, 1], south, atol=1e-7)  # only the circle
    assert len(sea.islands) == 1 and (sea.islands[0].tags != OPEN).all()
    assert np.abs(sea.islands[0].lonlat[:, 1] - 85).max() < 1.1  # the island, not the pole
    assert set(np.unique(ext.labels)) == {12}  # open-south
    island = sea.islands[0].area
    assert sea.area == pytest.approx(_circle_area(south) - island, rel=2e-4)
    # the grid reaches the pole: the projected grid covers the disc, D everywhere 3000 m
    g = prepared.grid
    d, _, j = g.sample(np.array([[2_000_000.0, 2_000_000.0]]))  # the pole in UPS
    assert d[0] == pytest.approx(3000.0) and np.linalg.svd(j[0], compute_uv=False) == pytest.approx(
        [0.994, 0.994], rel=1e-4)


def test_the_antarctic_is_an_island_of_a_south_polar_sea():
    cap = _cap(south_cap=True).subset((-180, 180, -90, -65))
    sea = prepare(cap, COARSE).sea
    ext = sea.exterior
    assert (ext.tags == OPEN).all()
    np.testing.assert_allclose(ext.lonlat[:, 1], cap.bbox[3], atol=1e-7)
    assert len(sea.islands) == 1
    land = sea.islands[0]
    assert (land.tags != OPEN).all() and land.lonlat[:, 1].max() < -74.5  # the coast at -78 ± 3
    assert set(np.unique(ext.labels)) == {14}  # open-north


def test_a_box_across_the_pole_has_its_sides_and_no_top():
    """170°E–170°W from 85°N to the pole: a wedge whose west and east sides meet at the pole; no
    coast there (the pole is on both sides)."""
    cap = _cap().subset((170, 190, 85, 90))
    sea = prepare(cap, COARSE).sea
    ext = sea.exterior
    assert (ext.tags == OPEN).all()
    names = {int(k): v for k, v in sea.tagged.names.items()}
    assert set(names.values()) == {"open-west", "open-south", "open-east"}


def test_tides_near_a_pole_are_refused():
    """The tidal ellipses are read in east/north, which a polar grid turns: refused, not meshed
    in the wrong frame."""
    import dataclasses

    from meshviz.core.params import TideParams

    params = dataclasses.replace(COARSE, tides=TideParams(path="atlas"))
    with pytest.raises(ParameterError, match="tides are not supported within a few hundred km of "
                                             "a pole"):
        prepare(_cap().subset((-180, 180, 75, 90)), params)
