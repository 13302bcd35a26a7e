"""Open-boundary segments (issue 19, item 3): the open boundary split by side of the bbox,
named in every format, read back by independent readers (meshio, py2dm, xugrid, netCDF4 and
the formats' published layouts)."""

from __future__ import annotations

import types

import netCDF4
import numpy as np
import pytest

from meshviz.core.geo.segments import label_boundary, segment_table
from meshviz.core.io import read_mesh, write_mesh
from meshviz.core.mesh import COAST, OPEN

meshio = pytest.importorskip("meshio")

NO_FILE = types.SimpleNamespace(tagged=None)  # a sea from the bathymetry: segments by side


def _west_and_south_open(island_mesh):
    """The island mesh (5 km square, 1 km cells, UTM 30N at 3°W) with its west and south
    sides open: by construction west = x 500 km, south = y 6000 km."""
    import dataclasses

    mesh, depth = island_mesh
    p, e = mesh.points, mesh.boundary_edges
    west = (p[e[:, 0], 0] == 500_000) & (p[e[:, 1], 0] == 500_000)
    south = (p[e[:, 0], 1] == 6_000_000) & (p[e[:, 1], 1] == 6_000_000)
    tags = np.where(west | south, OPEN, COAST).astype(np.int8)
    mesh = dataclasses.replace(mesh, boundary_tags=tags)
    lon, lat = mesh.lonlat[:, 0], mesh.lonlat[:, 1]
    bbox = (lon.min(), lon.max(), lat.min(), lat.max())
    return label_boundary(mesh, NO_FILE, bbox), depth, west, south


def test_open_edges_are_labelled_by_the_side_they_lie_on(island_mesh):
    mesh, _, west, south = _west_and_south_open(island_mesh)
    expected = np.where(west, 11, np.where(south, 12, 1))
    np.testing.assert_array_equal(mesh.boundary_labels, expected)
    assert mesh.label_names == {1: "coast", 11: "open-west", 12: "open-south"}


def test_segment_table_lists_each_string_with_nodes_and_true_length(island_mesh):
    import pyproj

    mesh, _, _, _ = _west_and_south_open(island_mesh)
    rows = segment_table(mesh)
    assert [(r["name"], r["kind"], r["nodes"], r["island"]) for r in rows] == [
        ("open-west", "open", 6, False), ("open-south", "open", 6, False),
        ("coast", "coast", 11, False), ("coast.2", "coast", 4, True)]
    # 5 km each side in UTM at its central meridian: true length 5 km / k0 (0.9996), ±0.1 %
    for r in rows[:2]:
        assert r["length_km"] == pytest.approx(5.0 / 0.9996, rel=1e-3)
    # the west side from its north end down to the south-west corner, by geodesic
    geod = pyproj.Geod(ellps="WGS84")
    _, _, d = geod.inv(*rows[0]["start"], *rows[0]["end"])
    assert d / 1e3 == pytest.approx(rows[0]["length_km"], rel=1e-6)  # a straight meridian
    assert rows[0]["start"][1] > rows[0]["end"][1]  # north to south, water on the left


def test_labels_name_only_the_segments_the_mesh_has(island_mesh):
    """Every outer edge open, the island coast: the names are exactly the labels present, and
    with no coast edge at all no coast name."""
    import dataclasses

    mesh, _ = island_mesh
    e = mesh.boundary_edges
    island = np.isin(e, [14, 15, 20, 21]).all(axis=1)
    tags = np.where(island, COAST, OPEN).astype(np.int8)
    lon, lat = mesh.lonlat[:, 0], mesh.lonlat[:, 1]
    bbox = (lon.min(), lon.max(), lat.min(), lat.max())
    m = label_boundary(dataclasses.replace(mesh, boundary_tags=tags), NO_FILE, bbox)
    assert m.label_names == {1: "coast", 11: "open-west", 12: "open-south", 13: "open-east", 14: "open-north"}
    # without the island's edges (labelling needs no triangles), nothing is coast
    outer = dataclasses.replace(mesh, boundary_edges=e[~island], boundary_tags=tags[~island])
    assert set(label_boundary(outer, NO_FILE, bbox).label_names) == {11, 12, 13, 14}


def test_closed_strings_are_measured_round_their_whole_ring(island_mesh):
    """A closed basin: the mainland and the island are closed strings, their lengths the whole
    perimeter (20 km and 4 km in UTM at its central meridian: true length / k0 = 0.9996)."""
    import dataclasses

    mesh, _ = island_mesh
    mesh = dataclasses.replace(mesh, boundary_tags=np.full(len(mesh.boundary_edges), COAST, np.int8))
    rows = segment_table(label_boundary(mesh, NO_FILE, (-3.1, -2.9, 54.1, 54.2)))
    assert [(r["nodes"], r["island"]) for r in rows] == [(20, False), (4, True)]
    assert rows[0]["length_km"] == pytest.approx(20.0 / 0.9996, rel=1e-3)
    assert rows[1]["length_km"] == pytest.approx(4.0 / 0.9996, rel=1e-3)
    assert rows[0]["start"] == rows[0]["end"]  # a closed ring ends where it starts


