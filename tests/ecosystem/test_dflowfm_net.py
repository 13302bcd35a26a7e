"""mesh_net.nc read by D-Flow FM's own Python tools: dfm_tools (through xugrid), hydrolib-core
and meshkernel (which rebuild the cells from the net links, as D-Flow FM does)."""

from __future__ import annotations

import numpy as np
import pytest

from tests.ecosystem.conftest import edge_set

pytestmark = pytest.mark.filterwarnings("ignore")


def test_dfm_tools_reads_nodes_faces_bed_level_and_crs(written):
    dfmt = pytest.importorskip("dfm_tools")
    mesh = written.mesh
    uds = dfmt.open_partitioned_dataset(str(written.path("dflowfm")))
    grid = uds.grid
    assert (grid.n_node, grid.n_face, grid.n_edge) == (mesh.n_vertices, mesh.n_elements,
                                                      len(mesh.edges()))
    np.testing.assert_array_equal(grid.node_x, mesh.points[:, 0])
    np.testing.assert_array_equal(grid.face_node_connectivity, mesh.triangles)
    assert grid.crs.to_epsg() == mesh.crs.to_epsg() and grid.is_projected
    z = uds["mesh2d_node_z"]
    assert z.attrs["units"] == "m" and z.attrs["positive"] == "up"  # bed level, D-Flow FM's sign
    np.testing.assert_array_equal(z.values, -written.model_depth)


def test_hydrolib_reads_the_net_and_meshkernel_finds_the_cells(written):
    """hydrolib-core reads the net through meshkernel, which finds the cells from the net
    links: every triangle, plus each island bounded by at most MAX_CELL_NODES links (D-Flow FM
    and meshkernel take such a ring for a cell, docs/formats.md)."""
    pytest.importorskip("meshkernel")
    from hydrolib.core.dflowfm.net.models import NetworkModel

    mesh = written.mesh
    m2 = NetworkModel(filepath=written.path("dflowfm")).network._mesh2d
    np.testing.assert_array_equal(m2.mesh2d_node_x, mesh.points[:, 0])
    np.testing.assert_array_equal(m2.mesh2d_node_z, -written.model_depth)
    assert edge_set(m2.mesh2d_edge_nodes) == edge_set(mesh.edges())
    faces = [tuple(sorted(f[f >= 0])) for f in m2.mesh2d_face_nodes]
    ours = {tuple(sorted(t)) for t in mesh.triangles.tolist()}
    extra = [f for f in faces if f not in ours]
    small_islands = [r for r in written.segments if r["island"] and r["nodes"] <= 6]
    assert ours <= set(faces) and len(extra) == len(small_islands)


def test_hydrolib_reads_the_open_boundary_polylines(written):
    """mesh_bnd.pli: one polyline per open string of the report, named as it, whose points are
    the string's nodes: together they run along every open edge of the mesh."""
    from hydrolib.core.dflowfm.polyfile.parser import read_polyfile

    from tests.ecosystem.conftest import open_edges, string_edges

    mesh = written.mesh
    objects = read_polyfile(written.path("pli"))["objects"]
    opens = [r for r in written.segments if r["kind"] == "open"]
    assert [(o.metadata.name, o.metadata.n_rows) for o in objects] == \
        [(r["name"], r["nodes"]) for r in opens]
    at = {tuple(p): i for i, p in enumerate(mesh.points.tolist())}
    lines = [[at[(pt.x, pt.y)] for pt in o.points] for o in objects]
    assert string_edges(lines) == open_edges(mesh)
