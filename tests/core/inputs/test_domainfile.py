"""A domain from a file (issue 18, item 8): closed loops with tagged pieces, the tags carried
into every format, depths floored where the bathymetry has land, coverage checked."""

from __future__ import annotations

import json
from pathlib import Path

import netCDF4
import numpy as np
import pyproj
import pytest
import shapely

from meshviz.cli import main
from meshviz.core.errors import ReadError
from meshviz.core.mesh import COAST, OPEN
from tests.conftest import write_lonlat_grid

pyogrio = pytest.importorskip("pyogrio")
meshio = pytest.importorskip("meshio")

# The sea drawn by a modeller: a box 9°W–4.5°W, 55°–58°N whose west side is open sea in two
# pieces (tag 100 north of 56.5°N, 102 south of it) and north side too (101), the rest coast
# (tag 1), and a square island (tag 5) at 7°W 56.5°N.
W, E, S, N, MID = -9.0, -4.5, 55.0, 58.0, 56.5
ISLAND = [(-7.2, 56.3), (-6.8, 56.3), (-6.8, 56.7), (-7.2, 56.7)]
LINES = [shapely.LineString([(W, N), (W, MID)]), shapely.LineString([(W, S), (E, S)]),
         shapely.LineString([(E, S), (E, N)]), shapely.LineString([(E, N), (W, N)]),
         shapely.LinearRing(ISLAND), shapely.LineString([(W, MID), (W, S)])]
TAGS = [100, 1, 1, 101, 5, 102]
OPEN_TAGS = "100,101,102"


def _write(path, geoms, tags=None, driver="ESRI Shapefile", field="PhysID"):
    geoms = np.asarray(geoms, dtype=object)
    kind = shapely.GeometryType(shapely.get_type_id(geoms[0])).name.title().replace("string", "String")
    kind = "LineString" if kind == "Linearring" else kind
    data = [] if tags is None else [np.asarray(tags, np.int32)]
    pyogrio.raw.write(str(path), shapely.to_wkb(geoms), field_data=data,
                      fields=[] if tags is None else [field], crs="EPSG:4326", driver=driver,
                      geometry_type=kind)
    return path


def _grid(path: Path) -> Path:
    """1/12° over 10°W–2°W, 54°–59°N: 100 m deep west of 5°W, land (50 m) east of it."""
    lon = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
    lat = np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    z = np.where(lon[None, :] < -5, -100.0, 50.0) * np.ones((lat.size, 1))
    return write_lonlat_grid(path, lon, lat, z)


# ------------------------------------------------------------------------------- reading


def test_lines_joined_end_to_end_into_tagged_loops(tmp_path):
    from meshviz.core.inputs.domainfile import load_domain

    # the pieces in any order and direction, as a GIS leaves them
    order = [3, 5, 0, 4, 2, 1]
    lines = [LINES[k] if k % 2 else shapely.reverse(LINES[k]) for k in order]
    d = load_domain(_write(tmp_path / "d.shp", lines, [TAGS[k] for k in order]),
                    tag_field="PhysID", open_tags=[100, 101, 102])
    assert d.tags == [1, 5, 100, 101, 102] and d.open_tags == {100, 101, 102}
    assert d.names() == {1: "coast-1", 5: "coast-5", 100: "open-100", 101: "open-101",
                         102: "open-102"}
    assert d.bbox == (W, E, S, N)
    ring, tags = d.exterior, d.exterior_tags
    assert shapely.LinearRing(ring).is_ccw
    # each segment's tag is that of the side it lies on (checked from its middle)
    mid = 0.5 * (ring + np.roll(ring, -1, axis=0))
    side = np.where(mid[:, 0] == W, np.where(mid[:, 1] > MID, 100, 102),
                    np.where(mid[:, 1] == N, 101, 1))
    np.testing.assert_array_equal(tags, side)
    ((isle, isle_tags),) = d.islands
    assert not shapely.LinearRing(isle).is_ccw and set(isle_tags.tolist()) == {5}


