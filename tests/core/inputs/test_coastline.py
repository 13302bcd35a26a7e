"""Coastlines from vector files (meshviz.core.inputs.coastline): land polygons, coastline lines,
another CRS, bad files, and the GSHHG cut of the paper's domain."""

from __future__ import annotations

import pathlib
import shutil

import numpy as np
import pytest
import shapely

from meshviz.core.errors import ReadError
from meshviz.core.inputs.bathymetry import Bathymetry
from meshviz.core.inputs.coastline import load_coastline
from meshviz.core.params import COARSE, FINE
from meshviz.core.pipeline import prepare

pyogrio = pytest.importorskip("pyogrio")
ROOT = pathlib.Path(__file__).resolve().parents[3]
GSHHG = ROOT / "meshviz" / "data" / "gshhg_h_nw_europe.gmt"


@pytest.fixture(scope="module")
def bathy():
    """1/12° grid, 10°W–2°W, 54°–59°N: 100 m deep west of 5°W, land (50 m) east of it."""
    lon = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
    lat = np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    elev = np.where(lon[None, :] < -5.0, -100.0, 50.0) * np.ones((lat.size, 1))
    return Bathymetry(lon, lat, elev, "synthetic", "elevation")


def _write(path, geoms, crs="EPSG:4326", driver="GeoJSON"):
    geoms = np.asarray(geoms)
    kind = shapely.GeometryType(shapely.get_type_id(geoms[0])).name.title().replace("string", "String")
    pyogrio.raw.write(str(path), shapely.to_wkb(geoms), field_data=[], fields=[], crs=crs,
                      driver=driver, geometry_type=kind)
    return path


def _circle(lon, lat, r):
    t = np.linspace(0, 2 * np.pi, 65)[:-1]
    return np.column_stack([lon + r * np.cos(t) / np.cos(np.radians(lat)), lat + r * np.sin(t)])


# The file's coast is at 6°W, a degree west of the grid's: its land takes the strip 6°W–5°W
# off the sea; and an island of radius 0.2° (lat) at 8°W 56.5°N that the grid does not have.
COAST_LINE = shapely.LineString([(-6.0, 54.0), (-6.0, 59.0)])
ISLAND = _circle(-8.0, 56.5, 0.2)


def _check_sea(sea):
    ext = sea.exterior.lonlat
    coast = ext[np.isclose(ext[:, 0], -6.0, atol=1e-6)]
    assert len(coast) >= 2 and ext[:, 0].max() == pytest.approx(-6.0, abs=1e-6)
    assert len(sea.islands) == 1
    isl = sea.islands[0].lonlat
    assert np.allclose(isl.mean(axis=0), [-8.0, 56.5], atol=0.01)


def test_lines_decide_land_with_the_bathymetry(tmp_path, bathy):
    path = _write(tmp_path / "coast.geojson", [COAST_LINE, shapely.LinearRing(ISLAND)])
    coast = load_coastline(path, bathy.bbox, bathy)
    assert coast.kind == "lines" and coast.features == 2 and coast.polygons == 2
    land = coast.land
    for lon, lat, is_land in ((-5.5, 56.0, True), (-6.5, 56.0, False), (-8.0, 56.5, True),
                              (-3.0, 58.0, True), (-9.5, 55.0, False)):
        assert land.contains(shapely.Point(lon, lat)) == is_land, (lon, lat)
    _check_sea(prepare(bathy, COARSE, coastline=coast).sea)


def test_land_polygons(tmp_path, bathy):
    mainland = shapely.box(-6.0, 53.0, -1.0, 60.0)
    path = _write(tmp_path / "land.geojson", [mainland, shapely.Polygon(ISLAND)])
    coast = load_coastline(path, bathy.bbox, bathy)
    assert coast.kind == "polygons"
    _check_sea(prepare(bathy, COARSE, coastline=coast).sea)


