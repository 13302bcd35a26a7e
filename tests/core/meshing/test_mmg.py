"""One MMG2D pass (meshviz.core.meshing.mmg) on the wavy sea: the constrained triangulation it
starts from covers the boundary polygon exactly (shapely), with no vertex added; a pass with
every boundary edge required keeps them bit for bit and its triangles counter-clockwise; in a
uniform isotropic metric of size h its edges come out near unit length and its count near the
density integral's (4/√3) A / h². What MMG2D is handed (``handed``): the long axis's size
divided by ``along_factor``, from eigenvectors and eigenvalues built by hand, and the pass loop
and the warm coarsening pass hand exactly that."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from meshviz.core.mesh import COAST, MeshArrays, edge_index, signed_areas
from meshviz.core.meshing import passes
from meshviz.core.meshing.boundary import discretise
from meshviz.core.meshing.mmg import ccw, handed, initial_triangulation, mmg_pass, mmg_rate
from meshviz.core.params import MesherParams
from meshviz.core.progress import drain
from tests.core.meshing._wavy_sea import Uniform, domain


def _spd(theta, h_long, h_short):
    """[m11, m12, m22] of R(θ) diag(1/h_long², 1/h_short²) R(θ)ᵀ, by matrix products."""
    out = []
    for t, a, b in zip(np.atleast_1d(theta), np.atleast_1d(h_long), np.atleast_1d(h_short)):
        R = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        M = R @ np.diag([1 / a**2, 1 / b**2]) @ R.T
        out.append([M[0, 0], M[0, 1], M[1, 1]])
    return np.array(out)


def test_handed_divides_the_long_size_only():
    rng = np.random.default_rng(7)
    theta = rng.uniform(-np.pi, np.pi, 40)
    h_short = rng.uniform(1e3, 5e3, 40)
    r = np.concatenate([rng.uniform(1.5, 12.0, 37), [1.0, 1.01, 1.02]])  # isotropic, r < the factor
    t = handed(_spd(theta, r * h_short, h_short), 1.03)
    assert t.flags.c_contiguous and t.dtype == np.float64
    for k in range(40):
        w, v = np.linalg.eigh(np.array([[t[k, 0], t[k, 1]], [t[k, 1], t[k, 2]]]))
        h_long, h_sh = 1 / np.sqrt(w[0]), 1 / np.sqrt(w[1])
        assert h_sh == pytest.approx(h_short[k], rel=1e-9)  # h⊥ as asked
        assert h_long == pytest.approx(max(r[k] * h_short[k] / 1.03, h_short[k]), rel=1e-9)
        if r[k] > 1.1:  # the long axis along θ, as asked
            assert abs(v[:, 0] @ [np.cos(theta[k]), np.sin(theta[k])]) == pytest.approx(1.0, abs=1e-9)
    same = _spd(theta, r * h_short, h_short)
    assert np.array_equal(handed(same, 1.0), same)


class _Anisotropic(Uniform):
    """h∥ = 3 h along x, h⊥ = h along y, everywhere."""

    def tensor_at(self, xy):
        return np.tile(_spd(0.0, 3 * self.h, self.h)[0], (len(xy), 1))


def test_the_pass_loop_hands_mmg2d_the_shortened_metric(monkeypatch):
    h = 5_000.0
    bnd = discretise(domain(), Uniform(h), 0.25)
    pts, tri = initial_triangulation(bnd)
    seen = []
    real = passes.iter_one_pass

    def recording(mesh, tensor, ctx, step):
        seen.append((mesh.n_vertices, np.array(tensor)))
        return (yield from real(mesh, tensor, ctx, step))

    monkeypatch.setattr(passes, "iter_one_pass", recording)
    metric = _Anisotropic(h)
    drain(passes.iter_passes(MeshArrays(pts, tri, bnd.edges, bnd.tags), metric,
                             MesherParams(along_factor=1.5, max_passes=2, tolerance=1e-9), passes.Runner()))
    assert len(seen) == 2
    want = _spd(0.0, 2 * h, h)[0]  # 3h / 1.5 along x, h across
    for n, tensor in seen:
        assert tensor.shape == (n, 3) and np.allclose(tensor, want, rtol=1e-9, atol=0)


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


def test_the_warm_coarsening_pass_hands_mmg2d_the_shortened_metric(monkeypatch):
    """The warm remesh's first pass (sizes × COARSEN where the metric changed) starts from the
    same shortened tensor as the pass loop."""
    from meshviz.core.meshing import warm

    h = 5_000.0
    bnd = discretise(domain(), Uniform(h), 0.25)
    pts, tri = initial_triangulation(bnd)
    mesh = MeshArrays(pts, tri, bnd.edges, bnd.tags)
    seen = []

    def recording(m, tensor, ctx, step):
        seen.append(np.array(tensor))
        return m
        yield

    def no_passes(m, *args, **kw):
        return m
        yield

    monkeypatch.setattr(warm, "iter_mmg", recording)
    monkeypatch.setattr(warm, "iter_passes", no_passes)
    changed = np.arange(len(pts)) % 2 == 0
    drain(warm.iter_adapt(mesh, changed, _Anisotropic(h), MesherParams(along_factor=1.5), passes.Runner()))
    (tensor,) = seen
    want = _spd(0.0, 2 * h, h)[0]
    assert np.allclose(tensor[~changed], want, rtol=1e-9, atol=0)
    assert np.allclose(tensor[changed], want / warm.COARSEN**2, rtol=1e-9, atol=0)
