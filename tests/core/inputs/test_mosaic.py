"""Several bathymetries at once (meshviz.core.inputs.mosaic, meshviz.core.inputs.survey).

Checked against what does not come from the code under test: D and ∇D across a seam against the
blend's closed form on two analytic grids (a paraboloid and a plane), the area each source
supplied against the closed-form integral of the band's weight over a rectangle, a survey in UTM
against the plane it was written from, and a real run on the bundled ETOPO-5 with a fine
synthetic survey holding a deep the base does not have.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.cli import main
from meshviz.core.errors import BathymetryError, ParameterError, ReadError
from meshviz.core.geo.projection import Projector
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.inputs.mosaic import BLEND_CELLS, INSET_DIAGONALS, NestedGrid, build_mosaic
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare

A = 6_378_137.0
F = 1 / 298.257223563
E2 = F * (2 - F)
DEG = math.pi / 180


def radii(lat_deg):
    """Meridional and prime-vertical radii of WGS 84, m (written out here, not imported)."""
    s2 = np.sin(np.radians(lat_deg)) ** 2
    w = np.sqrt(1 - E2 * s2)
    return A * (1 - E2) / w**3, A / w


# two analytic depths (m) of lon, lat in degrees, and their true gradients (per metre)
def parab(lon, lat):
    return 800.0 + 60.0 * (lon**2 + lat**2)


def parab_grad(lon, lat):
    m, n = radii(lat)
    return np.stack([120.0 * lon / (n * np.cos(lat * DEG) * DEG), 120.0 * lat / (m * DEG)], -1)


def plane(lon, lat):
    return 600.0 + 40.0 * lon + 25.0 * lat


def plane_grad(lon, lat):
    m, n = radii(lat)
    return np.stack([40.0 / (n * np.cos(lat * DEG) * DEG) + 0 * lon, 25.0 / (m * DEG) + 0 * lon], -1)


def grid(fn, lon, lat, name):
    LON, LAT = np.meshgrid(lon, lat)
    return Bathymetry(lon, lat, -fn(LON, LAT), name, "elevation")


#: The base: a paraboloid on a 0.05° grid, 4° × 3° on the equator (all sea).
BASE = grid(parab, np.linspace(-2.0, 2.0, 81), np.linspace(-1.5, 1.5, 61), "base")
#: A later source: a plane on a 0.01° grid, 1° × 1°, inside the base.
FINE = grid(plane, np.linspace(0.0, 1.0, 101), np.linspace(-0.5, 0.5, 101), "fine")
PROJ = Projector(pyproj.CRS.from_epsg(32631))
#: Two cell diagonals of FINE at the equator, where its cells are widest: the inset d0.
D0 = 2.0 * math.hypot(A * 0.01 * DEG, radii(0.0)[0] * 0.01 * DEG)


def smooth(t):
    """The band's step, written out: S = 10t³ − 15t⁴ + 6t⁵ and S' = 30t²(1 − t)²."""
    t = np.clip(t, 0, 1)
    return 10 * t**3 - 15 * t**4 + 6 * t**5, 30 * t**2 * (1 - t) ** 2


#: max S' = 15/8 (t = ½), max |S''| = 10/√3 (t = ½ ± √3/6)
S1, S2, S3 = 15 / 8, 10 / math.sqrt(3), 60.0  # and max |S'''| = 60 (t = 0 and 1)


def transect(mosaic, lon):
    """D, ∇D sampled through the real pipeline's projected grid along the equator."""
    g = mosaic.projected_grid(PROJ)
    x, y = PROJ.forward(lon, np.zeros_like(lon))
    d, grad, _ = g.sample(np.column_stack([x, y]))
    return g, d, grad