def test_the_nearest_side_counts_degrees_of_longitude_at_their_length():
    """At 60°N a degree of longitude is half a degree of latitude long: a point 0.2° east of the
    west side and 0.15° south of the north side is nearer the west side (0.1° of arc)."""
    from meshviz.core.geo.segments import SIDES, side_of

    bbox = (-10.0, -4.0, 55.0, 60.0)
    pts = np.array([[-9.8, 59.85], [-4.1, 59.8], [-7.0, 55.05], [-9.9, 57.0]])
    assert [SIDES[k] for k in side_of(pts, bbox)] == ["west", "east", "south", "west"]
    # and against pyproj's geodesic distance to each side (along the parallel / meridian)
    import pyproj

    geod = pyproj.Geod(ellps="WGS84")
    for (lon, lat), k in zip(pts, side_of(pts, bbox)):
        d = [geod.inv(lon, lat, -10.0, lat)[2], geod.inv(lon, lat, lon, 55.0)[2],
             geod.inv(lon, lat, -4.0, lat)[2], geod.inv(lon, lat, lon, 60.0)[2]]
        assert k == int(np.argmin(d))


def _grd(path):
    """fort.14 / gr3 by the published layout, with the names meshviz writes after "="."""
    lines = [ln.split() for ln in path.read_text().splitlines()]
    ne, np_ = int(lines[1][0]), int(lines[1][1])
    it = iter(lines[2 + np_ + ne:])
    out = {}
    for kind in ("open", "land"):
        count = int(next(it)[0])
        next(it)
        strings = []
        for _ in range(count):
            head = next(it)
            name = head[-1]  # "... boundary k: name"
            strings.append((name, [int(next(it)[0]) for _ in range(int(head[0]))]))
        out[kind] = strings
    return out


@pytest.mark.parametrize("name", ["fort.14", "hgrid.gr3"])
def test_fort14_and_gr3_have_one_open_string_per_segment_in_the_stated_order(tmp_path,
                                                                            island_mesh, name):
    mesh, depth, _, _ = _west_and_south_open(island_mesh)
    strings = _grd(write_mesh(tmp_path / name, mesh, node_data={"depth": depth}))
    # west first (north to south), then south (west to east), sharing the corner node 1
    assert strings["open"] == [("open-west", [31, 25, 19, 13, 7, 1]),
                               ("open-south", [1, 2, 3, 4, 5, 6])]
    (mainland, land), (isle, island) = strings["land"]
    assert mainland == "coast" and land[0] == 6 and land[-1] == 31  # from the open ends
    assert isle == "coast.2" and set(island) == {15, 16, 21, 22}


def test_2dm_node_strings_are_named(tmp_path, island_mesh):
    py2dm = pytest.importorskip("py2dm")
    mesh, depth, _, _ = _west_and_south_open(island_mesh)
    path = write_mesh(tmp_path / "mesh.2dm", mesh, node_data={"depth": depth})
    with py2dm.Reader(str(path)) as m:
        strings = [(s.name, s.nodes) for s in m.iter_node_strings()]
    assert strings[:2] == [("open-west", (31, 25, 19, 13, 7, 1)),
                           ("open-south", (1, 2, 3, 4, 5, 6))]
    assert [s[0] for s in strings[2:]] == ["coast", "coast.2"]


def test_msh_physical_groups_numbered_and_named_by_segment(tmp_path, island_mesh):
    mesh, _, west, south = _west_and_south_open(island_mesh)
    path = write_mesh(tmp_path / "mesh.msh", mesh)
    m = meshio.read(path)
    assert {k: v.tolist() for k, v in m.field_data.items()} == {
        "coast": [1, 1], "open-west": [11, 1], "open-south": [12, 1], "sea": [3, 2]}
    lines = [(np.unique(p).tolist(), c.data) for c, p in zip(m.cells, m.cell_data["gmsh:physical"])
             if c.type == "line"]
    by_group = {tuple(p): {tuple(sorted(e)) for e in d.tolist()} for p, d in lines}
    e = mesh.boundary_edges
    assert by_group[(11,)] == {tuple(sorted(x)) for x in e[west].tolist()}
    assert by_group[(12,)] == {tuple(sorted(x)) for x in e[south].tolist()}
    assert len(by_group[(1,)]) == len(e) - 10
    assert read_mesh(path)["segment_counts"] == {"coast": 14, "open-west": 5, "open-south": 5}


def test_ugrid_boundary_segments_with_their_names(tmp_path, island_mesh):
    mesh, _, west, south = _west_and_south_open(island_mesh)
    path = write_mesh(tmp_path / "mesh.nc", mesh)
    with netCDF4.Dataset(path) as ds:
        v = ds["mesh_edge_boundary_segment"]
        assert v.location == "edge" and v.mesh == "mesh"
        assert v.flag_values.tolist() == [0, 1, 11, 12]
        assert v.flag_meanings == "interior coast open-west open-south"
        seg = dict(zip(map(tuple, ds["mesh_edge_nodes"][:].tolist()), v[:].tolist()))
        edges = ds["mesh_boundary_nodes"][:]
    np.testing.assert_array_equal(edges, mesh.boundary_edges)
    np.testing.assert_array_equal([seg[tuple(sorted(e))] for e in edges.tolist()],
                                  np.where(west, 11, np.where(south, 12, 1)))
    assert read_mesh(path)["segment_counts"] == {"coast": 14, "open-west": 5, "open-south": 5}
    xugrid = pytest.importorskip("xugrid")
    uds = xugrid.open_dataset(path)
    assert uds["mesh_edge_boundary_segment"].attrs["flag_meanings"] == \
        "interior coast open-west open-south"


def test_vtu_boundary_segment_cell_data(tmp_path, island_mesh):
    mesh, _, west, south = _west_and_south_open(island_mesh)
    path = write_mesh(tmp_path / "mesh.vtu", mesh)
    m = meshio.read(path)
    tri, lines = m.cell_data["boundary_segment"]
    assert (tri == 0).all()
    np.testing.assert_array_equal(lines, np.where(west, 11, np.where(south, 12, 1)))
    assert read_mesh(path)["segment_counts"] == {"coast": 14, "open-west": 5, "open-south": 5}
