"""ADCIRC fort.14, SCHISM hgrid.gr3 / hgrid.ll and SMS 2DM, read back against the formats'
published descriptions (ADCIRC's "fort.14" page, SCHISM's hgrid.gr3 section, Aquaveo's 2DM
cards), and the 2DM through py2dm, a 2DM reader from PyPI.

adcircpy and pyschism, the ecosystem's own fort.14 and gr3 readers, only run in an
environment of their own (tests/ecosystem, scripts/check_model_readers.sh).
"""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.errors import WriteError
from meshviz.core.io import write_mesh


def _tokens(path):
    return [line.split() for line in path.read_text().splitlines()]


def _read_grd(path):
    """fort.14 / gr3 by the published layout: title; NE NP; NP node lines; NE element lines;
    NOPE; NETA; per open boundary NVDLL [IBTYPEE] and its nodes; NBOU; NVEL; per land boundary
    NVELL IBTYPE and its nodes. Trailing "= ..." comments are ignored as Fortran does."""
    lines = _tokens(path)
    ne, np_ = int(lines[1][0]), int(lines[1][1])
    nodes = np.array([[float(v) for v in ln[:4]] for ln in lines[2:2 + np_]])
    elems = np.array([[int(v) for v in ln[:5]] for ln in lines[2 + np_:2 + np_ + ne]])
    it = iter(lines[2 + np_ + ne:])
    nope, neta = int(next(it)[0]), int(next(it)[0])
    opens = []
    for _ in range(nope):
        head = next(it)
        opens.append(([int(v) for v in head[:2] if v.lstrip("-").isdigit()],
                      [int(next(it)[0]) for _ in range(int(head[0]))]))
    nbou, nvel = int(next(it)[0]), int(next(it)[0])
    lands = []
    for _ in range(nbou):
        head = next(it)
        lands.append((int(head[1]), [int(next(it)[0]) for _ in range(int(head[0]))]))
    return nodes, elems, neta, opens, nvel, lands


def test_fort14(tmp_path, island_mesh):
    mesh, depth = island_mesh
    path = write_mesh(tmp_path / "fort.14", mesh, node_data={"depth": depth})
    nodes, elems, neta, opens, nvel, lands = _read_grd(path)
    # nodes: 1-based number, lon, lat (ICS = 2), depth positive down, bit-exact
    np.testing.assert_array_equal(nodes[:, 0], np.arange(1, 37))
    np.testing.assert_array_equal(nodes[:, 1:3], mesh.lonlat)
    np.testing.assert_array_equal(nodes[:, 3], depth)
    # elements: number, 3 nodes, counter-clockwise triangles
    assert elems.shape == (48, 5) and (elems[:, 1] == 3).all()
    np.testing.assert_array_equal(elems[:, 2:] - 1, mesh.triangles)
    # one open boundary (elevation specified, IBTYPEE 0): the west side, north to south
    assert neta == 6 and len(opens) == 1
    assert opens[0][0] == [6, 0] and opens[0][1] == [31, 25, 19, 13, 7, 1]
    # land: the mainland (IBTYPE 20) sharing its ends with the open boundary, then the
    # island (IBTYPE 21) closed by repeating its first node
    (t1, mainland), (t2, island) = lands
    assert (t1, t2) == (20, 21)
    assert mainland == [1, 2, 3, 4, 5, 6, 12, 18, 24, 30, 36, 35, 34, 33, 32, 31]
    assert len(island) == 5 and island[0] == island[-1] and set(island) == {15, 16, 21, 22}
    assert nvel == 16 + 5


@pytest.mark.parametrize("name, lonlat", [("hgrid.gr3", False), ("hgrid.ll", True)])
def test_gr3_and_ll(tmp_path, island_mesh, name, lonlat):
    mesh, depth = island_mesh
    path = write_mesh(tmp_path / name, mesh, node_data={"depth": depth})
    nodes, elems, neta, opens, nvel, lands = _read_grd(path)
    np.testing.assert_array_equal(nodes[:, 1:3], mesh.lonlat if lonlat else mesh.points)
    np.testing.assert_array_equal(nodes[:, 3], depth)
    np.testing.assert_array_equal(elems[:, 2:] - 1, mesh.triangles)
    assert neta == 6 and opens[0][1] == [31, 25, 19, 13, 7, 1]
    # SCHISM's land flags: 0 land, 1 island; islands are not repeated
    (f1, mainland), (f2, island) = lands
    assert (f1, f2) == (0, 1)
    assert len(mainland) == 16 and len(island) == 4 and nvel == 20
    if lonlat:
        assert "lon/lat" in path.read_text().splitlines()[0]


