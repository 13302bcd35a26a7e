"""The metric carried into the projection, checked against geometry done without meshviz.

Eqs (2)–(7) are built in true east/north metres and carried into the CRS by the Jacobian
(``M_proj = J⁻ᵀ M_true J⁻¹``, :func:`meshviz.core.metric.paper.project`). These tests do not use that
algebra: they take a bathymetry known in closed form (linear in lon/lat), find the isobath and
the steepest descent on the ellipsoid with pyproj's geodesics, project short true displacements
with a bare pyproj transformer, and ask that their lengths in the projected tensor be their
true lengths divided by the sizes of eqs (6), (5), (7). The density integral is checked against
geodesic cell areas in a CRS that is not conformal (EPSG:4087, plate carrée, where a single
scale factor would be wrong by the secant of the latitude).
"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from meshviz.core.geo.grid import ProjectedGrid
from meshviz.core.geo.projection import Projector
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.metric.paper import MetricField
from meshviz.core.params import MetricParams

GEOD = pyproj.Geod(ellps="WGS84")
#: A steep, oblique slope at 20°W 63°N: far from UTM 30's central meridian (3°W), where the
#: meridian convergence is ≈ 15°; s = 0.05 makes the metric strongly anisotropic (r ≈ 8).
LON0, LAT0 = -20.0, 63.0
A_LON, B_LAT, D0 = 800.0, 600.0, 1500.0  # D = D0 + A (lon − LON0) + B (lat − LAT0), metres
PARAMS = MetricParams(s=0.05)


def depth_at(lon, lat):
    return D0 + A_LON * (np.asarray(lon) - LON0) + B_LAT * (np.asarray(lat) - LAT0)


@pytest.fixture(scope="module")
def linear_slope() -> Bathymetry:
    lon = np.linspace(LON0 - 0.6, LON0 + 0.6, 49)
    lat = np.linspace(LAT0 - 0.5, LAT0 + 0.5, 41)
    LON, LAT = np.meshgrid(lon, lat)
    return Bathymetry(lon, lat, -depth_at(LON, LAT), "linear slope", "elevation")


def paper_sizes(depth, slope, p=PARAMS):
    """Eqs (6), (5), (7) and the cap written out by hand: (h_par, h_perp), true metres."""
    h_par = np.clip(p.h_star * np.sqrt(depth / p.D_star), p.h_min, p.h_max)
    h_perp = np.maximum(np.minimum(h_par, p.s * np.maximum(depth, p.depth_min) / slope),
                        h_par / p.max_anisotropy)
    return h_par, h_perp


def true_frame(lon, lat, step=200.0):
    """Short true displacements along the isobath and down the slope at each (lon, lat), found on
    the ellipsoid: ((P−, P+) along, (Q−, Q+) across) as lon/lat arrays, their true lengths (m),
    and the true slope |∇D| (per metre)."""
    # the isobath: dD = A dlon + B dlat = 0 -> (dlon, dlat) ∝ (B, −A); its azimuth on the ellipsoid
    e = 1e-4 / np.hypot(A_LON, B_LAT)
    az, _, _ = GEOD.inv(lon - e * B_LAT, lat + e * A_LON, lon + e * B_LAT, lat - e * A_LON)
    ends = []
    for azimuth in (az, az + 90.0):  # along the isobath; across it (the geodesic normal)
        lo1, la1, _ = GEOD.fwd(lon, lat, azimuth, np.full_like(lon, step))
        lo0, la0, _ = GEOD.fwd(lon, lat, azimuth + 180.0, np.full_like(lon, step))
        ends.append(((lo0, la0), (lo1, la1)))
    (q0, q1) = ends[1]
    slope = np.abs(depth_at(*q1) - depth_at(*q0)) / (2 * step)
    return ends, 2 * step, slope


def metric_length2(tensor, d):
    return tensor[:, 0] * d[:, 0] ** 2 + 2 * tensor[:, 1] * d[:, 0] * d[:, 1] + tensor[:, 2] * d[:, 1] ** 2


@pytest.mark.parametrize("crs", ["EPSG:32630", "EPSG:4087", "EPSG:3035"])
def test_true_displacements_have_their_true_metric_length(linear_slope, crs):
    """Along the isobath a true step s has metric length s / h_par, down the slope s / h_perp, and
    the two are orthogonal in the metric, in a conformal CRS far from its central meridian
    (UTM 30N at 20°W), a plate carrée (EPSG:4087) and an equal-area one (EPSG:3035)."""
    to_xy = pyproj.Transformer.from_crs(4326, crs, always_xy=True)
    mf = MetricField(ProjectedGrid.from_bathymetry(linear_slope, Projector(pyproj.CRS(crs))), PARAMS)
    rng = np.random.default_rng(3)
    lon = LON0 + rng.uniform(-0.3, 0.3, 40)
    lat = LAT0 + rng.uniform(-0.25, 0.25, 40)
    (along, across), s, slope = true_frame(lon, lat)
    h_par, h_perp = paper_sizes(depth_at(lon, lat), slope)
    assert (h_par / h_perp).min() > 5  # strongly anisotropic: a turned tensor cannot pass
    tensor = mf.at(np.column_stack(to_xy.transform(lon, lat))).tensor

    def projected(ends):
        (lo0, la0), (lo1, la1) = ends
        x0, y0 = to_xy.transform(lo0, la0)
        x1, y1 = to_xy.transform(lo1, la1)
        return np.column_stack([x1 - x0, y1 - y0])

    dp, dq = projected(along), projected(across)
    np.testing.assert_allclose(np.sqrt(metric_length2(tensor, dp)), s / h_par, rtol=2e-5)
    np.testing.assert_allclose(np.sqrt(metric_length2(tensor, dq)), s / h_perp, rtol=2e-5)
    cross = (tensor[:, 0] * dp[:, 0] * dq[:, 0] + tensor[:, 1] * (dp[:, 0] * dq[:, 1] + dp[:, 1] * dq[:, 0])
             + tensor[:, 2] * dp[:, 1] * dq[:, 1])
    assert np.abs(cross / np.sqrt(metric_length2(tensor, dp) * metric_length2(tensor, dq))).max() < 1e-4


def test_long_axis_is_the_projected_isobath_in_utm(linear_slope):
    """The tensor handed to MMG2D (not ``MetricSample.direction``, computed apart) has its long
    axis along the isobath as projected: at 20°W in UTM 30N that direction is turned by the
    meridian convergence (≈ 15°) from the one in lon/lat, and J⁻ᵀ in place of J⁻¹ would turn the
    tensor the other way, 30° off."""
    to_xy = pyproj.Transformer.from_crs(4326, 32630, always_xy=True)
    mf = MetricField(ProjectedGrid.from_bathymetry(linear_slope, Projector(pyproj.CRS(32630))), PARAMS)
    lon = np.array([LON0 - 0.2, LON0, LON0 + 0.25])
    lat = np.array([LAT0 + 0.1, LAT0, LAT0 - 0.2])
    (along, _), _, _ = true_frame(lon, lat)
    (lo0, la0), (lo1, la1) = along
    x0, y0 = to_xy.transform(lo0, la0)
    x1, y1 = to_xy.transform(lo1, la1)
    iso = np.arctan2(y1 - y0, x1 - x0)
    t = mf.at(np.column_stack(to_xy.transform(lon, lat))).tensor
    M = np.stack([np.stack([t[:, 0], t[:, 1]], -1), np.stack([t[:, 1], t[:, 2]], -1)], -2)
    w, v = np.linalg.eigh(M)
    long_axis = np.arctan2(v[:, 1, 0], v[:, 0, 0])  # eigenvector of the smaller eigenvalue
    off = np.degrees(np.abs((long_axis - iso + np.pi / 2) % np.pi - np.pi / 2))
    assert off.max() < 0.2
    # the convergence is really there: in lon/lat-scaled east/north the isobath points elsewhere
    e_n = np.arctan2(-A_LON * 111.4, B_LAT * 111.4 * np.cos(np.radians(lat)))
    turn = np.degrees(np.abs((iso - e_n + np.pi / 2) % np.pi - np.pi / 2))
    assert (turn > 10).all()


@pytest.fixture(scope="module")
def flat_4087():
    """500 m everywhere over 10°W–10°E, 50°–62°N, in EPSG:4087 (plate carrée)."""
    lon, lat = np.linspace(-10.0, 10.0, 81), np.linspace(50.0, 62.0, 49)
    bathy = Bathymetry(lon, lat, np.full((49, 81), -500.0), "flat", "elevation")
    p = MetricParams(h_max=100_000.0)
    return bathy, MetricField(ProjectedGrid.from_bathymetry(bathy, Projector(pyproj.CRS(4087))), p)


def test_density_per_cell_is_geodesic_area_in_a_non_conformal_crs(flat_4087):
    """(4/√3) · true cell area / (h_par h_perp), the true area from pyproj's geodesic polygon
    area of each projected cell taken back to lon/lat; in EPSG:4087 the areal scale at 56°N is
    1.8, so a linear scale in place of its square is 34 % off."""
    bathy, mf = flat_4087
    g = mf.grid
    h = MetricParams().h_star * np.sqrt(500.0 / 25.0)  # eq. 3: 26.8 km, isotropic (flat)
    dens = mf.density_on_grid()
    to_ll = pyproj.Transformer.from_crs(4087, 4326, always_xy=True)
    rng = np.random.default_rng(5)
    jj = rng.integers(1, g.shape[0] - 1, 60)
    ii = rng.integers(1, g.shape[1] - 1, 60)
    for j, i in zip(jj, ii):
        x, y = g.x[i], g.y[j]
        cx = x + 0.5 * g.dx * np.array([-1, 1, 1, -1])
        cy = y + 0.5 * g.dy * np.array([-1, -1, 1, 1])
        clon, clat = to_ll.transform(cx, cy)
        area = abs(GEOD.polygon_area_perimeter(clon, clat)[0])
        assert dens[j, i] == pytest.approx(4 / np.sqrt(3) * area / h**2, rel=1e-3)


def test_density_integral_over_a_box_in_a_non_conformal_crs(flat_4087):
    """The whole integral against the geodesic area of the lon/lat box (the grid nodes inside
    it stand for cells that reach half a cell past it: 2 % here)."""
    bathy, mf = flat_4087
    g = mf.grid
    lon, lat = g.lonlat
    inside = (lon >= -10) & (lon <= 10) & (lat >= 50) & (lat <= 62)
    w, e, s, n = bathy.bbox
    t = np.linspace(0, 1, 101)
    ring_lon = np.r_[w + (e - w) * t, np.full(101, e), e - (e - w) * t, np.full(101, w)]
    ring_lat = np.r_[np.full(101, s), s + (n - s) * t, np.full(101, n), n - (n - s) * t]
    area = abs(GEOD.polygon_area_perimeter(ring_lon, ring_lat)[0])
    h = MetricParams().h_star * np.sqrt(500.0 / 25.0)
    assert mf.density(inside) == pytest.approx(4 / np.sqrt(3) * area / h**2, rel=0.03)