def test_polygons_get_the_tag_of_the_polygon_each_side_came_from(tmp_path):
    from meshviz.core.inputs.domainfile import load_domain

    # two polygons sharing the meridian 7°W: the inner edge vanishes in their union
    west = shapely.box(W, S, -7.0, N)
    east = shapely.box(-7.0, S, E, N)
    d = load_domain(_write(tmp_path / "p.gpkg", [west, east], [100, 1], driver="GPKG"),
                    tag_field="PhysID", open_tags=[100])
    ring, tags = d.exterior, d.exterior_tags
    assert not np.any(np.isclose(ring[:, 0], -7.0) & (ring[:, 1] > S) & (ring[:, 1] < N))
    mid = 0.5 * (ring + np.roll(ring, -1, axis=0))
    np.testing.assert_array_equal(tags, np.where(mid[:, 0] < -7.0, 100, 1))


@pytest.mark.parametrize("lines, needle", [
    # one line missing: the gap it leaves, from one end to the other (issue 27: --domain-snap)
    (LINES[1:4], r"do not join end to end into closed loops: 1 gap\(s\) wider than --domain-snap "
                 r"0 km: 334 km between -9\.00000°E 55\.00000°N and -9\.00000°E 58\.00000°N; give a "
                 r"wider --domain-snap or fix the file there"),
    (LINES[:4] + LINES[5:] + [shapely.LineString([(W, N), (-8.0, 57.0)])],
     r"at -9\.00000°E 58\.00000°N: 3 line ends meet there"),
])
def test_lines_that_do_not_close_are_refused_naming_where(tmp_path, lines, needle):
    from meshviz.core.inputs.domainfile import load_domain

    path = _write(tmp_path / "bad.shp", lines, [1] * len(lines))
    with pytest.raises(ReadError, match=needle):
        load_domain(path, tag_field="PhysID")


def test_tag_field_and_open_tags_are_checked(tmp_path):
    from meshviz.core.inputs.domainfile import load_domain

    path = _write(tmp_path / "d.shp", LINES, TAGS)
    with pytest.raises(ReadError, match=r"no attribute field 'tag' \(fields: PhysID\)"):
        load_domain(path, tag_field="tag")
    with pytest.raises(ReadError, match=r"--open-tags 7 not found in 'PhysID' \(tags there: "
                                        r"1, 5, 100, 101, 102\)"):
        load_domain(path, tag_field="PhysID", open_tags=[7])
    with pytest.raises(ReadError, match="--open-tags needs --tag-field NAME"):
        load_domain(path, open_tags=[100])


@pytest.mark.parametrize("bad", [0, -100, 1.5])
def test_tags_must_be_positive_integers(tmp_path, bad):
    from meshviz.core.inputs.domainfile import load_domain

    path = tmp_path / "d.gpkg"
    geoms = np.asarray(LINES, dtype=object)
    tags = np.asarray([bad if t == 101 else t for t in TAGS], float)
    pyogrio.raw.write(str(path), shapely.to_wkb(geoms), field_data=[tags], fields=["PhysID"],
                      crs="EPSG:4326", driver="GPKG", geometry_type="LineString")
    with pytest.raises(ReadError, match=rf"the tag .PhysID. of feature 4 is {float(bad)!r}; tags must "
                                        r"be positive integers"):
        load_domain(path, tag_field="PhysID")


def test_a_clockwise_loop_keeps_each_segment_with_its_tag(tmp_path):
    """The sea drawn clockwise, west side first: reversed to counter-clockwise, every segment
    keeps the tag of the line it lies on (checked by hand from the segment's middle)."""
    from meshviz.core.inputs.domainfile import load_domain

    cw = [shapely.LineString([(W, S), (W, N)]), shapely.LineString([(W, N), (E, N)]),
          shapely.LineString([(E, N), (E, S)]), shapely.LineString([(E, S), (W, S)])]
    d = load_domain(_write(tmp_path / "cw.shp", cw, [100, 101, 1, 2]), tag_field="PhysID",
                    open_tags=[100, 101])
    ring, tags = d.exterior, d.exterior_tags
    assert shapely.LinearRing(ring).is_ccw
    mid = 0.5 * (ring + np.roll(ring, -1, axis=0))
    want = np.select([mid[:, 0] == W, mid[:, 1] == N, mid[:, 0] == E], [100, 101, 1], 2)
    np.testing.assert_array_equal(tags, want)


