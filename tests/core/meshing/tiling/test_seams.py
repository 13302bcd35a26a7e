"""The gauges near the round-1 cuts (meshviz.core.meshing.tiling.seams), on a hand-made grid of
2 km cells in a uniform metric of size h = 2 km, with β and γ set by hand: which elements and
edges are "near" follows from their centroids and midpoints alone."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from meshviz.core.mesh import COAST, Mesh
from meshviz.core.meshing.tiling.seams import seam_gauges

H = 2000.0


class Uniform:
    """The Metric protocol's ``tensor_at`` for an isotropic metric of size ``H`` everywhere."""

    def tensor_at(self, xy):
        return np.tile([1 / H**2, 0.0, 1 / H**2], (len(xy), 1))


def grid(nx=12, ny=6):
    pts = np.array([(H * i, H * j) for j in range(ny + 1) for i in range(nx + 1)], float)
    tri = []
    for j in range(ny):
        for i in range(nx):
            a = j * (nx + 1) + i
            tri += [(a, a + 1, a + nx + 2), (a, a + nx + 2, a + nx + 1)]
    tri = np.array(tri)
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    edges, count = np.unique(e, axis=0, return_counts=True)
    bnd = edges[count == 1]
    mesh = Mesh(pts, tri, bnd, np.full(len(bnd), COAST, np.int8), pyproj.CRS.from_epsg(32630),
                np.zeros((len(pts), 2)))
    return mesh, edges


@pytest.mark.parametrize("reach", [1.0, 2.0, 3.0])
def test_near_means_within_reach_local_sizes_of_a_cut(reach):
    mesh, edges = grid()
    cut = np.array([[[12_000.0, 0.0], [12_000.0, 12_000.0]]])  # x = 12 km, the grid's middle
    c = mesh.points[mesh.triangles].mean(axis=1)
    mid = 0.5 * (mesh.points[edges[:, 0]] + mesh.points[edges[:, 1]])
    near_e = np.abs(c[:, 0] - 12_000.0) < reach * H
    near_f = np.abs(mid[:, 0] - 12_000.0) < reach * H
    beta = np.where(near_e, 0.8, 0.9)
    gamma = np.where(near_f, 0.7, 0.95)
    out = seam_gauges(mesh, Uniform(), beta, gamma, edges, cut, reach)
    assert out["elements_near"] == near_e.sum() and out["edges_near"] == near_f.sum()
    assert out["beta_near"] == pytest.approx(0.8) and out["beta_far"] == pytest.approx(0.9)
    assert out["gamma_near"] == pytest.approx(0.7) and out["gamma_far"] == pytest.approx(0.95)
    assert out["beta_difference"] == pytest.approx(-0.1) and out["gamma_difference"] == pytest.approx(-0.25)
    # the interior "rest": elements touching no boundary vertex
    on_b = np.zeros(len(mesh.points), bool)
    on_b[mesh.boundary_edges.ravel()] = True
    inner = ~on_b[mesh.triangles].any(axis=1)
    assert out["beta_far_interior"] == pytest.approx(beta[~near_e & inner].mean())


def test_no_cuts_no_figures():
    mesh, edges = grid(2, 2)
    assert seam_gauges(mesh, Uniform(), np.ones(8), np.ones(len(edges)), edges, np.empty((0, 2, 2))) == {}