def closed_form(lon, band):
    """The blend across FINE's west edge (λ = 0) along the equator, written from its definition:
    w = S((d − d0) / b), d = a·λ the distance east of the edge."""
    lat = np.zeros_like(lon)
    p, q = plane(lon, lat), parab(lon, lat)
    gp, gq = plane_grad(lon, lat), parab_grad(lon, lat)
    d = A * lon * DEG
    w, ds = smooth((d - D0) / band)
    w = np.where(lon > 0, w, 0.0)
    depth = w * p + (1 - w) * q
    grad = w[:, None] * gp + (1 - w[:, None]) * gq
    grad[:, 0] += (p - q) * ds / band
    return depth, grad, p, q, gp, gq


BAND = 15_000.0
LON = np.arange(-0.6, 0.45, 0.0005)  # steps of 55.7 m


def test_default_band_is_three_cells_of_the_coarser_grid():
    assert INSET_DIAGONALS == 2.0  # the documented inset, which D0 above is written from
    m = build_mosaic([BASE, FINE])
    # the base's cells: 0.05° = 5 566 m east–west on the equator, 5 528 m north–south
    assert m.blend[1] == pytest.approx(BLEND_CELLS * A * 0.05 * DEG, rel=1e-9)
    assert BLEND_CELLS == 3


def test_seam_matches_the_closed_form_and_is_continuous():
    mosaic = build_mosaic([BASE, FINE], blend=BAND)
    g, depth, grad = transect(mosaic, LON)
    assert isinstance(g, NestedGrid) and len(g.patches) == 1
    want, want_grad, p, q, gp, gq = closed_form(LON, BAND)
    # The grid interpolates the exact blend linearly between its nodes (h = 1.1 km here): the
    # error is at most h²/8 times the second derivative, which the band's S sets:
    # D'' ≤ S2 |P − Q| / b² + 2 S1 |∇(P − Q)| / b, and ∇D'' ≤ S3 |P − Q| / b³ + 3 S2 |∇(P − Q)| / b²
    # (the sources' own gradients are exact: a plane, and a paraboloid at its nodes)
    h = g.patches[0].grid.dx
    dpq, gpq = np.abs(p - q).max(), np.abs(gp[:, 0] - gq[:, 0]).max()
    np.testing.assert_allclose(
        depth, want, atol=1.2 * h**2 / 8 * (S2 * dpq / BAND**2 + 2 * S1 * gpq / BAND))
    np.testing.assert_allclose(
        grad, want_grad, atol=1.2 * h**2 / 8 * (S3 * dpq / BAND**3 + 3 * S2 * gpq / BAND**2))
    # the fine source wins outright beyond the band, the base outside the fine source
    full = A * LON * DEG >= D0 + BAND + h  # (its grid's nodes there are all past the band)
    np.testing.assert_allclose(depth[full], p[full], atol=0.01)
    np.testing.assert_allclose(grad[full], gp[full], atol=2e-6)
    out = LON < 0
    np.testing.assert_allclose(depth[out], q[out], atol=0.2)
    # continuity: no step larger than the band's closed-form bound allows over one step δ
    step = A * 0.0005 * DEG
    slope = max(np.hypot(*gp.T).max(), np.hypot(*gq.T).max()) + S1 * np.abs(p - q).max() / BAND
    assert np.abs(np.diff(depth)).max() <= 1.05 * step * slope
    dgp = np.abs(np.gradient(gp[:, 0], step)).max() + np.abs(np.gradient(gq[:, 0], step)).max()
    curvature = dgp + 2 * S1 * np.abs(gp[:, 0] - gq[:, 0]).max() / BAND + S2 * np.abs(p - q).max() / BAND**2
    assert np.abs(np.diff(grad[:, 0])).max() <= 1.05 * step * curvature
    assert np.abs(np.diff(grad[:, 1])).max() <= 1.05 * step * curvature
    # where the patch grid takes over from the base grid (outside FINE, so the field is the
    # paraboloid on both), their interpolation errors (≈ 0.04 m on the base's 5.5 km) differ:
    # the ramp between them keeps that from showing as a step
    out = LON < 0
    assert np.abs(np.diff(depth[out])).max() <= 1.05 * step * np.hypot(*gq[out].T).max()