def _two_islands(tmp_path):
    from meshviz.core.inputs.domainfile import load_domain

    small = shapely.LinearRing([(-8.0, 57.0), (-7.9, 57.0), (-7.9, 57.1), (-8.0, 57.1)])
    big = shapely.LinearRing([(-6.5, 55.5), (-5.5, 55.5), (-5.5, 56.2), (-6.5, 56.2)])
    lines = LINES[:4] + LINES[5:] + [small, big]
    return load_domain(_write(tmp_path / "isl.shp", lines, [100, 1, 1, 101, 102, 7, 8]),
                       tag_field="PhysID", open_tags=[100, 101, 102])


def test_the_domain_has_its_islands_largest_first_and_open_tags_open(tmp_path):
    from meshviz.core.geo.projection import Projector

    d = _two_islands(tmp_path)
    dom = d.to_domain(Projector(pyproj.CRS.from_epsg(32630)))
    areas = [shapely.Polygon(r.xy).area for r in dom.islands]
    assert len(areas) == 2 and areas[0] > 10 * areas[1]
    assert set(dom.islands[0].labels.tolist()) == {8} and set(dom.islands[1].labels.tolist()) == {7}
    # the --open-tags pieces are the open boundary (kind OPEN), the rest coast
    ext = dom.exterior
    np.testing.assert_array_equal(ext.tags, np.where(np.isin(ext.labels, [100, 101, 102]), OPEN, COAST))
    west = np.isclose(ext.lonlat[:, 0], W) & np.isclose(np.roll(ext.lonlat[:, 0], -1), W)
    assert west.any() and (ext.tags[west] == OPEN).all()
    east = np.isclose(ext.lonlat[:, 0], E) & np.isclose(np.roll(ext.lonlat[:, 0], -1), E)
    assert east.any() and (ext.tags[east] == COAST).all()


def test_long_sides_are_split_at_the_finer_node_spacing_in_lonlat(tmp_path):
    """A bathymetry of 0.25° × 0.1° nodes: the domain's sides are split (in lon/lat, so a
    meridian stays a meridian) into pieces no longer than 0.1°, and keep their tags."""
    from meshviz.core.geo.projection import Projector
    from meshviz.core.inputs.bathymetry import Bathymetry
    from meshviz.core.inputs.domainfile import load_domain

    d = load_domain(_write(tmp_path / "d.shp", LINES, TAGS), tag_field="PhysID", open_tags=[100, 101, 102])
    lon, lat = np.arange(-10.0, -3.0 + 1e-9, 0.25), np.arange(54.0, 59.0 + 1e-9, 0.1)
    bathy = Bathymetry(lon, lat, -100.0 * np.ones((lat.size, lon.size)), "g", "elevation")
    ext = d.to_domain(Projector(pyproj.CRS.from_epsg(32630)), bathy).exterior
    ll = ext.lonlat
    step = np.hypot(*(np.roll(ll, -1, axis=0) - ll).T)
    assert step.max() <= 0.1 + 1e-9 and len(ll) == round(2 * (4.5 + 3.0) / 0.1)
    west = np.isclose(ll[:, 0], W)
    assert west.sum() > 25 and np.allclose(ll[west, 0], W)  # the west side is still a meridian
    mid = 0.5 * (ll + np.roll(ll, -1, axis=0))
    want = np.where(mid[:, 0] == W, np.where(mid[:, 1] > MID, 100, 102), np.where(mid[:, 1] == N, 101, 1))
    np.testing.assert_array_equal(ext.labels, want)


