"""The tidal metric: rotation into the projection, r by hand, the shelf blend, and meshes whose
elements follow the major axis while rotary and deep regions stay as the bathymetry makes them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyproj
import pytest

from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain
from meshviz.core.quality import implied_metric
from meshviz.core.spd import sizes
from meshviz.core.tides import synthetic as syn
from meshviz.core.tides.frame import jacobian, meridian_convergence
from meshviz.core.tides.metric import shelf_weight

METRIC = dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0)
BASE = dataclasses.replace(COARSE, metric=METRIC)


def test_jacobian_rotates_by_the_meridian_convergence_where_it_is_large():
    """UTM zone 30 at 20°W, 60°N: 17° from the central meridian, γ ≈ −14.8°."""
    crs = pyproj.CRS.from_epsg(32630)
    lon, lat = -20.0, 60.0
    gamma = float(meridian_convergence(crs, lon, lat))
    # spherical hand formula tan γ = tan Δλ · sin φ (Δλ = −17°), good to ~0.01° here
    assert gamma == pytest.approx(np.degrees(np.arctan(np.tan(np.radians(-17.0)) * np.sin(np.radians(60.0)))), abs=0.02)
    J = jacobian(crs, lon, lat)
    north = J @ [0.0, 1.0]
    # true north, seen in the grid, is γ counter-clockwise of grid north (clockwise angle −γ)
    assert np.degrees(np.arctan2(north[0], north[1])) == pytest.approx(-gamma, abs=1e-6)
    # and against finite differences of the transformation along geodesics of 100 m
    fwd = pyproj.Transformer.from_crs(4326, crs, always_xy=True)
    geod = pyproj.Geod(ellps="WGS84")
    x0, y0 = fwd.transform(lon, lat)
    for az, col in ((0.0, 1), (90.0, 0)):
        lo, la, _ = geod.fwd(lon, lat, az, 100.0)
        x1, y1 = fwd.transform(lo, la)
        assert J[:, col] == pytest.approx([(x1 - x0) / 100.0, (y1 - y0) / 100.0], abs=2e-5)


def test_shelf_weight_blends_below_tidal_depth():
    p = TideParams(path="x", tidal_depth=200.0, blend_width=50.0)
    w = shelf_weight(np.array([100.0, 150.0, 175.0, 200.0, 3000.0]), p)
    assert w == pytest.approx([1.0, 1.0, 0.5, 0.0, 0.0])


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    bathy, model = syn.channel_case()
    d = syn.write_otis(model, tmp_path_factory.mktemp("otis"))
    return bathy, str(d)


@pytest.fixture(scope="module")
def runs(case):
    bathy, path = case
    out = {}
    for name, tides in (("bathymetry", TideParams()), ("tides", TideParams(path=path, tidal_fraction=0.25))):
        params = dataclasses.replace(BASE, tides=tides)
        out[name] = drain(iter_run(prepare(bathy, params), params))
    return out


def _lonlat(result, xy):
    return result.prepared.projector.inverse(xy[:, 0], xy[:, 1])


def test_r_is_the_fraction_of_the_axis_ratio_and_follows_the_major_axis(runs):
    r = runs["tides"]
    m = r.metric
    lon = np.array([-6.0, -5.0, -6.0, -8.8])
    lat = np.array([53.5, 53.6, 55.6, 53.5])
    x, y = r.prepared.projector.forward(lon, lat)
    xy = np.column_stack([x, y])
    an = m.anisotropy_at(xy)
    # channel (ratio 1 / 0.05 = 20, fraction 0.25 → 5), rotary (0.5 / 0.48 → 1), deep (D 2500 m → 1)
    assert an == pytest.approx([5.0, 5.0, 1.0, 1.0], rel=0.03)
    # the combined long axis is the major axis, turned into the grid by the meridian convergence
    s = m.at(xy[:2])
    for k in range(2):
        gamma = float(meridian_convergence(r.prepared.grid.crs, lon[k], lat[k]))
        true = np.radians(syn.channel_inclination(lon[k]))  # counter-clockwise from east
        grid_angle = true + np.radians(gamma)  # true north is γ counter-clockwise of grid north
        got = np.arctan2(s.direction[k, 1], s.direction[k, 0])
        assert abs(((got - grid_angle + np.pi / 2) % np.pi) - np.pi / 2) < np.radians(1.0)
    # rotary and deep: the bathymetric metric exactly
    tb = m.bathymetric.tensor_at(xy[2:])
    assert m.tensor_at(xy[2:]) == pytest.approx(tb, rel=1e-12)


def test_elements_follow_the_major_axis_where_r_is_at_least_2(runs):
    r = runs["tides"]
    mesh = r.mesh
    c = mesh.points[mesh.triangles].mean(axis=1)
    an = r.metric.anisotropy_at(c)
    sel = an >= 2.0
    assert sel.sum() > 500
    long_axis = sizes(implied_metric(mesh.points, mesh.triangles[sel]))[2]
    lon, lat = _lonlat(r, c[sel])
    gamma = meridian_convergence(r.prepared.grid.crs, lon, lat)
    want = np.radians(syn.channel_inclination(lon) + gamma)
    got = np.arctan2(long_axis[:, 1], long_axis[:, 0])
    diff = np.degrees(np.abs(((got - want + np.pi / 2) % np.pi) - np.pi / 2))
    assert np.median(diff) < 10.0
    # and they are elongated as asked: median realised anisotropy near the metric's 5
    lam = np.linalg.eigvalsh(np.stack([implied_metric(mesh.points, mesh.triangles[sel])[:, [0, 1]],
                                       implied_metric(mesh.points, mesh.triangles[sel])[:, [1, 2]]], 1))
    realised = np.sqrt(lam[:, 1] / lam[:, 0])
    assert 3.0 < np.median(realised) < 7.0


def _region_counts(result, lon_lat_test):
    c = result.mesh.points[result.mesh.triangles].mean(axis=1)
    lon, lat = _lonlat(result, c)
    return int(lon_lat_test(lon, lat).sum())


def test_rotary_and_deep_regions_are_unchanged(runs):
    b, t = runs["bathymetry"], runs["tides"]
    rotary = lambda lon, lat: (lat > syn.ROTARY_LAT + 0.3) & (lon > syn.SLOPE_LON[1] + 0.3)  # noqa: E731
    deep = lambda lon, lat: lon < syn.SLOPE_LON[0] - 0.1  # noqa: E731
    for region in (rotary, deep):
        nb, nt = _region_counts(b, region), _region_counts(t, region)
        assert nb > 80
        assert abs(nt - nb) <= 0.02 * nb, (nb, nt)
    assert t.mesh.n_elements > 1.5 * b.mesh.n_elements  # the channel did change

    def slope_anisotropy(result):
        mesh = result.mesh
        c = mesh.points[mesh.triangles].mean(axis=1)
        d, _, _ = result.prepared.grid.sample(c)
        sel = (d > 300) & (d < 2000)
        im = implied_metric(mesh.points, mesh.triangles[sel])
        lam = np.linalg.eigvalsh(np.stack([im[:, [0, 1]], im[:, [1, 2]]], 1))
        return np.median(np.sqrt(lam[:, 1] / lam[:, 0])), sel.sum()

    (rb, nb), (rt, nt) = slope_anisotropy(b), slope_anisotropy(t)
    assert nb > 50
    assert rt == pytest.approx(rb, rel=0.1)


def test_implied_metric_by_hand():
    # right isosceles triangle with legs 2 along x and 1 along y: edges (2,0), (-2,1), (0,-1)
    m = implied_metric(np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]]), np.array([[0, 1, 2]]))
    # eᵀMe = 1: 4 m11 = 1, m22 = 1, 4 m11 − 4 m12 + m22 = 1 → m11 = 1/4, m22 = 1, m12 = 1/4
    assert m[0] == pytest.approx([0.25, 0.25, 1.0])
