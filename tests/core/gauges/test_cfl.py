"""The time step a mesh allows (meshviz.core.gauges.cfl), against independent computations: pyproj's
geodesic (Karney) on the written lon/lat and the written depths, and a hand-made two-triangle
case."""

from __future__ import annotations

import json
import math

import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.cli import main
from meshviz.core.gauges import cfl

GEOD = pyproj.Geod(ellps="WGS84")
G = 9.81


def _geod(lon, lat, i, j):
    return GEOD.inv(lon[i], lat[i], lon[j], lat[j])[2]


def test_edge_lengths_are_geodesics():
    rng = np.random.default_rng(7)
    n = 5000
    lon, lat = rng.uniform(-20, 13, n), rng.uniform(43, 63, n)
    dist, az = rng.uniform(50.0, 100e3, n), rng.uniform(0.0, 360.0, n)
    lon2, lat2, _ = GEOD.fwd(lon, lat, az, dist)
    ll = np.vstack([np.column_stack([lon, lat]), np.column_stack([lon2, lat2])])
    got = cfl.edge_lengths(ll, np.column_stack([np.arange(n), np.arange(n) + n]))
    np.testing.assert_allclose(got, dist, rtol=1e-9)
    # across the antimeridian, with longitudes on either side of the seam
    ll = np.array([[179.99, 10.0], [-179.99, 10.0]])
    assert cfl.edge_lengths(ll, np.array([[0, 1]]))[0] == pytest.approx(
        GEOD.inv(179.99, 10.0, -179.99, 10.0)[2], rel=1e-9)


# --------------------------------------------------------------------------------------------
# two triangles by hand

#: A 0.01° square on the equator, split along its diagonal 0–2.
LONLAT = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]])
TRI = np.array([[0, 1, 2], [0, 2, 3]])
DEPTH = np.array([10.0, 40.0, 90.0, 160.0])


def test_two_triangles_by_hand():
    steps = cfl.time_steps(LONLAT, TRI, DEPTH)
    lon, lat = LONLAT.T
    # by hand: on the equator 0.01° of longitude is 1113.19 m and 0.01° of latitude 1105.74 m,
    # the diagonal 1569 m; each triangle's shortest edge is a north-south side
    south, east = _geod(lon, lat, 0, 1), _geod(lon, lat, 1, 2)
    assert south == pytest.approx(1113.19, abs=0.01) and east == pytest.approx(1105.74, abs=0.01)
    np.testing.assert_allclose(steps.shortest_edge, [east, _geod(lon, lat, 3, 0)], rtol=1e-9)
    # deepest vertex: 90 m in (0, 1, 2), 160 m in (0, 2, 3)
    np.testing.assert_array_equal(steps.depth, [90.0, 160.0])
    expected = np.array([east / math.sqrt(G * 90.0), _geod(lon, lat, 3, 0) / math.sqrt(G * 160.0)])
    np.testing.assert_allclose(steps.dt, expected, rtol=1e-9)
    assert expected[0] == pytest.approx(37.21, abs=0.01) and expected[1] == pytest.approx(27.91, abs=0.01)
    assert steps.dt_max == pytest.approx(expected[1], rel=1e-9) and steps.limiting_element == 1
    # within 1.2 × dt_max: 27.91 × 1.2 = 33.5 s < 37.2 s, so only the deeper triangle
    np.testing.assert_array_equal(steps.limiting(), [1])
    np.testing.assert_array_equal(steps.limiting(1.4), [1, 0])
    # Courant numbers at 30 s: 30/37.21 = 0.806 and 30/27.91 = 1.075
    np.testing.assert_allclose(steps.courant(30.0), 30.0 / expected, rtol=1e-12)
    np.testing.assert_array_equal(steps.exceeding(30.0), [1])
    np.testing.assert_array_equal(steps.exceeding(steps.dt[1]), [])  # Courant exactly 1: stable
    np.testing.assert_array_equal(steps.exceeding(25.0), [])


def test_dry_elements_have_no_limit():
    steps = cfl.time_steps(LONLAT, TRI, np.array([0.0, 0.0, 0.0, 4.0]))
    assert steps.dt[0] == math.inf and np.isfinite(steps.dt[1])
    assert steps.courant(10.0)[0] == 0.0 and steps.limiting_element == 1