def test_floored_sets_land_and_missing_nodes_inside_to_depth_min(tmp_path):
    """By hand: a 1/4° grid over the domain; nodes inside that are land (≥ 0 m) or missing
    become −depth_min, sea nodes keep their depth, nodes far outside are untouched."""
    from meshviz.core.inputs.bathymetry import Bathymetry
    from meshviz.core.inputs.domainfile import load_domain

    d = load_domain(_write(tmp_path / "d.shp", LINES, TAGS), tag_field="PhysID",
                    open_tags=[100, 101, 102])
    lon, lat = np.arange(-10.0, -3.0 + 1e-9, 0.25), np.arange(54.0, 59.0 + 1e-9, 0.25)
    z = np.full((lat.size, lon.size), -60.0)
    jm, im = int(np.searchsorted(lat, 56.0)), int(np.searchsorted(lon, -6.0))
    z[jm, im] = np.nan            # missing, inside
    z[jm, im + 1] = 12.0          # land, inside
    z[jm, im + 2] = 0.0           # exactly 0 m counts as land
    z[0, 0] = np.nan              # missing, far outside (10°W 54°N)
    z[-1, -1] = 40.0              # land, far outside (3°W 59°N)
    out, count = d.floored(Bathymetry(lon, lat, z, "grid", "elevation"), 25.0)
    assert count == 3
    assert out.elevation[jm, im] == out.elevation[jm, im + 1] == out.elevation[jm, im + 2] == -25.0
    assert np.isnan(out.elevation[0, 0]) and out.elevation[-1, -1] == 40.0
    keep = np.ones_like(z, bool)
    keep[jm, im:im + 3] = False
    np.testing.assert_array_equal(out.elevation[keep], z[keep])


def test_a_loop_outside_the_sea_is_refused(tmp_path):
    from meshviz.core.inputs.domainfile import load_domain

    far = shapely.LinearRing([(0.0, 50.0), (1.0, 50.0), (1.0, 51.0)])
    path = _write(tmp_path / "two.shp", LINES[:4] + LINES[5:] + [far], [1] * 6)
    with pytest.raises(ReadError, match=r"a loop at 0\.00000°E 50\.00000°N lies outside the "
                                        r"largest one"):
        load_domain(path, tag_field="PhysID")


# ---------------------------------------------------------------------------- end to end


@pytest.fixture(scope="module")
def meshed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("domain")
    grid = _grid(tmp / "grid.nc")
    dom = _write(tmp / "domain.shp", LINES, TAGS)
    out = tmp / "out"
    rc = main(["mesh", "--bathymetry", str(grid), "--domain", str(dom), "--tag-field", "PhysID",
               "--open-tags", OPEN_TAGS, "--quiet", "--format", "nc,msh,vtu,fort14,gr3,2dm",
               "--out", str(out)])
    assert rc == 0
    return out, json.loads((out / "report.json").read_text())


def test_the_mesh_fills_the_domain_and_not_more(meshed):
    out, r = meshed
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon, lat = ds["mesh_node_lon"][:], ds["mesh_node_lat"][:]
        tri = ds["mesh_face_nodes"][:]
    tol = 1e-4  # degrees: the projected chords between boundary nodes
    assert lon.min() >= W - tol and lon.max() <= E + tol
    assert lat.min() >= S - tol and lat.max() <= N + tol
    # where the tag changes, the mesh has a node (a new string starts there), on a straight
    # side (56.5°N) as at the corners
    for corner in ((W, N), (W, MID), (W, S)):
        assert np.min(np.hypot(lon - corner[0], lat - corner[1])) < 1e-6
    # no triangle in the island
    cx, cy = lon[tri].mean(axis=1), lat[tri].mean(axis=1)
    isle = shapely.Polygon(ISLAND)
    assert not shapely.contains_xy(isle, cx, cy).any()
    # the sea is the domain as drawn in lon/lat (its sides along meridians and parallels;
    # the bathymetry's coast at 5°W does not cut it)
    box = shapely.segmentize(shapely.box(W, S, E, N), 0.01)
    isle = shapely.segmentize(shapely.Polygon(ISLAND), 0.01)
    assert r["counts"]["sea_area_km2"] == pytest.approx(
        _geodesic_km2(box) - _geodesic_km2(isle), rel=2e-3)
    assert r["counts"]["water_bodies_dropped"] == 0 and r["counts"]["islands_kept"] == 1
    assert "the domain comes from a file" in r["table1"]["not_comparable_because"]


