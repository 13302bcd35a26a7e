"""Ordered boundary node strings from tagged edges (shared by fort.14, gr3 and 2DM)."""

import numpy as np
import pytest

from meshviz.core.errors import WriteError
from meshviz.core.geo.nodestrings import node_strings
from meshviz.core.mesh import COAST, OPEN


def _strings(mesh):
    return node_strings(mesh.points, mesh.triangles, mesh.boundary_edges, mesh.boundary_tags)


def test_open_coast_and_island_strings(island_mesh):
    mesh, _ = island_mesh
    s = _strings(mesh)
    # Water on the left: the outer boundary counter-clockwise, so the open west side runs
    # from the north-west corner (30) down to the south-west corner (0) ...
    assert len(s.open) == 1
    np.testing.assert_array_equal(s.open[0].nodes, [30, 24, 18, 12, 6, 0])
    assert s.open[0].tag == OPEN and not s.open[0].closed and not s.open[0].island
    # ... and the mainland coast from there east, north and back west, sharing both ends
    mainland, island = s.land
    np.testing.assert_array_equal(
        mainland.nodes, [0, 1, 2, 3, 4, 5, 11, 17, 23, 29, 35, 34, 33, 32, 31, 30])
    assert mainland.tag == COAST and not mainland.closed and not mainland.island
    # The island clockwise (water on the left), closed, first node not repeated
    assert island.island and island.closed and island.tag == COAST
    assert len(island.nodes) == 4 and set(island.nodes) == {14, 15, 21, 20}
    ring = np.roll(island.nodes, -int(np.argmin(island.nodes)))
    np.testing.assert_array_equal(ring, [14, 20, 21, 15])  # clockwise in x-east, y-north


def test_edge_order_and_direction_do_not_matter(island_mesh):
    mesh, _ = island_mesh
    rng = np.random.default_rng(1)
    perm = rng.permutation(len(mesh.boundary_edges))
    edges = mesh.boundary_edges[perm]
    flip = rng.random(len(edges)) < 0.5
    edges[flip] = edges[flip][:, ::-1]
    s = node_strings(mesh.points, mesh.triangles, edges, mesh.boundary_tags[perm])
    ref = _strings(mesh)
    for a, b in zip(s.open + s.land, ref.open + ref.land):
        if a.closed:
            assert set(a.nodes) == set(b.nodes)
        else:
            np.testing.assert_array_equal(a.nodes, b.nodes)


def test_closed_basin_is_one_closed_mainland_string(island_mesh):
    mesh, _ = island_mesh
    tags = np.full(len(mesh.boundary_edges), COAST, np.int8)
    s = node_strings(mesh.points, mesh.triangles, mesh.boundary_edges, tags)
    assert s.open == []
    mainland, island = s.land
    assert mainland.closed and not mainland.island and len(mainland.nodes) == 20
    assert island.closed and island.island


def test_two_open_stretches_alternate_with_land(island_mesh):
    mesh, _ = island_mesh
    tags = mesh.boundary_tags.copy()
    tags[:5] = OPEN  # the south side too
    s = node_strings(mesh.points, mesh.triangles, mesh.boundary_edges, tags)
    # south + west are one stretch (they meet at the south-west corner)
    assert [len(o.nodes) for o in s.open] == [11]
    np.testing.assert_array_equal(s.open[0].nodes[[0, 5, 10]], [30, 0, 5])
    tags[:] = COAST
    tags[:5] = OPEN
    tags[10:15] = OPEN  # south and north open, east and west coast: two of each
    s = node_strings(mesh.points, mesh.triangles, mesh.boundary_edges, tags)
    assert len(s.open) == 2 and len(s.land) == 3  # 2 mainland stretches + the island
    for land in s.land[:2]:
        assert land.nodes[0] in {o.nodes[-1] for o in s.open}  # each starts where an open ends
        assert land.nodes[-1] in {o.nodes[0] for o in s.open}


def test_touching_rings_are_refused(island_mesh):
    mesh, _ = island_mesh
    edges = np.vstack([mesh.boundary_edges, [[0, 7]]])  # vertex 0 starts two edges
    tags = np.append(mesh.boundary_tags, COAST)
    with pytest.raises(WriteError, match="touch at vertex 0"):
        node_strings(mesh.points, mesh.triangles, edges, tags)
