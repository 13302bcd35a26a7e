"""The mesh value (meshviz.core.mesh): its edges against a brute-force set, signed areas against
the shoelace formula, and validate() on hand-broken copies of a hand-made mesh (each breaks one
documented rule)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import MeshingError
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES, edge_index, signed_areas


def test_edges_and_their_index_against_brute_force(island_mesh):
    mesh, _ = island_mesh
    edges, index = mesh.edges_and_index()
    brute = sorted({tuple(sorted((int(t[a]), int(t[b])))) for t in mesh.triangles
                    for a, b in ((0, 1), (1, 2), (2, 0))})
    assert [tuple(e) for e in edges.tolist()] == brute
    for t, ix in zip(mesh.triangles, index):
        for k, (a, b) in enumerate(((0, 1), (1, 2), (2, 0))):
            assert sorted(edges[ix[k]].tolist()) == sorted([t[a], t[b]])
    # Euler for a planar mesh with one hole: V − E + F = 2 − 1 − holes … (1 outer face + 1 hole)
    assert mesh.n_vertices - len(edges) + mesh.n_elements == 0
    e2, _ = edge_index(mesh.triangles[::-1], mesh.n_vertices)
    np.testing.assert_array_equal(e2, edges)  # the same edges whatever the triangle order


def test_signed_areas_by_the_shoelace_formula():
    rng = np.random.default_rng(0)
    p = rng.uniform(-1e3, 1e3, (50, 3, 2))
    want = [0.5 * sum(q[i, 0] * q[(i + 1) % 3, 1] - q[(i + 1) % 3, 0] * q[i, 1] for i in range(3)) for q in p]
    np.testing.assert_allclose(signed_areas(p[:, 0], p[:, 1], p[:, 2]), want, rtol=1e-12)


def test_a_valid_mesh_passes(island_mesh):
    mesh, _ = island_mesh
    mesh.validate()
    assert mesh.areas().sum() == pytest.approx(24e6) and set(TAG_NAMES) == {COAST, OPEN}


@pytest.mark.parametrize("breakage, needle", [
    ("flip", "inverted or zero-area"),
    ("third", "shared by 3 triangles"),
    ("missing-edge", "differ from the mesh's boundary"),
    ("extra-edge", "differ from the mesh's boundary"),
    ("tag", "no coast/open tag"),
    ("unused", "belongs to no triangle"),
])
def test_each_broken_rule_is_named(island_mesh, breakage, needle):
    mesh, _ = island_mesh
    t, e, g, p = mesh.triangles.copy(), mesh.boundary_edges.copy(), mesh.boundary_tags.copy(), mesh.points
    ll = mesh.lonlat
    if breakage == "flip":
        t[3] = t[3, ::-1]
    elif breakage == "third":
        t = np.vstack([t, t[:1, [0, 2, 1]][:, [0, 2, 1]]])  # a copy of triangle 0: its edges thrice
    elif breakage == "missing-edge":
        e, g = e[1:], g[1:]
    elif breakage == "extra-edge":
        e, g = np.vstack([e, [[0, 7]]]), np.append(g, COAST)
    elif breakage == "tag":
        g[0] = 9
    elif breakage == "unused":
        p = np.vstack([p, [[0.0, 0.0]]])
        ll = np.vstack([ll, [[0.0, 0.0]]])
    broken = dataclasses.replace(mesh, points=p, triangles=t, boundary_edges=e, boundary_tags=g, lonlat=ll)
    with pytest.raises(MeshingError, match=needle):
        broken.validate()