def _geodesic_km2(poly) -> float:
    import pyproj

    area, _ = pyproj.Geod(ellps="WGS84").geometry_area_perimeter(poly)
    return abs(area) / 1e6


def test_land_inside_the_domain_is_a_depth_min_deep_sea(meshed):
    out, r = meshed
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon, depth = ds["mesh_node_lon"][:], ds["mesh_node_depth"][:]
    # east of 5°W the grid has land: floored at 25 m (beyond the two cells that the resampling
    # onto the projected grid and the bilinear sampling blend)
    far = lon > -5.0 + 2 / 12
    assert far.sum() > 0 and np.all(depth[far] == 25.0)
    assert np.all(depth[lon < -5.0 - 2 / 12] == 100.0)
    d = r["domain"]
    assert d["depth_floor_m"] == 25.0 and d["grid_nodes_floored"] > 0
    # the nodes where the grid as read says land: counted independently, bilinearly
    assert d["mesh_nodes_floored"] == int(np.count_nonzero(lon > -5.0 - 1 / 36 - 1e-9))
    assert d["tags"] == {"1": "coast-1", "5": "coast-5", "100": "open-100", "101": "open-101",
                         "102": "open-102"}


def test_the_tags_in_every_format(meshed):
    out, r = meshed
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon, lat = ds["mesh_node_lon"][:], ds["mesh_node_lat"][:]
        e = ds["mesh_boundary_nodes"][:]
        at = {tuple(x): i for i, x in enumerate(ds["mesh_edge_nodes"][:].tolist())}
        on = [at[tuple(sorted(x))] for x in e.tolist()]  # each boundary edge in the edge list
        kind = ds["mesh_edge_boundary_tag"][:][on]
        seg = ds["mesh_edge_boundary_segment"]
        labels, meanings = seg[:][on], seg.flag_meanings
    assert meanings == "interior coast-1 coast-5 open-100 open-101 open-102"
    # each edge's tag from where it lies, computed here from the drawing
    mlon, mlat = lon[e].mean(axis=1), lat[e].mean(axis=1)
    isle = shapely.Polygon(ISLAND).buffer(0.01)
    expected = np.where(np.abs(mlon - W) < 1e-3, np.where(mlat > MID, 100, 102),
                        np.where(np.abs(mlat - N) < 1e-3, 101,
                                 np.where(shapely.contains_xy(isle, mlon, mlat), 5, 1)))
    np.testing.assert_array_equal(labels, expected)
    np.testing.assert_array_equal(kind, np.where(labels >= 100, OPEN, COAST))
    # Gmsh: physical groups numbered by the tag
    m = meshio.read(out / "mesh.msh")
    assert {k: v.tolist() for k, v in m.field_data.items()} == {
        "coast-1": [1, 1], "coast-5": [5, 1], "open-100": [100, 1], "open-101": [101, 1],
        "open-102": [102, 1], "sea": [3, 2]}
    # VTU
    v = meshio.read(out / "mesh.vtu")
    np.testing.assert_array_equal(v.cell_data["boundary_segment"][1], labels)
    # fort.14: one open boundary per tag, by tag; open-100 and open-102 share the node at
    # 56.5°N, open-101 and open-100 the north-west corner
    strings = _fort14_strings(out / "fort.14")
    assert [name for name, _ in strings] == ["open-100", "open-101", "open-102", "coast-1",
                                             "coast-5"]
    (_, n100), (_, n101), (_, n102) = strings[:3]
    assert n100[0] == n101[-1] and n100[-1] == n102[0]
    for node, (x, y) in ((n100[0], (W, N)), (n100[-1], (W, MID)), (n102[-1], (W, S))):
        assert (lon[node - 1], lat[node - 1]) == (pytest.approx(x, abs=1e-9),
                                                  pytest.approx(y, abs=1e-9))
    assert np.all(np.abs(lon[np.array(n100 + n102) - 1] - W) < 1e-4)
    # the report lists the open segments with their node counts and true lengths
    opens = {o["name"]: o for o in r["open_segments"]}
    assert opens["open-100"]["nodes"] == len(n100) and opens["open-100"]["strings"] == 1
    assert opens["open-100"]["length_km"] == pytest.approx(1.5 * 111.25, rel=5e-3)
    assert opens["open-102"]["length_km"] == pytest.approx(1.5 * 111.25, rel=5e-3)