def test_a_hard_switch_breaks_the_bound():
    """The continuity check above can fail: --blend 0 makes D jump by |P − Q| at the seam."""
    mosaic = build_mosaic([BASE, FINE], blend=0.0)
    _, depth, _ = transect(mosaic, LON)
    _, _, p, q, gp, gq = closed_form(LON, BAND)
    step = A * 0.0005 * DEG
    slope = max(np.hypot(*gp.T).max(), np.hypot(*gq.T).max()) + S1 * np.abs(p - q).max() / BAND
    # the grid spreads the 195 m step over one cell (1.1 km): ~10 m per 56 m step, 5× the bound
    assert np.abs(np.diff(depth)).max() > 3 * step * slope


def band_integral(a, c, d0, b, sides=4):
    """∫ w dA over a rectangle a × c (m) whose ``sides`` seams (4, or 3 when one side reaches
    the domain's edge) fade in over [d0, d0 + b]: with A(u) the area farther than u from the
    seams, ∫ A(d0 + b t) S'(t) dt, ∫ S' = 1, ∫ t S' = 1/2, ∫ t² S' = 3/10."""
    u1, u2 = d0 + b / 2, d0 * d0 + d0 * b + 0.3 * b * b
    if sides == 4:  # A(u) = (a − 2u)(c − 2u)
        return a * c - 2 * (a + c) * u1 + 4 * u2
    return a * c - (2 * a + c) * u1 + 2 * u2  # A(u) = (a − u)(c − 2u), side a along the edge


def test_area_supplied_by_hand():
    mosaic = build_mosaic([BASE, FINE], blend=BAND)
    prepared = prepare(mosaic, COARSE)
    rows = mosaic.supplied(prepared.grid, prepared.sea)
    # FINE: 1° of longitude on the equator and 1° of latitude, in metres
    a = A * DEG
    c = radii(0.0)[0] * DEG
    want = band_integral(a, c, D0, BAND)
    assert rows[1]["sea_area_km2"] == pytest.approx(want / 1e6, rel=3e-3)
    # the whole box is sea: its area on the ellipsoid, ∫∫ M N cos φ dφ dλ
    lat = np.linspace(-1.5, 1.5, 3001)
    m, n = radii(lat)
    box = 4.0 * DEG * np.trapezoid(m * n * np.cos(lat * DEG), lat * DEG)
    assert prepared.sea.area == pytest.approx(box, rel=1e-4)
    assert rows[0]["sea_area_km2"] + rows[1]["sea_area_km2"] == pytest.approx(box / 1e6, rel=1e-4)
    assert rows[1]["sea_share"] == pytest.approx(want / box, rel=3e-3)


def test_a_side_on_the_domain_edge_is_no_seam():
    # 0.5° × 1° at the base's east edge: three seams, the fourth side is the domain's
    edge = grid(plane, np.linspace(1.5, 2.0, 51), np.linspace(-0.5, 0.5, 101), "edge")
    mosaic = build_mosaic([BASE, edge], blend=BAND)
    prepared = prepare(mosaic, COARSE)
    rows = mosaic.supplied(prepared.grid, prepared.sea)
    want = band_integral(A * 0.5 * DEG, radii(0.0)[0] * DEG, D0, BAND, sides=3)
    assert rows[1]["sea_area_km2"] == pytest.approx(want / 1e6, rel=3e-3)
    # at the domain's edge the later source has full weight
    w = mosaic.weights(np.array([2.0, 1.999]), np.array([0.0, 0.0]))
    np.testing.assert_allclose(w[1], 1.0)