def test_lines_in_a_projected_crs_are_transformed(tmp_path, bathy):
    import pyproj

    to_utm = pyproj.Transformer.from_crs(4326, 32630, always_xy=True)
    coords = np.column_stack(to_utm.transform(*ISLAND.T))
    line = np.column_stack(to_utm.transform(np.full(50, -6.0), np.linspace(54.0, 59.0, 50)))
    path = _write(tmp_path / "utm.gpkg", [shapely.LineString(line), shapely.LinearRing(coords)],
                  crs="EPSG:32630", driver="GPKG")
    coast = load_coastline(path, bathy.bbox, bathy)
    assert coast.land.contains(shapely.Point(-8.0, 56.5))
    assert not coast.land.contains(shapely.Point(-6.5, 56.0))


def _land(path, bathy, **kw):
    import warnings

    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        coast = load_coastline(path, bathy.bbox, bathy, **kw)
    return coast, [str(w.message) for w in record]


def _inside(geom, lon, lat) -> bool:
    return bool(geom.contains(shapely.Point(lon, lat)))


def test_gis_polylines_with_a_narrow_gap_are_joined(tmp_path, bathy):
    """A coast digitised in a GIS as three polylines: two meet end to end, a 3.3 km cut
    (0.03° of latitude) separates them from the third; the grid's cell is 9.3 km."""
    pieces = [shapely.LineString([(-6.0, 54.0), (-6.0, 55.5)]),
              shapely.LineString([(-6.0, 55.5), (-6.0, 56.5)]),
              shapely.LineString([(-6.0, 56.53), (-6.0, 59.0)])]
    path = _write(tmp_path / "coast.shp", pieces, driver="ESRI Shapefile")
    coast, msgs = _land(path, bathy)
    whole, none = _land(_write(tmp_path / "whole.geojson", [COAST_LINE]), bathy)
    assert none == []
    assert coast.land.symmetric_difference(whole.land).area < 1e-9  # the same land
    assert [g.how for g in coast.gaps] == ["joined"]
    assert coast.gaps[0].km == pytest.approx(0.03 * 111.195, rel=1e-3)
    assert msgs == [f"{path}: 1 coastline line end(s) inside the bbox closed: 1 joined straight "
                    f"(within --coast-snap 9.27 km): 3.3 km at -6.0000°E 56.5000°N"]


def test_a_wide_gap_is_crossed_by_the_bathymetry_isobath(tmp_path, bathy):
    # a 33 km gap (0.3°) in the file's coast at 6°W: the grid's own coast (5°W) holds there
    pieces = [shapely.LineString([(-6.0, 54.0), (-6.0, 56.0)]),
              shapely.LineString([(-6.0, 56.3), (-6.0, 59.0)])]
    path = _write(tmp_path / "gap.geojson", pieces)
    coast, msgs = _land(path, bathy)
    (gap,) = coast.gaps
    assert gap.how == "isobath" and gap.km == pytest.approx(33.36, rel=1e-3)
    assert len(msgs) == 1 and "1 wider, crossed by the bathymetry's 0 m isobath: 33.4 km" in msgs[0]
    land = coast.land
    # in the circle through the two ends (radius 16.7 km + one 9.3 km cell = 0.234° of lat),
    # the grid says water west of 5°W: no land there; the file's land holds outside it
    assert not _inside(land, -5.8, 56.15) and not _inside(land, -5.7, 56.2)
    assert _inside(land, -5.8, 55.5) and _inside(land, -5.8, 56.8)
    assert _inside(land, -5.2, 56.15)  # beyond the circle (0.42° of lon at 56°N)
    assert not _inside(land, -6.5, 56.15)
    # and with a snap wider than the gap it is joined straight instead
    joined, _ = _land(path, bathy, snap_km=40.0)
    assert [g.how for g in joined.gaps] == ["joined"] and _inside(joined.land, -5.8, 56.15)