def _fort14_strings(path):
    """[(name, 1-based nodes)] of fort.14's open then land boundaries, by the published
    layout; the name is what meshviz writes after ':' on each count line."""
    lines = [ln.split() for ln in path.read_text().splitlines()]
    ne, np_ = int(lines[1][0]), int(lines[1][1])
    it = iter(lines[2 + np_ + ne:])
    out = []
    for _ in range(2):
        count = int(next(it)[0])
        next(it)
        for _ in range(count):
            head = next(it)
            out.append((head[-1], [int(next(it)[0]) for _ in range(int(head[0]))]))
    return out


def test_a_domain_beyond_the_bathymetry_says_where(tmp_path, capsys):
    grid = _grid(tmp_path / "grid.nc")
    wide = [shapely.LinearRing([(-9.0, 55.0), (-1.0, 55.0), (-1.0, 58.0), (-9.0, 58.0)])]
    dom = _write(tmp_path / "wide.shp", wide)
    assert main(["mesh", "--bathymetry", str(grid), "--domain", str(dom), "--quiet",
                 "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    *warned, err = err.splitlines()
    assert err.startswith("meshviz: error: ") and "does not cover the domain of" in err
    assert [w.split(": the bbox ")[1].split(" reaches")[0] for w in warned] == [
        "W -9.08417° E -0.915833° S 54.9158° N 58.0842°"]  # once, the extent widened by 1.01 cells
    assert "lies beyond the grid (east), within W -2" in err and "E -1° S 55° N 58°" in err
    assert not (tmp_path / "o").exists()


def test_a_domain_a_little_beyond_the_bathymetry_is_refused(tmp_path):
    """0.02° past the grid's east edge (−2°), on a 8° wide domain: 0.25 % of it, still beyond."""
    from meshviz.core.errors import BathymetryError
    from meshviz.core.inputs.bathymetry import load
    from meshviz.core.inputs.domainfile import load_domain

    grid = load(_grid(tmp_path / "grid.nc"))
    ring = [shapely.LinearRing([(-9.98, 55.0), (-1.98, 55.0), (-1.98, 58.0), (-9.98, 58.0)])]
    d = load_domain(_write(tmp_path / "edge.shp", ring))
    with pytest.raises(BathymetryError, match=r"does not cover the domain .*0\.2 % of it lies beyond "
                                              r"the grid \(east\)"):
        d.check_covered(grid)
    inside = load_domain(_write(tmp_path / "in.shp", [shapely.LinearRing([(-9.9, 55.0), (-2.1, 55.0),
                                                                          (-2.1, 58.0), (-9.9, 58.0)])]))
    inside.check_covered(grid)  # within the grid: no error


def test_domain_and_coastline_together_are_refused_before_loading(tmp_path, capsys):
    dom = _write(tmp_path / "d.shp", LINES, TAGS)
    assert main(["mesh", "--domain", str(dom), "--coastline", "gshhg", "--quiet",
                 "--out", str(tmp_path / "o")]) == 1
    assert "--domain and --coastline cannot be combined" in capsys.readouterr().err