def test_later_source_wins_where_the_base_has_no_data():
    holes = BASE.elevation.copy()
    holes[:, 50:] = np.nan  # the base has nothing east of 0.5°
    base = Bathymetry(BASE.lon, BASE.lat, holes, "holed", "elevation")
    mosaic = build_mosaic([base, FINE], blend=BAND)
    lon = np.array([0.6, 0.9, 1.5])
    b = mosaic.blended(lon, np.zeros(3))
    np.testing.assert_allclose(b.elevation[:2], -plane(lon[:2], 0.0))
    assert np.isnan(b.elevation[2]) and b.weights[:, 2].sum() == 0
    np.testing.assert_allclose(b.weights.sum(axis=0)[:2], 1.0)


def test_a_sign_given_once_applies_to_every_source(tmp_path):
    """Two grids of depths (positive numbers, no attribute saying so) and --positive down given
    once: both are read as depths, the sea below 0 m."""
    from meshviz.core.inputs.mosaic import load_sources
    from tests.conftest import write_lonlat_grid

    lon, lat = np.linspace(-8.0, -4.0, 9), np.linspace(55.0, 58.0, 7)
    a = write_lonlat_grid(tmp_path / "a.nc", lon, lat, np.full((7, 9), 80.0), name="depth")
    b = write_lonlat_grid(tmp_path / "b.nc", lon[2:6], lat[2:5], np.full((3, 4), 30.0), name="depth")
    srcs = load_sources([a, b], positives=["down"])
    assert [float(np.nanmax(s.bathymetry.elevation)) for s in srcs] == [-80.0, -30.0]
    srcs = load_sources([a, b], positives=["down", "up"])
    assert float(np.nanmax(srcs[1].bathymetry.elevation)) == 30.0


def test_a_source_too_narrow_one_way_is_said():
    """A strip 1° long but 0.05° (5.5 km) high against a band of 10 km each side: it cannot win
    anywhere outright north–south, though it could east–west."""
    lon, lat = np.linspace(-0.5, 0.5, 101), np.linspace(-0.025, 0.025, 6)
    strip = grid(plane, lon, lat, "strip")
    with pytest.warns(UserWarning, match="too small to win"):
        build_mosaic([BASE, strip], blend=10_000.0)
    tall = grid(plane, lat, lon, "tall")  # the same, turned: narrow east–west
    with pytest.warns(UserWarning, match="too small to win"):
        build_mosaic([BASE, tall], blend=10_000.0)


def test_a_later_source_smaller_than_the_domain_is_not_warned_about(tmp_path):
    """A later source always covers less than the domain: no "reaches beyond the grid" for it,
    while the first source is warned when the bbox reaches beyond it."""
    import warnings

    from meshviz.core.errors import MeshvizWarning
    from meshviz.core.inputs.mosaic import load_sources
    from tests.conftest import write_lonlat_grid

    lon, lat = np.linspace(-8.0, -4.0, 9), np.linspace(55.0, 58.0, 7)
    a = write_lonlat_grid(tmp_path / "a.nc", lon, lat, np.full((7, 9), -80.0))
    b = write_lonlat_grid(tmp_path / "b.nc", lon[2:6], lat[2:5], np.full((3, 4), -30.0))
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        load_sources([a, b])
    assert [w for w in seen if issubclass(w.category, MeshvizWarning)] == []
    with pytest.warns(MeshvizWarning, match="reaches beyond the grid"):
        load_sources([a, b], bbox=(-9.0, -4.0, 55.0, 58.0))


def test_bad_mosaics():
    with pytest.raises(ParameterError, match="blend"):
        build_mosaic([BASE, FINE], blend=-1.0)
    empty = Bathymetry(FINE.lon, FINE.lat, np.full(FINE.shape, np.nan), "empty", "z")
    with pytest.raises(BathymetryError, match="no data"):
        build_mosaic([BASE, empty])
    # a source narrower than twice its band never wins outright: said, not silent
    with pytest.warns(UserWarning, match="too small to win"):
        build_mosaic([BASE, FINE], blend=60_000.0)


