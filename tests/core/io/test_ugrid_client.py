"""mesh.nc read by xugrid, a UGRID client, as a modeller would: counts, CRS, data on the mesh."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from meshviz.core.io import write_mesh

xugrid = pytest.importorskip("xugrid")
pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning",
                                        "ignore:numba is not installed")


def test_xugrid_reads_counts_crs_and_data(tmp_path, island_mesh):
    mesh, depth = island_mesh
    beta = np.linspace(0.5, 1.0, mesh.n_elements).astype(np.float32)
    write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth.astype(np.float32)},
               face_data={"beta": beta})
    uds = xugrid.open_dataset(tmp_path / "mesh.nc")
    grid = uds.ugrid.grid
    # Every edge: one hole, so Euler gives V - E + F = 1 - 1, E = 36 + 48 = 84
    assert (grid.n_node, grid.n_face, grid.n_edge) == (36, 48, 84)
    # the node coordinates are lon/lat on WGS 84, and xugrid says so; the projected x / y
    # come along as node variables, bit-exact
    assert pyproj.CRS.from_user_input(grid.crs) == pyproj.CRS.from_epsg(4326)
    assert not grid.is_projected
    np.testing.assert_array_equal(grid.node_x, mesh.lonlat[:, 0])
    np.testing.assert_array_equal(grid.node_y, mesh.lonlat[:, 1])
    np.testing.assert_array_equal(uds["mesh_node_x"].values, mesh.points[:, 0])
    np.testing.assert_array_equal(grid.face_node_connectivity, mesh.triangles)
    # xugrid finds the boundary from the topology: the same edges as the file's boundary
    assert {tuple(sorted(e)) for e in grid.boundary_node_connectivity.tolist()} == \
        {tuple(sorted(e)) for e in mesh.boundary_edges.tolist()}
    # Data located on the nodes and on the faces of that grid
    d = uds["mesh_node_depth"]
    assert d.dims == (grid.node_dimension,) and d.dtype == np.float32
    np.testing.assert_array_equal(d.values, depth)
    b = uds["mesh_face_beta"]
    assert b.dims == (grid.face_dimension,)
    np.testing.assert_array_equal(b.values, beta)
    tags = uds["mesh_edge_boundary_tag"]
    assert tags.dims == (grid.edge_dimension,)
    assert tags.attrs["flag_meanings"] == "interior coast open"
    assert int((tags.values == 2).sum()) == 5  # the open west side
    # the tagged edges are the boundary xugrid finds from the faces
    tagged = grid.edge_node_connectivity[tags.values > 0]
    assert {tuple(sorted(e)) for e in tagged.tolist()} == \
        {tuple(sorted(e)) for e in grid.boundary_node_connectivity.tolist()}


def test_every_connectivity_is_read_through_its_start_index(tmp_path, island_mesh):
    """A client applies each array's own ``start_index`` (UGRID 1.0): read with bare netCDF4
    (attribute and values), every array minus its start_index is the mesh's 0-based
    connectivity, and the boundary so read is the boundary xugrid finds from the faces."""
    import netCDF4

    mesh, depth = island_mesh
    write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth})
    with netCDF4.Dataset(tmp_path / "mesh.nc") as ds:
        topo = ds.variables["mesh"]
        read = {}
        for role in ("face_node_connectivity", "edge_node_connectivity", "boundary_node_connectivity"):
            v = ds.variables[getattr(topo, role)]
            assert v.cf_role == role
            read[role] = np.asarray(v[:], np.int64) - int(v.start_index)
        tag = ds.variables["mesh_edge_boundary_tag"]
        meaning = dict(zip(np.atleast_1d(tag.flag_values).tolist(), tag.flag_meanings.split()))
        edge_tag = {tuple(e): meaning[t] for e, t in zip(read["edge_node_connectivity"].tolist(),
                                                         np.asarray(tag[:]).tolist())}
        named = [edge_tag[tuple(sorted(e))] for e in read["boundary_node_connectivity"].tolist()]
    np.testing.assert_array_equal(read["face_node_connectivity"], mesh.triangles)
    np.testing.assert_array_equal(read["edge_node_connectivity"], mesh.edges())
    np.testing.assert_array_equal(read["boundary_node_connectivity"], mesh.boundary_edges)
    assert read["face_node_connectivity"].min() == 0  # vertex 0 is used: 0-based really
    # the tags read through flag_values / flag_meanings: the west side (x = 500 km) is open
    west = (mesh.points[read["boundary_node_connectivity"]][:, :, 0] == 500_000.0).all(axis=1)
    assert named == ["open" if w else "coast" for w in west] and west.sum() == 5
    assert sum(v == "interior" for v in edge_tag.values()) == 84 - 24
    grid = xugrid.open_dataset(tmp_path / "mesh.nc").ugrid.grid
    np.testing.assert_array_equal(grid.face_node_connectivity, mesh.triangles)
    assert {tuple(sorted(e)) for e in read["boundary_node_connectivity"].tolist()} == \
        {tuple(sorted(e)) for e in grid.boundary_node_connectivity.tolist()}
    assert {tuple(e) for e in read["edge_node_connectivity"].tolist()} == \
        {tuple(sorted(e)) for e in grid.edge_node_connectivity.tolist()}
