"""The tidal metric: built in true east/north and carried into the projection by the grid's
Jacobian, r by hand, the shelf blend, and meshes whose elements follow the major axis while
rotary and deep regions stay as the bathymetry makes them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyproj
import pytest

from meshviz.core.gauges.anisotropy import element_sizes, implied_metric
from meshviz.core.geo.projection import radii_of_curvature
from meshviz.core.metric.paper import unproject
from meshviz.core.metric.tensors import sizes
from meshviz.core.metric.tides.tidalmetric import shelf_weight
from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain
from tests import synthetic_tides as syn

METRIC = dataclasses.replace(COARSE.metric, **syn.CHANNEL_CASE_SIZES)
BASE = dataclasses.replace(COARSE, metric=METRIC)
#: Two channel points (rectilinear tide, ratio 20), a rotary one and a deep one, degrees.
LON = np.array([-6.0, -5.0, -6.0, -8.8])
LAT = np.array([53.5, 53.6, 55.6, 53.5])


def _angle_diff(a, b):
    """|a − b| for axes (mod 180°), radians in, degrees out."""
    return np.degrees(np.abs(((a - b + np.pi / 2) % np.pi) - np.pi / 2))


def _prepared_metric(case, crs=None):
    bathy, path = case
    params = dataclasses.replace(BASE, tides=TideParams(path=path, tidal_fraction=0.25),
                                 domain=dataclasses.replace(BASE.domain, crs=crs))
    prep = prepare(bathy, params)
    x, y = prep.projector.forward(LON, LAT)
    return prep, prep.metric(params.metric, params.tides), np.column_stack([x, y])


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


@pytest.mark.slow  # two runs, with and without tides (runs)
def test_r_is_the_fraction_of_the_axis_ratio_and_follows_the_major_axis(runs):
    r = runs["tides"]
    m = r.mesher_metric  # the tidal one: paper ∩ tidal
    x, y = r.prepared.projector.forward(LON, LAT)
    xy = np.column_stack([x, y])
    # channel (ratio 1 / 0.05 = 20, fraction 0.25 → 5), rotary (0.5 / 0.48 → 1), deep (D 2500 m → 1)
    assert m.anisotropy_at(xy) == pytest.approx([5.0, 5.0, 1.0, 1.0], rel=0.03)
    s = m.at(xy[:2])
    # in the channel the combined metric is the tidal one: h_par of eq. 6, h_perp = h_par / 5
    assert s.anisotropy == pytest.approx([5.0, 5.0], rel=0.03)
    assert s.h_par == pytest.approx(m.bathymetric.at(xy[:2]).h_par, rel=1e-3)
    # its long axis is the major axis turned into the grid by pyproj's meridian convergence
    gamma = pyproj.Proj(r.prepared.grid.crs).get_factors(LON[:2], LAT[:2]).meridian_convergence
    want = np.radians(syn.channel_inclination(LON[:2]) + np.asarray(gamma))
    assert _angle_diff(np.arctan2(s.direction[:, 1], s.direction[:, 0]), want).max() < 1.0
    # rotary and deep: the bathymetric metric exactly
    tb = m.bathymetric.tensor_at(xy[2:])
    assert m.tensor_at(xy[2:]) == pytest.approx(tb, rel=1e-12)


@pytest.mark.slow  # two runs, with and without tides (runs)
def test_with_tides_mmg2d_gets_the_intersection_and_the_headline_stays_the_papers(runs):
    from meshviz.core.metric.paper import MetricField
    from meshviz.core.metric.tides.tidalmetric import TidalMetric

    r = runs["tides"]
    assert isinstance(r.mesher_metric, TidalMetric)
    assert isinstance(r.metric, MetricField) and r.metric is not r.mesher_metric
    assert r.quality.label == "paper" and r.quality_mesher.label == "paper ∩ tidal"
    # the channel's elements are ~5× finer across than the paper's metric alone asks: against
    # that metric they look badly shaped, against what MMG2D was handed they are good
    assert r.quality_mesher.summary()["beta"]["mean"] > r.quality.summary()["beta"]["mean"] + 0.1


def test_the_jacobian_turns_the_major_axis_by_a_large_meridian_convergence(case):
    """UTM zone 32 (central meridian 9°E), 14–15° east of the channel: γ ≈ −12°, a rotation the
    tidal metric gets from the grid's Jacobian alone."""
    prep, m, xy = _prepared_metric(case, "EPSG:32632")
    gamma = np.asarray(pyproj.Proj(prep.grid.crs).get_factors(LON[:2], LAT[:2]).meridian_convergence)
    assert np.abs(gamma).min() > 11.0
    d = m.at(xy[:2]).direction
    want = np.radians(syn.channel_inclination(LON[:2]) + gamma)
    assert _angle_diff(np.arctan2(d[:, 1], d[:, 0]), want).max() < 0.5