# --------------------------------------------------------------------------------------------
# a survey in a projected CRS


def write_survey(path, x, y, z, crs, *, with_crs=True):
    """A GDAL-style netCDF survey (x/y metres, north-up rows, Band1 depths positive down)."""
    from meshviz.core.inputs.survey import write_projected

    write_projected(path, x, y, z, crs if with_crs else None)


def test_survey_in_utm_reads_onto_lonlat(tmp_path):
    from meshviz.core.inputs.survey import is_projected, load_projected

    crs = pyproj.CRS.from_epsg(32629)
    x, y = np.arange(640_000.0, 660_001.0, 250.0), np.arange(6_250_000.0, 6_270_001.0, 250.0)
    X, Y = np.meshgrid(x, y)
    z = -(100.0 + 0.001 * (X - x[0]) + 0.002 * (Y - y[0]))  # a plane in x, y
    path = tmp_path / "survey.nc"
    write_survey(path, x, y, z, crs)
    assert is_projected(path)
    b, got_crs, spacing = load_projected(path)
    assert got_crs.to_epsg() == 32629 and spacing == (250.0, 250.0)
    LON, LAT = np.meshgrid(b.lon, b.lat)
    px, py = pyproj.Transformer.from_crs(4326, crs, always_xy=True).transform(LON, LAT)
    inside = (px > x[0]) & (px < x[-1]) & (py > y[0]) & (py < y[-1])
    # bilinear resampling of a plane is exact; the file holds float32
    want = -(100.0 + 0.001 * (px - x[0]) + 0.002 * (py - y[0]))
    np.testing.assert_allclose(b.elevation[inside], want[inside], atol=2e-4)
    far = (px < x[0] - 300) | (px > x[-1] + 300) | (py < y[0] - 300) | (py > y[-1] + 300)
    assert np.isnan(b.elevation[far]).all() and far.any()
    # the lon/lat spacing keeps the survey's 250 m (north–south; east–west at its widest)
    m, n = radii(b.lat[0])
    assert (b.lat[1] - b.lat[0]) * DEG * m == pytest.approx(250.0, rel=1e-6)
    assert (b.lon[1] - b.lon[0]) * DEG * n * math.cos(b.lat[0] * DEG) == pytest.approx(250.0, rel=1e-6)


def test_survey_window_of_a_north_up_file_reads_the_right_rows(tmp_path):
    """A bbox reads only part of a survey whose rows run north to south (as GDAL writes
    them): the part read is still the plane it was written from."""
    from meshviz.core.inputs.survey import load_projected

    crs = pyproj.CRS.from_epsg(32629)
    x, y = np.arange(640_000.0, 680_001.0, 500.0), np.arange(6_250_000.0, 6_290_001.0, 500.0)
    X, Y = np.meshgrid(x, y)
    z = -(100.0 + 0.001 * (X - x[0]) + 0.002 * (Y - y[0]))
    path = tmp_path / "survey.nc"
    write_survey(path, x, y, z, crs)
    to_ll = pyproj.Transformer.from_crs(crs, 4326, always_xy=True)
    (w, e), (s, n) = to_ll.transform([655_000.0, 670_000.0], [6_265_000.0, 6_280_000.0])
    b, _, _ = load_projected(path, (w, e, s, n))
    tol = 1e-9
    assert b.bbox[0] >= w - tol and b.bbox[1] <= e + tol and b.bbox[2] >= s - tol and b.bbox[3] <= n + tol
    LON, LAT = np.meshgrid(b.lon, b.lat)
    px, py = pyproj.Transformer.from_crs(4326, crs, always_xy=True).transform(LON, LAT)
    want = -(100.0 + 0.001 * (px - x[0]) + 0.002 * (py - y[0]))
    assert np.isfinite(b.elevation).mean() > 0.9
    np.testing.assert_allclose(b.elevation, want, atol=2e-4)