def test_summary_of_two_triangles():
    from meshviz.core.mesh import Mesh

    crs = pyproj.CRS.from_epsg(32631)
    xy = np.column_stack(pyproj.Transformer.from_crs(4326, crs, always_xy=True).transform(*LONLAT.T))
    mesh = Mesh(xy, TRI, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]), np.ones(4, np.int8), crs, LONLAT)
    steps = cfl.time_steps(LONLAT, TRI, DEPTH)
    s = cfl.summary(mesh, steps, dt=30.0)
    dt = np.sort(steps.dt)
    assert s["dt_max_s"] == pytest.approx(dt[0]) and s["element"]["index"] == 1
    # the element's place is its vertices' mean (0.00333°, 0.00667°)
    assert s["element"]["lon"] == pytest.approx(0.01 / 3) and s["element"]["lat"] == pytest.approx(0.02 / 3)
    # numpy's linear percentiles of two values: p1 = a + 0.01 (b − a), p5 = a + 0.05 (b − a)
    assert s["p1_s"] == pytest.approx(dt[0] + 0.01 * (dt[1] - dt[0]))
    assert s["p5_s"] == pytest.approx(dt[0] + 0.05 * (dt[1] - dt[0]))
    assert s["near_limit_count"] == 1 and s["near_limit_share"] == 0.5
    at = s["at_dt"]
    assert at["over_1_count"] == 1 and at["over_1_share"] == 0.5
    assert at["courant_max"] == pytest.approx(30.0 / dt[0])
    reg = at["over_1_regions"]
    assert reg["count"] == 1 and reg["largest"][0]["elements"] == 1
    assert reg["largest"][0]["bbox"] == pytest.approx([0.0, 0.01, 0.0, 0.01])
    # both triangles flagged: one group (they share the diagonal)
    both = cfl.summary(mesh, steps, dt=40.0)["at_dt"]["over_1_regions"]
    assert both["count"] == 1 and both["largest"][0]["elements"] == 2
    assert json.dumps(s)  # plain JSON values


def _strip():
    """Four 0.01° squares in a row on the equator (8 triangles, two per square, lower one first),
    the depth rising east: 0 m (a dry square), 40, 90, 160 m at the vertex columns 1–4."""
    from meshviz.core.mesh import Mesh

    lonlat = np.array([(0.01 * i, 0.01 * j) for j in range(2) for i in range(5)])
    tri = np.array([t for i in range(4) for t in ((i, i + 1, i + 6), (i, i + 6, i + 5))])
    depth = np.tile([0.0, 0.0, 40.0, 90.0, 160.0], 2)
    crs = pyproj.CRS.from_epsg(32631)
    xy = np.column_stack(pyproj.Transformer.from_crs(4326, crs, always_xy=True).transform(*lonlat.T))
    ring = np.array([0, 1, 2, 3, 4, 9, 8, 7, 6, 5])
    mesh = Mesh(xy, tri, np.column_stack([ring, np.roll(ring, -1)]), np.ones(10, np.int8), crs, lonlat)
    return mesh, depth


def test_shares_are_of_all_elements_and_lists_are_in_their_stated_order():
    mesh, depth = _strip()
    steps = cfl.mesh_time_steps(mesh, depth)
    # every wet triangle's shortest edge is a north-south side (1105.74 m on the equator); its
    # deepest vertex is its square's east column
    ns = GEOD.inv(0.0, 0.0, 0.0, 0.01)[2]
    want = np.concatenate([[np.inf, np.inf], ns / np.sqrt(G * np.repeat([40.0, 90.0, 160.0], 2))])
    np.testing.assert_allclose(steps.dt[2:], want[2:], rtol=1e-9)
    assert np.isinf(steps.dt[:2]).all()
    # the limiting elements come smallest Δt first: the deepest square (6, 7), then 4, 5, 2, 3
    order = steps.limiting(3.0)
    assert [set(order[k:k + 2].tolist()) for k in (0, 2, 4)] == [{6, 7}, {4, 5}, {2, 3}]
    assert np.all(np.diff(steps.dt[order]) >= 0)
    s = cfl.summary(mesh, steps, dt=40.0)
    assert s["dry_elements"] == 2
    # the limiting element as the report gives it, its sizes in km from geodesics
    from tests.independent import true_element_sizes

    e = s["element"]
    k = e["index"]
    assert k in (6, 7) and e["depth_m"] == 160.0 and e["shortest_edge_m"] == pytest.approx(ns, rel=1e-9)
    h_long, h_short = true_element_sizes(mesh.lonlat, mesh.triangles[k:k + 1])
    assert e["h_perp_km"] == pytest.approx(h_short[0] / 1e3, rel=1e-3)
    assert e["h_par_km"] == pytest.approx(h_long[0] / 1e3, rel=1e-3)
    assert e["anisotropy"] == pytest.approx(h_long[0] / h_short[0], rel=1e-3)
    # shares of all 8 elements, dry ones included (report.json's documented denominators)
    assert s["near_limit_count"] == 2 and s["near_limit_share"] == 2 / 8
    assert s["at_dt"]["over_1_count"] == 4 and s["at_dt"]["over_1_share"] == 4 / 8
    # percentiles are over the wet elements only
    assert s["median_s"] == pytest.approx(np.median(want[2:]))
    # regions largest first: the deepest square's two triangles before a lone one elsewhere
    reg = cfl.regions(mesh, np.array([2, 6, 7]), steps.dt)
    assert reg["count"] == 2 and [g["elements"] for g in reg["largest"]] == [2, 1]
    assert reg["largest"][0]["dt_min_s"] == pytest.approx(want[6])
    assert reg["largest"][0]["bbox"] == pytest.approx([0.03, 0.04, 0.0, 0.01])
    # its place: the mean of its triangles' centroids (0.0367, 0.0033) and (0.0333, 0.0067)
    assert (reg["largest"][0]["lon"], reg["largest"][0]["lat"]) == pytest.approx((0.035, 0.005))