def test_an_east_west_gap_is_measured_on_the_ellipsoid(tmp_path, bathy):
    """The coast steps 0.1° of longitude east at 56.5°N: a 6.1 km gap by pyproj's geodesic on
    the mean sphere (cos 56.5° shortens a degree of longitude to 0.55 of one of latitude; the
    ellipsoid's is 0.35 % longer there), within the 9.3 km snap, so it is joined straight."""
    import pyproj

    pieces = [shapely.LineString([(-6.0, 54.0), (-6.0, 56.5)]),
              shapely.LineString([(-5.9, 56.5), (-5.9, 59.0)])]
    coast, msgs = _land(_write(tmp_path / "step.geojson", pieces), bathy)
    (gap,) = coast.gaps
    _, _, metres = pyproj.Geod(a=6_371_008.8, f=0.0).inv(-6.0, 56.5, -5.9, 56.5)
    assert gap.km == pytest.approx(metres / 1e3, rel=1e-3)
    _, _, metres = pyproj.Geod(ellps="WGS84").inv(-6.0, 56.5, -5.9, 56.5)
    assert gap.km == pytest.approx(metres / 1e3, rel=5e-3)
    assert gap.how == "joined" and len(msgs) == 1 and "1 joined straight" in msgs[0]
    assert _inside(coast.land, -5.95, 56.0) and not _inside(coast.land, -5.95, 57.0)


@pytest.mark.parametrize("land_east", [True, False])
def test_land_at_exactly_0_m_is_land(tmp_path, land_east):
    """A grid whose land is a flat 0 m (a polder, a marsh), east or west of a coast at 6°W: the
    lines' class with the 0 m nodes is the land ("at or above 0 m"), the −20 m side the sea."""
    lon = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
    lat = np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    sea_side = (lon < -6.0) if land_east else (lon > -6.0)
    flat = Bathymetry(lon, lat, np.where(sea_side[None, :], -20.0, 0.0) * np.ones((lat.size, 1)),
                      "flat", "elevation")
    coast, _ = _land(_write(tmp_path / "c.geojson", [shapely.LineString([(-6.0, 54.0), (-6.0, 59.0)])]), flat)
    east, west = _inside(coast.land, -4.0, 56.5), _inside(coast.land, -8.0, 56.5)
    assert (east, west) == ((True, False) if land_east else (False, True))


def test_the_land_area_leaves_out_its_lakes(tmp_path, bathy):
    """Land polygons with a lake: the area is the land's less the lake's, against pyproj's
    geodesic area of the same polygon (holes subtracted)."""
    import pyproj

    land = shapely.Polygon([(-5.0, 55.0), (-2.5, 55.0), (-2.5, 58.0), (-5.0, 58.0)],
                           [[(-4.0, 56.0), (-3.0, 56.0), (-3.0, 57.0), (-4.0, 57.0)]])
    coast, _ = _land(_write(tmp_path / "lake.geojson", [land]), bathy)
    # pyproj sums the rings' signed areas: exterior counter-clockwise, holes clockwise
    dense = shapely.geometry.polygon.orient(shapely.segmentize(land, 0.01), 1.0)
    want, _ = pyproj.Geod(ellps="WGS84").geometry_area_perimeter(dense)
    assert coast.land_area == pytest.approx(abs(want), rel=1e-3)
    lake, _ = pyproj.Geod(ellps="WGS84").geometry_area_perimeter(shapely.segmentize(
        shapely.Polygon(land.interiors[0]), 0.01))
    assert abs(lake) > 0.05 * abs(want)  # the lake matters at this tolerance
    assert not _inside(coast.land, -3.5, 56.5)  # the lake is water


def test_a_line_stopping_short_of_the_edge_and_an_unclosed_island(tmp_path, bathy):
    # the coast stops 2 km short of the bbox's north edge (59°N); the island ring is open
    # by one of its 64 sides (2 km)
    line = shapely.LineString([(-6.0, 54.0), (-6.0, 59.0 - 2.0 / 111.195)])
    island = shapely.LineString(ISLAND[:-1])
    coast, msgs = _land(_write(tmp_path / "short.geojson", [line, island]), bathy)
    assert sorted(g.how for g in coast.gaps) == ["joined", "joined"]
    assert _inside(coast.land, -8.0, 56.5) and _inside(coast.land, -5.5, 58.99)
    assert not _inside(coast.land, -6.5, 58.99)
    assert len(msgs) == 1 and "2 joined straight" in msgs[0]


