"""D, ∇D and the Jacobian on a projected grid (meshviz.core.geo.grid), against independent
references: scipy's bilinear interpolator, the closed-form gradient of an analytic depth in
true metres (WGS 84 radii of curvature in closed form), pyproj's own projection factors and
geodesic distances."""

from __future__ import annotations

import math

import numpy as np
import pyproj
import pytest
from scipy.interpolate import RegularGridInterpolator

from meshviz.core.geo.grid import ProjectedGrid, bilinear, finest_spacing, source_gradient
from meshviz.core.geo.projection import Projector
from meshviz.core.inputs.bathymetry import Bathymetry

A, F = 6378137.0, 1 / 298.257223563
E2 = F * (2 - F)


def radii(lat):
    s = np.sin(np.radians(lat))
    return A * (1 - E2) / (1 - E2 * s * s) ** 1.5, A / np.sqrt(1 - E2 * s * s)


def depth_field(lon, lat):
    """An analytic depth, m: a plane in lon/lat plus a bump (everywhere > 0)."""
    return 500.0 + 80.0 * (lon + 8.0) - 40.0 * (lat - 56.0) + 30.0 * np.sin(lon) * np.cos(2 * lat)


def grad_field(lon, lat):
    """Its gradient per true metre (east, north): ∂D/∂λ / (N cos φ), ∂D/∂φ / M."""
    d_dlon = 80.0 + 30.0 * np.cos(lon) * np.cos(2 * lat)  # per degree
    d_dlat = -40.0 - 60.0 * np.sin(lon) * np.sin(2 * lat)
    m, n = radii(lat)
    return (np.degrees(d_dlon) / (n * np.cos(np.radians(lat))), np.degrees(d_dlat) / m)


@pytest.fixture(scope="module")
def bathy():
    lon = np.linspace(-9.0, -7.0, 161)
    lat = np.linspace(55.5, 56.5, 81)
    LON, LAT = np.meshgrid(lon, lat)
    return Bathymetry(lon, lat, -depth_field(LON, LAT), "analytic", "elevation")


def test_bilinear_is_scipys():
    rng = np.random.default_rng(4)
    y, x = np.sort(rng.uniform(0, 10, 12)), np.sort(rng.uniform(-5, 5, 15))
    v = rng.normal(size=(12, 15, 3))
    pts = np.column_stack([rng.uniform(y[0], y[-1], 500), rng.uniform(x[0], x[-1], 500)])
    np.testing.assert_allclose(bilinear((y, x), v, pts),
                               RegularGridInterpolator((y, x), v)(pts), rtol=1e-12, atol=1e-12)
    v2 = v[..., 0].copy()
    v2[3, 4] = np.nan
    got = bilinear((y, x), v2, pts)
    want = RegularGridInterpolator((y, x), v2)(pts)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))


def test_the_source_gradient_is_the_closed_form_in_true_metres(bathy):
    depth, east, north = source_gradient(bathy)
    LON, LAT = np.meshgrid(bathy.lon, bathy.lat)
    ge, gn = grad_field(LON, LAT)
    np.testing.assert_allclose(depth, depth_field(LON, LAT))
    # second-order differences on a 1/80° grid: within 1e-4 relative of the closed form
    np.testing.assert_allclose(east, ge, rtol=2e-4)
    np.testing.assert_allclose(north, gn, rtol=2e-4, atol=1e-9)
    # land and missing data are 0 m deep
    b = Bathymetry(bathy.lon[:5], bathy.lat[:4], np.array([[np.nan, 10.0, -5.0, -5.0, -5.0]] * 4),
                   "x", "elevation")
    assert source_gradient(b)[0][0].tolist() == [0.0, 0.0, 5.0, 5.0, 5.0]


def test_the_projected_grid_samples_d_its_gradient_and_the_jacobian(bathy):
    proj = Projector(pyproj.CRS.from_epsg(32629))
    g = ProjectedGrid.from_bathymetry(bathy, proj, 1500.0)
    assert g.dx == g.dy == 1500.0
    rng = np.random.default_rng(1)
    lon, lat = rng.uniform(-8.8, -7.2, 400), rng.uniform(55.6, 56.4, 400)
    x, y = pyproj.Transformer.from_crs(4326, 32629, always_xy=True).transform(lon, lat)
    d, grad, jac = g.sample(np.column_stack([x, y]))
    np.testing.assert_allclose(d, depth_field(lon, lat), rtol=2e-4)
    ge, gn = grad_field(lon, lat)
    np.testing.assert_allclose(grad[:, 0], ge, rtol=3e-3)
    np.testing.assert_allclose(grad[:, 1], gn, rtol=3e-3, atol=1e-6)
    # J: projected metres per true metre; for UTM its columns are k times a rotation by the
    # meridian convergence γ (pyproj's own factors)
    f = pyproj.Proj(pyproj.CRS.from_epsg(32629)).get_factors(lon, lat)
    k = np.asarray(f.meridional_scale)
    gamma = np.radians(np.asarray(f.meridian_convergence))
    np.testing.assert_allclose(np.sqrt(np.abs(np.linalg.det(jac))), k, rtol=1e-5)
    np.testing.assert_allclose(jac[:, 1, 0], k * np.sin(gamma), rtol=1e-3, atol=1e-6)  # north's x
    np.testing.assert_allclose(jac[:, 0, 0], k * np.cos(gamma), rtol=1e-5)
    # a window samples what the whole grid does
    sub = g.window((float(x.min()), float(x.max()), float(y.min()), float(y.max())))
    assert sub.shape[0] < g.shape[0] or sub.shape[1] < g.shape[1]
    np.testing.assert_allclose(sub.sample(np.column_stack([x, y]))[0], d, rtol=1e-13)
    # outside the grid: the nearest edge value
    far = np.array([[g.x[0] - 1e5, g.y[0] - 1e5], [g.x[-1] + 1e5, g.y[-1] + 1e5], [g.x[-1], g.y[-1]]])
    d_far = g.sample(far)[0]
    assert d_far[0] == g.depth[0, 0]
    assert d_far[1] == pytest.approx(g.depth[-1, -1], rel=1e-5) and d_far[2] == pytest.approx(g.depth[-1, -1], rel=1e-5)


def test_finest_spacing_is_east_west_at_the_latitude_farthest_from_the_equator(bathy):
    """On the mean sphere (R = 6371.0088 km), as the docstring's "approximate" says; within
    0.5 % of the ellipsoid's (pyproj's geodesic)."""
    dlon = bathy.lon[1] - bathy.lon[0]
    far = 56.5
    want = math.radians(dlon) * 6_371_008.8 * math.cos(math.radians(far))
    assert finest_spacing(bathy) == pytest.approx(want, rel=1e-12)
    geod = pyproj.Geod(ellps="WGS84")
    assert finest_spacing(bathy) == pytest.approx(geod.inv(-8.0, far, -8.0 + dlon, far)[2], rel=5e-3)