def test_2dm_with_py2dm(tmp_path, island_mesh):
    py2dm = pytest.importorskip("py2dm")
    mesh, depth = island_mesh
    path = write_mesh(tmp_path / "mesh.2dm", mesh, node_data={"depth": depth})
    with py2dm.Reader(str(path)) as m:
        assert (m.num_nodes, m.num_elements) == (36, 48)
        nodes = list(m.iter_nodes())
        xyz = np.array([[n.x, n.y, n.z] for n in nodes])
        np.testing.assert_array_equal(xyz[:, :2], mesh.points)
        np.testing.assert_array_equal(xyz[:, 2], -depth)  # bed elevation, positive up
        tri = np.array([e.nodes for e in m.iter_elements()]) - 1
        np.testing.assert_array_equal(tri, mesh.triangles)
        strings = [tuple(s.nodes) for s in m.iter_node_strings()]
    assert strings[0] == (31, 25, 19, 13, 7, 1)
    assert strings[1] == (1, 2, 3, 4, 5, 6, 12, 18, 24, 30, 36, 35, 34, 33, 32, 31)
    assert len(strings[2]) == 5 and strings[2][0] == strings[2][-1]


def test_2dm_cards(tmp_path, island_mesh):
    mesh, depth = island_mesh
    lines = _tokens(write_mesh(tmp_path / "mesh.2dm", mesh, node_data={"depth": depth}))
    assert lines[0] == ["MESH2D"]
    e3t = [ln for ln in lines if ln[0] == "E3T"]
    assert len(e3t) == 48 and e3t[0] == ["E3T", "1", "1", "2", "8", "1"]
    nd = [ln for ln in lines if ln[0] == "ND"]
    assert nd[0] == ["ND", "1", "500000.0", "6000000.0", "-10.0"]
    ns = [ln for ln in lines if ln[0] == "NS"]
    assert ns[0] == ["NS", "31", "25", "19", "13", "7", "-1", "open"]  # the last id negative, then the name
    assert max(len(ln) for ln in ns) <= 11  # at most 10 ids a line


@pytest.mark.parametrize("name", ["fort.14", "hgrid.gr3", "hgrid.ll", "mesh.2dm"])
def test_depth_is_required(tmp_path, island_mesh, name):
    mesh, _ = island_mesh
    with pytest.raises(WriteError, match=r"needs node_data\['depth'\]"):
        write_mesh(tmp_path / name, mesh)
    assert list(tmp_path.iterdir()) == []


@pytest.fixture
def closed_basin(island_mesh):
    """The island mesh with its west side turned to coast: a closed basin (no open boundary)
    whose mainland is the outer ring, 20 nodes, and an island of 4 nodes."""
    import dataclasses

    from meshviz.core.mesh import COAST

    mesh, depth = island_mesh
    basin = dataclasses.replace(mesh, boundary_tags=np.full(len(mesh.boundary_tags), COAST, np.int8))
    basin.validate()
    outer = {1, 2, 3, 4, 5, 6, 12, 18, 24, 30, 36, 35, 34, 33, 32, 31, 25, 19, 13, 7}  # by hand
    return basin, depth, outer


@pytest.mark.parametrize("name, flags, repeat", [("fort.14", (20, 21), 1), ("hgrid.gr3", (0, 1), 0)])
def test_closed_basin_mainland_is_not_an_island(tmp_path, closed_basin, name, flags, repeat):
    """ADCIRC: IBTYPE 20 on the mainland, 21 on islands; SCHISM: flag 0 land, 1 island. A closed
    basin's mainland is a closed string too, but it is the outer ring, not an island. fort.14
    closes every closed string by repeating its first node, gr3 does not."""
    mesh, depth, outer = closed_basin
    nodes, elems, neta, opens, nvel, lands = _read_grd(write_mesh(tmp_path / name, mesh,
                                                                  node_data={"depth": depth}))
    assert opens == [] and neta == 0
    (t1, mainland), (t2, island) = lands
    assert (t1, t2) == flags
    assert set(mainland) == outer and len(mainland) == 20 + repeat
    assert set(island) == {15, 16, 21, 22} and len(island) == 4 + repeat
    assert mainland[0] == mainland[-1] if repeat else mainland[0] != mainland[-1]
    assert nvel == 24 + 2 * repeat

    # water on the left: counter-clockwise round the mainland, clockwise round the island
    def signed_area(ids):
        xy = nodes[np.asarray(ids[:len(ids) - repeat]) - 1, 1:3]
        return 0.5 * np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1])

    assert signed_area(mainland) > 0 > signed_area(island)


def test_2dm_closed_basin_strings_repeat_their_first_node(tmp_path, closed_basin):
    mesh, depth, outer = closed_basin
    lines = _tokens(write_mesh(tmp_path / "mesh.2dm", mesh, node_data={"depth": depth}))
    ids, strings = [], []
    for ln in lines:
        if ln[0] != "NS":
            continue
        for tok in ln[1:]:
            if not tok.lstrip("-").isdigit():
                assert ids == [], f"a name inside a string: {ln}"  # only after the closing -id
                continue
            v = int(tok)
            ids.append(abs(v))
            if v < 0:
                strings.append(ids)
                ids = []
    assert len(strings) == 2
    assert set(strings[0]) == outer and len(strings[0]) == 21 and strings[0][0] == strings[0][-1]
    assert set(strings[1]) == {15, 16, 21, 22} and strings[1][0] == strings[1][-1]