def test_survey_without_crs_is_refused(tmp_path):
    from meshviz.core.inputs.survey import load_projected

    x = y = np.arange(0.0, 5000.0, 500.0)
    path = tmp_path / "nocrs.nc"
    write_survey(path, x, y, -np.ones((y.size, x.size)), None, with_crs=False)
    with pytest.raises(ReadError, match="names no CRS"):
        load_projected(path)


# --------------------------------------------------------------------------------------------
# a real run: the bundled ETOPO-5 and a 200 m survey in UTM with a deep the base has not

SMALL = ["--bbox", "-8", "-4", "55", "58", "--max-passes", "3", "--quiet"]
#: The deep: 300 m, 4 km e-folding radius, on the shelf west of Mull (so it stays sea).
PIT_XY = (670_000.0, 6_280_000.0)


@pytest.fixture(scope="module")
def real(tmp_path_factory, asset):
    from scipy.interpolate import RegularGridInterpolator

    tmp = tmp_path_factory.mktemp("mosaic")
    crs = pyproj.CRS.from_epsg(32629)
    x, y = np.arange(640_000.0, 700_001.0, 200.0), np.arange(6_250_000.0, 6_310_001.0, 200.0)
    X, Y = np.meshgrid(x, y)
    lon, lat = pyproj.Transformer.from_crs(crs, 4326, always_xy=True).transform(X, Y)
    base = RegularGridInterpolator((asset.lat, asset.lon), asset.elevation)
    elev = base(np.stack([lat.ravel(), lon.ravel()], -1)).reshape(X.shape)
    bump = -300.0 * np.exp(-((X - PIT_XY[0]) ** 2 + (Y - PIT_XY[1]) ** 2) / 4000.0**2)
    survey = tmp / "survey.nc"
    write_survey(survey, x, y, elev + bump, crs)
    runs = {}
    for name, extra in (("one", []), ("two", ["--bathymetry", str(asset.source),
                                              "--bathymetry", str(survey), "--blend", "10"])):
        out = tmp / name
        assert main(["mesh", *SMALL, *extra, "--out", str(out)]) == 0
        runs[name] = (out, json.loads((out / "report.json").read_text()))
    return survey, runs, (x, y, elev + bump)


@pytest.mark.slow  # a real run with a survey (real)
def test_real_run_lists_sources_and_areas(real):
    survey, runs, _ = real
    _, r = runs["two"]
    src = r["input"]["sources"]
    assert [Path(s["path"]).name for s in src] == ["etopo5_nw_europe.nc", "survey.nc"]
    assert src[1]["crs"] == "WGS 84 / UTM zone 29N" and src[1]["spacing_m"] == [200.0, 200.0]
    assert src[1]["blend_km"] == 10.0 and src[0]["spacing_deg"][1] == pytest.approx(1 / 12)
    sea = r["counts"]["sea_area_km2"]
    assert src[0]["sea_area_km2"] + src[1]["sea_area_km2"] == pytest.approx(sea, rel=1e-9)
    # the survey is 60 × 60 km (less the band and islands): by hand at most the core's
    # (60 − 2·(10 + 0.6))² = 1 505 km² plus the band's half, at least its sea part
    assert 600.0 < src[1]["sea_area_km2"] < 60.0 * 60.0 - 2 * 120.0 * 10.6 + 4 * 10.6**2 + 1200
    one = runs["one"][1]["input"]["sources"]
    assert len(one) == 1 and one[0]["sea_share"] == 1.0