def test_crossing_lines_are_refused_naming_where(tmp_path, bathy):
    pieces = [shapely.LineString([(-6.5, 54.0), (-5.5, 59.0)]),
              shapely.LineString([(-5.5, 54.0), (-6.5, 59.0)])]
    path = _write(tmp_path / "x.geojson", pieces)
    with pytest.raises(ReadError, match=r"coastline lines cross or overlap at -6\.0000°E "
                                        r"56\.5000°N: a coast cannot cross itself"):
        load_coastline(path, bathy.bbox, bathy)


def test_missing_coastline_file_is_reported_before_pyogrio_is_needed(tmp_path, bathy,
                                                                      monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pyogrio", None)  # as if the extra were not installed
    with pytest.raises(ReadError, match=r"coastline file not found: .*nope\.shp"):
        load_coastline(tmp_path / "nope.shp", bathy.bbox, bathy)
    path = _write(tmp_path / "c.geojson", [COAST_LINE])
    with pytest.raises(ReadError, match=r"needs pyogrio: pip install 'meshviz\[coastline\]'"):
        load_coastline(path, bathy.bbox, bathy)


def test_a_coastline_across_the_antimeridian(tmp_path):
    """A file in -180..180 and a bbox of 175..185: the features east of 180° come shifted."""
    lon = np.arange(175.0, 185.0 + 1e-9, 1 / 12)
    lat = np.arange(-20.0, -15.0 + 1e-9, 1 / 12)
    elev = np.where(lon[None, :] < 182.0, -100.0, 50.0) * np.ones((lat.size, 1))
    b = Bathymetry(lon, lat, elev, "pacific", "elevation")
    # the coast at 178°W = 182°E, written as the file has it
    path = _write(tmp_path / "c.geojson", [shapely.LineString([(-178.0, -20.0), (-178.0, -15.0)])])
    coast = load_coastline(path, b.bbox, b)
    assert _inside(coast.land, 183.0, -17.0) and not _inside(coast.land, 181.0, -17.0)
    assert coast.land.bounds[0] == pytest.approx(182.0) and coast.land.bounds[2] == pytest.approx(185.0)


@pytest.mark.parametrize("content, needle", [(None, "not found"),
                                             ("not json", "not a readable vector file")])
def test_bad_files(tmp_path, bathy, content, needle):
    path = tmp_path / "bad.geojson"
    if content is not None:
        path.write_text(content)
    with pytest.raises(ReadError, match=needle):
        load_coastline(path, bathy.bbox, bathy)


def test_nothing_inside_the_bbox(tmp_path, bathy):
    path = _write(tmp_path / "far.geojson", [shapely.box(100, 10, 101, 11)])
    with pytest.raises(ReadError, match="no coastline inside the bbox"):
        load_coastline(path, bathy.bbox, bathy)


# ------------------------------------------------------------------------- the GSHHG cut


@pytest.fixture(scope="module")
def gshhg_sea(asset):
    coast = load_coastline(GSHHG, asset.bbox, asset)
    return coast, prepare(asset, COARSE, coastline=coast)


@pytest.mark.slow
def test_gshhg_cut_of_the_paper_domain(gshhg_sea):
    coast, prepared = gshhg_sea
    # clipped to the grid (its last column is 12.917°E): 1 934 land polygons, 1.703·10⁶ km²
    assert coast.kind == "lines" and coast.features == 2243 and coast.polygons == 1934
    assert coast.land_area == pytest.approx(1.7028e12, rel=1e-3)  # m²
    # The sea the paper quotes is 3.1·10⁶ km²; ETOPO-5's 0 m coast gives 3.175·10⁶
    assert prepared.sea.area == pytest.approx(3.1032e12, rel=1e-3)
    assert len(prepared.domain(COARSE.metric).islands) == 50
    assert len(prepared.domain(FINE.metric).islands) == 968


@pytest.mark.skipif(shutil.which("gmt") is None or
                    not pathlib.Path("/usr/share/gmt-gshhg/binned_GSHHS_h.nc").is_file(),
                    reason="gmt and gmt-gshhg-high are not installed")
def test_cut_script_reproduces_the_gshhg_cut(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("cut_gshhg", ROOT / "assets" / "cut_gshhg.py")
    cut = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cut)
    output = tmp_path / "gshhg.gmt"
    assert cut.main(["--output", str(output)]) == 0
    assert output.read_bytes() == GSHHG.read_bytes()
