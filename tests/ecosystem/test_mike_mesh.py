"""mesh.mesh read by mikeio (DHI's Python reader of MIKE files)."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from tests.ecosystem.conftest import edge_set, land_edges, open_edges

pytestmark = pytest.mark.filterwarnings("ignore")


def test_mikeio_reads_nodes_elements_bathymetry_codes_and_projection(written):
    mikeio = pytest.importorskip("mikeio")
    mesh = written.mesh
    g = mikeio.Mesh(str(written.path("mike"))).geometry
    assert (g.n_nodes, g.n_elements) == (mesh.n_vertices, mesh.n_elements)
    np.testing.assert_array_equal(g.node_coordinates[:, :2], mesh.points)
    np.testing.assert_array_equal(g.node_coordinates[:, 2], -written.model_depth)  # z up, m
    np.testing.assert_array_equal(np.asarray(g.element_table), mesh.triangles)
    assert pyproj.CRS.from_user_input(g.projection_string).equals(mesh.crs, ignore_axis_order=True)
    codes = np.asarray(g.codes)
    opens = [r for r in written.segments if r["kind"] == "open"]
    assert sorted(set(codes.tolist()) - {0}) == [1] + list(range(2, 2 + len(opens)))
    # every open edge has both nodes coded open; no land edge has both (a wall stays a wall)
    on_open = codes >= 2
    assert all(on_open[a] and on_open[b] for a, b in open_edges(mesh))
    assert not any(on_open[a] and on_open[b] and codes[a] == codes[b] for a, b in land_edges(mesh))
    # code 2 + k holds the nodes of the k-th open string of the report (less corners it shares
    # with an earlier one); interior nodes are 0
    for k, row in enumerate(opens):
        assert row["nodes"] - 2 <= np.count_nonzero(codes == 2 + k) <= row["nodes"]
    boundary = np.unique(mesh.boundary_edges)
    assert (codes[np.setdiff1d(np.arange(mesh.n_vertices), boundary)] == 0).all()
    assert edge_set(mesh.boundary_edges) == open_edges(mesh) | land_edges(mesh)