@pytest.mark.slow  # a real run with a survey (real)
def test_real_run_keeps_the_survey_detail(real):
    survey, runs, (x, y, elev) = real
    from scipy.interpolate import RegularGridInterpolator

    out, r = runs["two"]
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        px, py = ds["mesh_node_x"][:], ds["mesh_node_y"][:]
        depth = ds["mesh_node_depth"][:].astype(float)
        which = ds["mesh_node_bathymetry_source"][:]
    core = (px > x[0] + 12e3) & (px < x[-1] - 12e3) & (py > y[0] + 12e3) & (py < y[-1] - 12e3)
    assert core.sum() > 20
    # inside the survey's core the vertices' depths are the survey's own (bilinear on its
    # 200 m grid; the file is float32), and say so
    own = np.maximum(-RegularGridInterpolator((y, x), elev)(np.column_stack([py[core], px[core]])), 0)
    wet = own > 5.0
    np.testing.assert_allclose(depth[core][wet], own[wet], atol=0.5)
    # at the coast, max(−E, 0) is taken before or after interpolating: within |∇E| · h
    np.testing.assert_allclose(depth[core][~wet], own[~wet], atol=2.0)
    assert (which[core] == 2).all() and (which[~core] >= 1).all()
    far = (px < x[0] - 12e3) | (px > x[-1] + 12e3) | (py < y[0] - 12e3) | (py > y[-1] + 12e3)
    assert (which[far] == 1).all()
    # the deep is meshed: more vertices within 12 km of it than without the survey
    def near(run):
        with netCDF4.Dataset(runs[run][0] / "mesh.nc") as ds:
            return int(np.sum(np.hypot(ds["mesh_node_x"][:] - PIT_XY[0],
                                       ds["mesh_node_y"][:] - PIT_XY[1]) < 12e3))
    assert near("two") > near("one") + 3


@pytest.mark.slow  # a real run with a survey (real)
def test_real_run_info_names_the_sources(real, capsys):
    _, runs, _ = real
    out, _ = runs["two"]
    assert main(["info", str(out / "mesh.nc")]) == 0
    text = capsys.readouterr().out
    assert "bathymetry sources" in text
    line = next(ln for ln in text.splitlines() if "survey.nc" in ln)
    assert "200 × 200 m" in line and "UTM zone 29N" in line and "vertices" in line


def test_cli_source_options(tmp_path, capsys, asset):
    path = str(asset.source)
    # --blend with one source, and a per-source option given the wrong number of times
    assert main(["mesh", "--blend", "5", "--out", str(tmp_path / "a")]) == 1
    assert "--blend needs two" in capsys.readouterr().err
    assert main(["mesh", "--bathymetry", path, "--bathymetry", path, "--positive", "up",
                 "--positive", "up", "--positive", "up", "--out", str(tmp_path / "b")]) == 1
    assert "--positive is given 3 times for 2" in capsys.readouterr().err
    # a later source outside the domain is named in one line
    far = tmp_path / "far.nc"
    write_survey(far, np.arange(0.0, 5000.0, 500.0), np.arange(0.0, 5000.0, 500.0),
                 -np.ones((10, 10)), pyproj.CRS.from_epsg(32601))
    assert main(["mesh", *SMALL, "--bathymetry", path, "--bathymetry", str(far),
                 "--out", str(tmp_path / "c")]) == 1
    err = capsys.readouterr().err
    assert "far.nc has no data inside the domain" in err and len(err.strip().splitlines()) == 1
    for name in "abc":
        assert not (tmp_path / name).exists()


def test_a_cell_diagonal_off_the_equator_against_a_geodesic():
    """A 0.1° × 0.05° grid at 55–58°N: its widest cell (at 55°N) has the diagonal pyproj's
    geodesic gives from (0°, 55°N) to (0.1°E, 55.05°N), not the equator's."""
    from meshviz.core.inputs.mosaic import Source

    b = grid(plane, np.linspace(0.0, 3.0, 31), np.linspace(55.0, 58.0, 61), "north")
    _, _, d = pyproj.Geod(ellps="WGS84").inv(0.0, 55.0, 0.1, 55.05)
    assert Source(b).diagonal_m == pytest.approx(d, rel=5e-3)
