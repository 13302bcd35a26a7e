"""Sub-meshes and their merge (meshviz.core.meshing.submesh), on a hand-made grid of unit cells
whose graph distances, cut edges and components are known by construction."""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.errors import MeshingError
from meshviz.core.mesh import COAST, INTERFACE, OPEN
from meshviz.core.meshing.submesh import components, edge_keys, layers_from, merge, sub_mesh

NX, NY = 10, 4


def grid(nx=NX, ny=NY):
    """Vertices j·(nx+1) + i at (i, j); cell (i, j) holds triangles 2(j·nx + i) (lower) and
    2(j·nx + i) + 1 (upper), split along the diagonal (i, j)–(i+1, j+1)."""
    pts = np.array([(i, j) for j in range(ny + 1) for i in range(nx + 1)], float)
    tri = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            tri += [(a, a + 1, a + nx + 2), (a, a + nx + 2, a + nx + 1)]
    return pts, np.array(tri)


def cell_column(nx=NX, ny=NY):
    return np.repeat(np.tile(np.arange(nx), ny), 2)


@pytest.mark.parametrize("layers", [1, 2, 3])
def test_layers_from_a_column_of_vertices(layers):
    """Seeds: the vertex column x = 5. Every edge changes x by at most 1, so a vertex's graph
    distance is |x − 5|, and the elements within k layers are the cells of columns 5 − k …
    5 + k − 1: 2k columns of 2 NY triangles."""
    pts, tri = grid()
    seeds = np.flatnonzero(pts[:, 0] == 5)
    hit = layers_from(tri, len(pts), seeds, layers)
    col = cell_column()
    np.testing.assert_array_equal(hit, (col >= 5 - layers) & (col <= 5 + layers - 1))
    assert hit.sum() == 4 * layers * NY


def test_sub_mesh_keeps_the_outer_tags_and_marks_the_cut():
    pts, tri = grid()
    n = len(pts)
    # the outer boundary: open on the west side (x = 0), coast elsewhere
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    keys, count = np.unique(edge_keys(e, n), return_counts=True)
    outer = keys[count == 1]
    a, b = outer // n, outer % n
    west = (pts[a, 0] == 0) & (pts[b, 0] == 0)
    bkeys = dict(zip(outer.tolist(), np.where(west, OPEN, COAST).tolist()))
    left = np.flatnonzero(cell_column() < 4)
    lp, lt, le, ltag, ids = sub_mesh(pts, tri, bkeys, left)
    np.testing.assert_array_equal(lp, pts[ids])
    np.testing.assert_array_equal(ids[lt], tri[left])  # local triangles are the same triangles
    mid = 0.5 * (lp[le[:, 0]] + lp[le[:, 1]])
    want = np.select([mid[:, 0] == 4.0, mid[:, 0] == 0.0], [INTERFACE, OPEN], COAST)
    np.testing.assert_array_equal(ltag, want)
    assert (ltag == INTERFACE).sum() == NY and (ltag == OPEN).sum() == NY
    # each edge runs as in its counter-clockwise triangle: the sub-mesh on its left (cross product)
    inner = 0.5 * (lp[le[:, 0]] + lp[le[:, 1]]) + 0.01 * np.column_stack(
        [-(lp[le[:, 1], 1] - lp[le[:, 0], 1]), lp[le[:, 1], 0] - lp[le[:, 0], 0]])
    assert ((inner[:, 0] > 0) & (inner[:, 0] < 4) & (inner[:, 1] > 0) & (inner[:, 1] < NY)).all()


def test_two_halves_merge_back_into_the_mesh():
    """Cut in two, each half returned unchanged as a task result, merged by their required
    boundary nodes: the same vertices and triangles as the whole (renumbered)."""
    pts, tri = grid()
    n = len(pts)
    col = cell_column()
    results, fixed = [], []
    for half in (col < 5, col >= 5):
        lp, lt, le, ltag, ids = sub_mesh(pts, tri, {}, np.flatnonzero(half))
        results.append({"points": lp, "triangles": lt, "edges": le, "tags": ltag})
        fixed.append(ids[np.unique(le)])
    out_pts, out_tri, remap, used, bed, btg = merge(pts, np.empty((0, 3), np.int64), results, fixed)
    assert len(out_pts) == n and len(out_tri) == len(tri)
    # the triangles are the same sets of coordinates
    as_set = lambda p, t: {tuple(sorted(map(tuple, p[x].tolist()))) for x in t}  # noqa: E731
    assert as_set(out_pts, out_tri) == as_set(pts, tri)
    # MMG2D gives required vertices back within round-off (~1e-9 relative), not bit for bit:
    # they still take their ids
    jitter = [dict(r, points=r["points"] * (1 + 1e-10)) for r in results]
    out2 = merge(pts, np.empty((0, 3), np.int64), jitter, fixed)
    assert len(out2[0]) == n and len(out2[1]) == len(tri)  # the shared nodes were matched
    assert as_set(np.round(out2[0], 6), out2[1]) == as_set(pts, tri)
    # a result whose required vertex moved beyond round-off is refused
    bad = dict(results[0], points=results[0]["points"] + np.where(results[0]["points"][:, 0:1] == 5, 0.1, 0.0))
    with pytest.raises(MeshingError, match="moved a required boundary vertex"):
        merge(pts, np.empty((0, 3), np.int64), [bad, results[1]], fixed)


def test_components_are_the_groups_of_elements_sharing_vertices():
    pts, tri = grid()
    col = cell_column()
    # columns 0–1 and 6–7 do not touch; column 3 touches column 2 through vertices
    sel = np.flatnonzero((col <= 1) | ((col >= 6) & (col <= 7)))
    lab = components(tri, sel)
    assert len(set(lab.tolist())) == 2
    np.testing.assert_array_equal(lab[col[sel] <= 1], lab[0])
    sel = np.flatnonzero((col == 2) | (col == 3))
    assert len(set(components(tri, sel).tolist())) == 1
