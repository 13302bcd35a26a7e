"""One MMG2D pass (meshviz.core.meshing.mmg) on the wavy sea: the constrained triangulation it
starts from covers the boundary polygon exactly (shapely), with no vertex added; a pass with
every boundary edge required keeps them bit for bit and its triangles counter-clockwise; in a
uniform isotropic metric of size h its edges come out near unit length and its count near the
density integral's (4/√3) A / h²."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from meshviz.core.mesh import COAST, MeshArrays, edge_index, signed_areas
from meshviz.core.meshing.boundary import discretise
from meshviz.core.meshing.mmg import ccw, initial_triangulation, mmg_pass, mmg_rate
from tests.core.meshing._wavy_sea import Uniform, domain


def test_the_initial_triangulation_covers_the_boundary_polygon():
    bnd = discretise(domain(), Uniform(10_000.0), 0.25)
    pts, tri = initial_triangulation(bnd)
    assert pts is bnd.points or np.array_equal(pts, bnd.points)
    a = signed_areas(*(pts[tri[:, k]] for k in range(3)))
    assert (a > 0).all()
    assert a.sum() == pytest.approx(bnd.polygon().area, rel=1e-12)
    assert shapely.union_all(shapely.polygons(pts[tri])).symmetric_difference(bnd.polygon()).area < 1e-6


def test_ccw_orients_every_triangle():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    tri = np.array([[0, 2, 1], [1, 3, 2]])
    out = ccw(pts, tri)
    assert out.tolist() == [[0, 1, 2], [1, 3, 2]] and tri.tolist() == [[0, 2, 1], [1, 3, 2]]


def test_a_pass_in_a_uniform_metric():
    h = 4_000.0
    bnd = discretise(domain(), Uniform(h), 0.25)
    pts, tri = initial_triangulation(bnd)
    iso = Uniform(h).tensor_at(pts)
    m = mmg_pass(MeshArrays(pts, tri, bnd.edges, bnd.tags), iso)
    for _ in range(2):  # the metric is constant: passes only improve the sampling
        m = mmg_pass(m, Uniform(h).tensor_at(m.points))
    p, t, e, g = m.points, m.triangles, m.edges, m.tags
    # every boundary edge required: the same boundary vertices, bit for bit, and tags kept
    bset = {tuple(x) for x in bnd.points.tolist()}
    got = {tuple(x) for x in p[np.unique(e)].tolist()}
    assert got == bset and (g == COAST).sum() == (bnd.tags == COAST).sum()
    assert (signed_areas(*(p[t[:, k]] for k in range(3))) > 0).all()
    edges, _ = edge_index(t, len(p))
    length = np.hypot(*(p[edges[:, 1]] - p[edges[:, 0]]).T) / h
    assert np.mean((length > 1 / np.sqrt(2)) & (length < np.sqrt(2))) > 0.9
    area = bnd.polygon().area
    assert len(t) == pytest.approx(4 / np.sqrt(3) * area / h**2, rel=0.15)


def test_the_rate_model_falls_with_size():
    assert mmg_rate(46e3) == pytest.approx(50e3)
    assert mmg_rate(3e6) < mmg_rate(754e3) < mmg_rate(192e3) < mmg_rate(46e3)
    assert mmg_rate(0) == mmg_rate(1.0)
