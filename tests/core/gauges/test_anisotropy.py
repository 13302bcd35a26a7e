"""Realised anisotropy: implied metrics on hand cases, and the shelf break of Fig. 2 kept."""

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.gauges.anisotropy import REGIONS, Region, element_sizes, implied_metric
from meshviz.core.metric.tensors import from_sizes
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


def test_implied_metric_of_an_equilateral_triangle_is_the_metric_it_was_mapped_from():
    th = np.radians(25.0)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    unit = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])
    pts = 5e5 + unit @ (R @ np.diag([12_000.0, 1_500.0])).T  # h_par 12 km along 25°, h_perp 1.5 km
    t = implied_metric(pts, np.array([[0, 1, 2]]))
    expected = from_sizes(np.array([[np.cos(th), np.sin(th)]]), np.array([12_000.0]), np.array([1_500.0]))
    assert t == pytest.approx(expected, rel=1e-9)
    h_par, h_perp, r = element_sizes(pts, np.array([[0, 1, 2]]))
    assert (h_par[0], h_perp[0], r[0]) == pytest.approx((12_000.0, 1_500.0, 8.0), rel=1e-9)
    # through a Jacobian (projected metres per true metre) the sizes come back in true metres
    jac = np.array([[[2.0, 0.0], [0.0, 2.0]]])
    assert element_sizes(pts, np.array([[0, 1, 2]]), jac)[1][0] == pytest.approx(750.0)


def test_regions_are_data_and_validated():
    assert {r.name for r in REGIONS} >= {"hebridean-slope", "anton-dohrn", "rockall",
                                         "porcupine-bank", "biscay-slope"}
    with pytest.raises(ParameterError, match="W < E"):
        Region("bad", (-8.0, -10.0, 55.0, 56.0))


def test_the_region_table_in_true_km_against_geodesic_sizes(synthetic_bathymetry):
    """Equilateral triangles of side 3 km laid out in EPSG:4087 (plate carrée: 1.7 times too
    long east–west at 55°N, so true sizes differ from projected ones) over a region box. The
    table's figures for the elements in the box are those of the elements' sizes measured on
    the ellipsoid (pyproj geodesics, tests/independent.py), in km; the metric's are its own grid
    nodes' in the box, in km too."""
    import pyproj

    from meshviz.core.gauges.anisotropy import region_table
    from meshviz.core.mesh import Mesh
    from tests.independent import true_element_sizes

    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0),
        domain=dataclasses.replace(COARSE.domain, crs="EPSG:4087"))
    prep = prepare(synthetic_bathymetry, params)
    metric = prep.metric(params.metric)
    proj = prep.projector
    box = (-7.9, -7.1, 55.2, 55.9)
    region = Region("box", box, (0.0, 1e4))  # every depth counts: the box alone selects
    (x0, x1), (y0, y1) = (proj.forward(np.array([box[0] - 0.2, box[1] + 0.2]),
                                       np.array([box[2] - 0.2, box[3] + 0.2])))
    a = 3000.0
    rows = np.arange(y0, y1, a * np.sqrt(3) / 2)
    pts = np.array([(x + (a / 2) * (k % 2), y) for k, y in enumerate(rows) for x in np.arange(x0, x1, a)])
    nx = len(np.arange(x0, x1, a))
    tri = []
    for k in range(len(rows) - 1):
        for i in range(nx - 1):
            p, q = k * nx + i, (k + 1) * nx + i
            tri += [(p, p + 1, q + 1), (p, q + 1, q)] if k % 2 else [(p, p + 1, q), (p + 1, q + 1, q)]
    tri = np.array(tri)
    lon, lat = proj.inverse(pts[:, 0], pts[:, 1])
    lonlat = np.column_stack([lon, lat])
    mesh = Mesh(pts, tri, np.empty((0, 2), np.int64), np.empty(0, np.int8), pyproj.CRS.from_user_input("EPSG:4087"),
                lonlat)
    (row,) = region_table(mesh, metric, [region])
    c = lonlat[tri].mean(axis=1)  # the centroid in lon/lat, near enough the projected one's
    cx, cy = proj.inverse(*pts[tri].mean(axis=1).T)
    inside = (cx >= box[0]) & (cx <= box[1]) & (cy >= box[2]) & (cy <= box[3])
    assert np.abs(c - np.column_stack([cx, cy])).max() < 1e-3
    h_long, h_short = true_element_sizes(lonlat, tri[inside])
    got = row["mesh"]
    assert got["count"] == inside.sum() > 100
    assert got["h_perp_min_km"] == pytest.approx(h_short.min() / 1e3, rel=1e-3)
    assert got["h_perp_p5_km"] == pytest.approx(np.percentile(h_short, 5) / 1e3, rel=1e-3)
    assert got["r_p90"] == pytest.approx(np.percentile(h_long / h_short, 90), rel=1e-3)
    assert got["r_p99"] == pytest.approx(np.percentile(h_long / h_short, 99), rel=1e-3)
    assert 1.5 < got["r_p90"] < 2.0  # the plate carrée's stretch is seen, in true metres
    glon, glat = prep.grid.lonlat
    g = (glon >= box[0]) & (glon <= box[1]) & (glat >= box[2]) & (glat <= box[3])
    assert row["metric"]["count"] == g.sum()
    assert row["metric"]["h_perp_p5_km"] == pytest.approx(np.percentile(metric.on_grid.h_perp[g], 5) / 1e3)
    assert row["metric"]["h_perp_min_km"] == pytest.approx(metric.on_grid.h_perp[g].min() / 1e3)
    # a depth band [lo, hi) of the box's own nodes: the metric's side counts those nodes only
    depth = prep.grid.depth
    lo, hi = (float(v) for v in np.percentile(depth[g & (depth > 0)], [25, 75]))
    (band,) = region_table(mesh, metric, [Region("band", box, (lo, hi))])
    in_band = g & (depth >= lo) & (depth < hi)
    assert 0 < band["metric"]["count"] == in_band.sum() < g.sum()
    assert band["metric"]["h_perp_min_km"] == pytest.approx(metric.on_grid.h_perp[in_band].min() / 1e3)


def test_the_slope_of_fig2_is_meshed_with_its_metric_anisotropy(synthetic_bathymetry):
    """Fig. 2's shelf–slope–ocean: across the slope the elements have the metric's h⊥ and r."""
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1))
    prep = prepare(synthetic_bathymetry, params)
    r = drain(iter_run(prep, params))
    m = r.mesh
    c = m.points[m.triangles].mean(axis=1)
    target = r.metric.at(c)
    _, h_perp, aniso = element_sizes(m.points, m.triangles, prep.grid.sample(c)[2])
    slope = (target.depth > 300) & (target.depth < 2700) & (target.anisotropy > 1.5)
    assert slope.sum() > 300
    # h⊥ = s ‖∇D/D‖⁻¹ there (eq. 5; the cap of 10 reached only at the top of the slope)
    assert np.allclose(target.h_perp[slope & (target.anisotropy < 9.9)],
                       0.1 * target.lengthscale[slope & (target.anisotropy < 9.9)])
    ratio_h = h_perp[slope] / target.h_perp[slope]
    ratio_r = aniso[slope] / target.anisotropy[slope]
    assert abs(np.median(ratio_h) - 1) < 0.1  # measured: 1.02
    assert np.mean(np.abs(ratio_h - 1) < 0.2) > 0.7  # measured: 77 % of the slope's elements
    assert abs(np.median(ratio_r) - 1) < 0.2  # measured: 0.93
    assert aniso[slope].max() > 5  # elongated along the isobaths, as Fig. 4