def test_a_non_conformal_crs_keeps_true_sizes_and_shears_the_axis_by_hand(case):
    """EPSG:4087 (equidistant cylindrical, x = a λ, y = a φ) stretches east 1.7× more than north
    at 53.5°N; sizes stay true metres and the projected axis is the hand-mapped one (45.6° from
    east drawn at 31.3°)."""
    _, utm, xy_utm = _prepared_metric(case)
    _, eqc, xy_eqc = _prepared_metric(case, "EPSG:4087")
    a, b = utm.at(xy_utm[:2]), eqc.at(xy_eqc[:2])
    assert b.h_par == pytest.approx(a.h_par, rel=0.02)
    assert b.h_perp == pytest.approx(a.h_perp, rel=0.03)
    mr, nr = radii_of_curvature(LAT[:2])
    th = np.radians(syn.channel_inclination(LON[:2]))
    ax = 6_378_137.0
    want = np.arctan2(np.sin(th) * ax / mr, np.cos(th) * ax / (nr * np.cos(np.radians(LAT[:2]))))
    assert _angle_diff(np.arctan2(b.direction[:, 1], b.direction[:, 0]), want).max() < 1.0
    assert _angle_diff(want, th).min() > 5.0  # the shear is not negligible


def _true_long_axis(result, sel):
    """Each selected element's long axis in true east/north, and its realised r."""
    mesh = result.mesh
    c = mesh.points[mesh.triangles[sel]].mean(axis=1)
    jac = result.prepared.grid.sample(c)[2]
    d = sizes(unproject(implied_metric(mesh.points, mesh.triangles[sel]), jac))[2]
    return d, element_sizes(mesh.points, mesh.triangles[sel], jac)[2], c


@pytest.mark.slow  # two runs, with and without tides (runs)
def test_elements_follow_the_major_axis_where_r_is_at_least_2(runs):
    r = runs["tides"]
    mesh = r.mesh
    c = mesh.points[mesh.triangles].mean(axis=1)
    sel = r.mesher_metric.anisotropy_at(c) >= 2.0
    assert sel.sum() > 500
    long_axis, realised, cs = _true_long_axis(r, sel)
    lon, _ = r.prepared.projector.inverse(cs[:, 0], cs[:, 1])
    diff = _angle_diff(np.arctan2(long_axis[:, 1], long_axis[:, 0]),
                       np.radians(syn.channel_inclination(lon)))
    assert np.median(diff) < 10.0
    # and they are elongated as asked: median realised anisotropy near the metric's 5
    assert 3.0 < np.median(realised) < 7.0


def _region_counts(result, lon_lat_test):
    c = result.mesh.points[result.mesh.triangles].mean(axis=1)
    lon, lat = _lonlat(result, c)
    return int(lon_lat_test(lon, lat).sum())


@pytest.mark.slow  # two runs, with and without tides (runs)
def test_rotary_and_deep_regions_are_unchanged(runs):
    b, t = runs["bathymetry"], runs["tides"]
    rotary = lambda lon, lat: (lat > syn.ROTARY_LAT + 0.3) & (lon > syn.SLOPE_LON[1] + 0.3)  # noqa: E731
    deep = lambda lon, lat: lon < syn.SLOPE_LON[0] - 0.1  # noqa: E731
    g = t.mesher_metric.grid
    X, Y = np.meshgrid(g.x, g.y)
    nodes = np.column_stack([X.ravel(), Y.ravel()])
    lon, lat = _lonlat(t, nodes)
    for region in (rotary, deep):
        # the metric there is the bathymetry's, to the last bit (tidal r = 1 or deep water)
        at = nodes[region(lon, lat)]
        assert len(at) > 50
        np.testing.assert_array_equal(t.mesher_metric.tensor_at(at), b.mesher_metric.tensor_at(at))
        # and so the mesh, within the meshing's own spread: the channel next door doubles the
        # elements and moves the region's border. Measured (scratch, last-bit changes of the
        # metric, k = 0..5 ulps): without tides 1 179-1 190 rotary and 1 748-1 768 deep
        # elements, with them 1 154 and 1 743 (2.1-3.0 % and 0.3-1.4 % apart)
        nb, nt = _region_counts(b, region), _region_counts(t, region)
        assert nb > 80
        assert abs(nt - nb) <= 0.04 * nb, (nb, nt)
    assert t.mesh.n_elements > 1.5 * b.mesh.n_elements  # the channel did change

    def slope_anisotropy(result):
        mesh = result.mesh
        c = mesh.points[mesh.triangles].mean(axis=1)
        d = result.prepared.grid.sample(c)[0]
        sel = (d > 300) & (d < 2000)
        return np.median(_true_long_axis(result, sel)[1]), sel.sum()

    (rb, nb), (rt, nt) = slope_anisotropy(b), slope_anisotropy(t)
    assert nb > 50
    assert rt == pytest.approx(rb, rel=0.1)
