"""The tidal field on the projected grid (meshviz.core.metric.tides.field): a uniform ellipse
everywhere comes out as itself at every wet node (semi-axes, direction, ratio by hand), nodes
beyond the tide's grid are invalid; the outlines drawn are ellipses of those axes."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from meshviz.core.geo.grid import ProjectedGrid
from meshviz.core.geo.projection import Projector
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.metric.tides.currents import TidalCurrents
from meshviz.core.metric.tides.ellipse import from_ellipse
from meshviz.core.metric.tides.field import TidalField


@pytest.fixture(scope="module")
def grid():
    lon, lat = np.linspace(-8.0, -6.0, 41), np.linspace(55.0, 56.0, 21)
    b = Bathymetry(lon, lat, -100.0 * np.ones((21, 41)), "flat", "elevation")
    return ProjectedGrid.from_bathymetry(b, Projector(pyproj.CRS.from_epsg(32629)), 5000.0)


LON, LAT = np.arange(-9.0, -4.9, 0.1), np.arange(54.0, 57.05, 0.1)


def _uniform(major, minor, inc, lon=LON, lat=LAT):
    u, v = from_ellipse(np.full((lat.size, lon.size), major), minor, inc)
    return TidalCurrents(lon, lat, u, v, np.ones(u.shape, bool), "m2", "synthetic", "hand", "velocity")


def test_a_uniform_ellipse_everywhere(grid):
    f = TidalField.from_currents(_uniform(1.2, 0.3, 60.0), grid)
    assert f.valid.all()
    np.testing.assert_allclose(f.major, 1.2, rtol=1e-9)
    np.testing.assert_allclose(f.minor, 0.3, rtol=1e-9)
    np.testing.assert_allclose(f.ratio, 4.0, rtol=1e-9)
    a = f.direction
    angle = np.degrees(np.arctan2(a[..., 1], a[..., 0])) % 180.0
    np.testing.assert_allclose(angle, 60.0, atol=1e-6)  # true east/north, whatever the grid


def test_nodes_beyond_the_tide_are_invalid(grid):
    east_only = _uniform(1.0, 0.1, 0.0, lon=np.arange(-7.0, -4.9, 0.1))
    f = TidalField.from_currents(east_only, grid)
    lon, _ = grid.lonlat
    assert f.valid[lon > -6.9].all() and not f.valid[lon < -7.2].any()
    assert (f.major[~f.valid] == 0).all() and (f.ratio[~f.valid] == 1).all()


def test_outlines_are_ellipses_of_the_axes(grid):
    f = TidalField.from_currents(_uniform(2.0, 0.5, 30.0), grid)
    jac = np.tile(np.eye(2), grid.shape + (1, 1))
    out = f.outlines(jac, np.array([3]), np.array([4]), scale=1000.0, n=64)[0]
    th = np.radians(30.0)
    a, b = np.array([np.cos(th), np.sin(th)]), np.array([-np.sin(th), np.cos(th)])
    # in the axes' frame the outline is (x / 2000)² + (y / 500)² = 1
    x, y = out @ a, out @ b
    np.testing.assert_allclose((x / 2000.0) ** 2 + (y / 500.0) ** 2, 1.0, rtol=1e-9)
