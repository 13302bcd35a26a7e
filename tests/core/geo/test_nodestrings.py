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


# ----------------------------------------------------------------------- the stated order


def grid_with_holes(nx: int, ny: int, holes):
    """A hand-made mesh of nx × ny unit cells (vertex j·(nx+1) + i at (i, j)), two CCW
    triangles per cell except the cells in ``holes``; its boundary edges are the edges of one
    triangle only."""
    pts = np.array([(i, j) for j in range(ny + 1) for i in range(nx + 1)], float)
    tri = []
    for j in range(ny):
        for i in range(nx):
            if (i, j) in holes:
                continue
            a = j * (nx + 1) + i
            tri += [(a, a + 1, a + nx + 2), (a, a + nx + 2, a + nx + 1)]
    tri = np.array(tri)
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    return pts, tri, uniq[count == 1]


def test_a_closed_basin_is_walked_from_its_north_west_corner():
    """All coast: one closed mainland string, starting at the north-west corner (0, 4) and
    running south first (water on the left, counter-clockwise)."""
    pts, tri, edges = grid_with_holes(6, 4, set())
    s = node_strings(pts, tri, edges, np.full(len(edges), COAST))
    (mainland,) = s.land
    nw = 4 * 7 + 0
    assert mainland.closed and mainland.nodes[0] == nw and mainland.nodes[1] == 3 * 7
    # the same with lon/lat given, the corner of the lon/lat box (a sheared box here)
    lonlat = np.column_stack([-8.0 + 0.1 * pts[:, 0] + 0.01 * pts[:, 1], 56.0 + 0.1 * pts[:, 1]])
    (mainland,) = node_strings(pts, tri, edges, np.full(len(edges), COAST), lonlat=lonlat).land
    assert mainland.nodes[0] == nw


def test_islands_come_after_the_mainland_largest_first():
    """Three islands: a 2 × 2-cell hole (8 nodes, area 4), a 2 × 1 one (6 nodes, area 2) and a
    single cell (4 nodes, area 1), given in the opposite order of size."""
    holes = {(1, 1), (4, 1), (5, 1), (1, 4), (2, 4), (1, 5), (2, 5)}
    pts, tri, edges = grid_with_holes(8, 7, holes)
    s = node_strings(pts, tri, edges, np.full(len(edges), COAST))
    mainland, *islands = s.land
    assert not mainland.island and [i.island for i in islands] == [True] * 3
    sizes = [len(i.nodes) for i in islands]
    import shapely

    areas = [shapely.Polygon(pts[i.nodes]).area for i in islands]
    assert sizes == [8, 6, 4] and areas == [4.0, 2.0, 1.0]


def test_open_strings_are_listed_by_label_then_in_walk_order():
    """West side labelled 14, south side 11, north side 12 (the rest coast): the walk from the
    north-west corner meets west, south, then north; the list is by label: south, north,
    west."""
    pts, tri, edges = grid_with_holes(5, 5, set())
    mid = 0.5 * (pts[edges[:, 0]] + pts[edges[:, 1]])
    west, south, north = mid[:, 0] == 0, mid[:, 1] == 0, mid[:, 1] == 5
    labels = np.select([west, south, north], [14, 11, 12], 1)
    tags = np.where(labels > 1, OPEN, COAST)
    s = node_strings(pts, tri, edges, tags, labels)
    assert [o.label for o in s.open] == [11, 12, 14]
    south_string, north_string, west_string = s.open
    np.testing.assert_array_equal(pts[south_string.nodes][:, 1], 0.0)
    assert pts[south_string.nodes[0], 0] < pts[south_string.nodes[-1], 0]  # west to east
    assert pts[north_string.nodes[0], 0] > pts[north_string.nodes[-1], 0]  # east to west
    assert pts[west_string.nodes[0], 1] > pts[west_string.nodes[-1], 1]  # north to south