def test_regions_split_where_elements_do_not_touch(island_mesh):
    mesh, depth = island_mesh
    steps = cfl.mesh_time_steps(mesh, depth)
    # the two corner triangles of the first and last cells share no vertex
    far = np.array([0, len(mesh.triangles) - 1])
    reg = cfl.regions(mesh, far, steps.dt)
    assert reg["count"] == 2 and [g["elements"] for g in reg["largest"]] == [1, 1]


# --------------------------------------------------------------------------------------------
# a real mesh, read back from its files


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cfl") / "out"
    rc = main(["mesh", "--bbox", "-8", "-4", "55", "58", "--max-passes", "2", "--dt", "120",
               "--quiet", "--out", str(out)])
    assert rc == 0
    return out, json.loads((out / "report.json").read_text())


def _independent(path):
    """Δt_e from mesh.nc alone: pyproj's geodesic on mesh_node_lon/lat, mesh_node_depth."""
    with netCDF4.Dataset(path) as ds:
        lon = ds["mesh_node_lon"][:].astype(float)
        lat = ds["mesh_node_lat"][:].astype(float)
        tri = ds["mesh_face_nodes"][:].astype(np.int64)
        depth = ds["mesh_node_depth"][:].astype(float)
    a, b = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]).T
    length = GEOD.inv(lon[a], lat[a], lon[b], lat[b])[2].reshape(3, -1).min(axis=0)
    deepest = depth[tri].max(axis=1)
    with np.errstate(divide="ignore"):
        return np.where(deepest > 0, length / np.sqrt(G * deepest), np.inf), lon, lat, tri


def test_report_matches_geodesics_and_written_depths(small_run):
    out, r = small_run
    dt, lon, lat, tri = _independent(out / "mesh.nc")
    c = r["cfl"]
    # depths are written as float32: 6e-8 relative, half of it in √D
    assert c["dt_max_s"] == pytest.approx(dt.min(), rel=1e-6)
    assert c["element"]["index"] == int(np.argmin(dt))
    assert c["element"]["lon"] == pytest.approx(lon[tri[np.argmin(dt)]].mean(), abs=1e-9)
    wet = dt[np.isfinite(dt)]
    assert c["p1_s"] == pytest.approx(np.percentile(wet, 1), rel=1e-6)
    assert c["p5_s"] == pytest.approx(np.percentile(wet, 5), rel=1e-6)
    assert c["near_limit_count"] == int(np.sum(dt <= 1.2 * dt.min()))
    assert c["near_limit_share"] == pytest.approx(np.mean(dt <= 1.2 * dt.min()))
    at = c["at_dt"]
    assert at["dt_s"] == 120.0 and at["over_1_count"] == int(np.sum(120.0 / dt > 1.0))
    assert 0 < at["over_1_share"] < 1
    assert at["courant_max"] == pytest.approx(120.0 / dt.min(), rel=1e-6)
    # the regions hold every flagged element when there are few groups, and cover the worst one
    regions = at["over_1_regions"]
    assert sum(g["elements"] for g in regions["largest"]) <= at["over_1_count"]
    if regions["count"] <= cfl.MAX_REGIONS:
        assert sum(g["elements"] for g in regions["largest"]) == at["over_1_count"]
    assert min(g["dt_min_s"] for g in regions["largest"]) == pytest.approx(dt.min(), rel=1e-6)


def test_summary_lines(small_run, capsys):
    import io

    from meshviz.cli.summary import print_summary

    out, r = small_run
    buf = io.StringIO()
    print_summary(r, buf)
    text = buf.getvalue()
    line = next(ln for ln in text.splitlines() if ln.lstrip().startswith("time step"))
    assert f"Δt ≤ {r['cfl']['dt_max_s']:.1f} s" in line
    at = next(ln for ln in text.splitlines() if ln.lstrip().startswith("at Δt"))
    assert "120 s:" in at and f"({r['cfl']['at_dt']['over_1_count']:,})" in at


def test_no_dt_no_courant_line(coarse_job):
    _, proc, r = coarse_job
    assert r["cfl"]["at_dt"] is None and "at Δt" not in proc.stdout
    assert "time step" in proc.stdout
    # the whole coarse mesh against the geodesics of its written file
    dt, *_ = _independent(next(p for p in map(__import__("pathlib").Path, r["files"].values())
                               if p.name == "mesh.nc"))
    assert r["cfl"]["dt_max_s"] == pytest.approx(dt.min(), rel=1e-6)
    assert r["cfl"]["element"]["index"] == int(np.argmin(dt))


@pytest.mark.parametrize("value", ["0", "-5", "inf", "nan", "abc"])
def test_bad_dt_is_a_usage_error(value, tmp_path, capsys):
    assert main(["mesh", "--dt", value, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--dt" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
