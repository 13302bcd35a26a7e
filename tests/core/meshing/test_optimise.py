"""Flips and vertex moves after MMG2D in the integrated metric (meshviz.core.meshing.optimise)."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pyproj
import pytest

from meshviz.core.gauges.anisotropy import element_sizes
from meshviz.core.gauges.quality import assess, shape_gauge
from meshviz.core.mesh import COAST, Mesh
from meshviz.core.meshing.optimise import R_SLACK, iter_optimise
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


class IsotropicMetric:
    """Duck-typed metric: h = 3 everywhere, no projection (J = I)."""

    grid = SimpleNamespace(dx=1e9, dy=1e9,
                           sample=lambda xy: (None, None, np.tile(np.eye(2), (len(xy), 1, 1))))

    def tensor_at(self, xy):
        return np.tile([1 / 9, 0.0, 1 / 9], (len(xy), 1))

    def at(self, xy):
        return SimpleNamespace(anisotropy=np.ones(len(xy)), h_par=np.full(len(xy), 3.0), h_perp=np.full(len(xy), 3.0))


class Identity:
    def inverse(self, x, y):
        return np.asarray(x), np.asarray(y)


def _quad_mesh():
    # p0 p1 is the long diagonal of a kite: (p0, p1, p2) is flat (height 0.5 on a base of 4)
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 0.5], [2.0, -3.0]])
    tri = np.array([[0, 1, 2], [1, 0, 3]])
    be = np.array([[1, 2], [2, 0], [0, 3], [3, 1]])
    return Mesh(pts, tri, be, np.full(4, COAST, np.int8), pyproj.CRS("EPSG:32630"), pts.copy())


def _beta(mesh, metric):
    p = mesh.points[mesh.triangles]
    e = np.stack([p[:, 1] - p[:, 0], p[:, 2] - p[:, 1], p[:, 0] - p[:, 2]], axis=1)
    return shape_gauge(np.hypot(e[..., 0], e[..., 1]) / 3.0)


def test_the_flat_triangle_of_a_kite_is_flipped_away():
    mesh, metric = _quad_mesh(), IsotropicMetric()
    out, info = drain(iter_optimise(mesh, metric, Identity()))
    out.validate()
    # by hand (eq. 8): the flat triangle, sides 4, 2.062, 2.062 (perimeter b = 8.123):
    # √(3 · 8.123 · 0.123 · 4 · 4) / (8.123 · 4) = 0.213; after the flip both triangles have
    # sides 2.062, 3.5, 3.606: √(3 · 9.167 · 5.044 · 2.167 · 1.956) / (9.167 · 3.606) = 0.734
    assert _beta(mesh, metric).min() == pytest.approx(0.2132, abs=1e-3)
    assert info["flips"] == 1 and info["moves"] == 0  # every vertex is on the boundary
    assert sorted(map(sorted, out.triangles.tolist())) == [[0, 2, 3], [1, 2, 3]]
    assert _beta(out, metric) == pytest.approx([0.7337, 0.7337], abs=1e-3)
    np.testing.assert_array_equal(out.points, mesh.points)
    np.testing.assert_array_equal(out.boundary_edges, mesh.boundary_edges)


@pytest.fixture(scope="module")
def jittered(synthetic_bathymetry):
    """MMG2D's mesh of Fig. 2's profile, interior vertices then shaken by ±35 % of their nearest
    edge (keeping every triangle positive), so that it has many poor elements to repair."""
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1),
        mesher=dataclasses.replace(COARSE.mesher, optimise=False))
    prep = prepare(synthetic_bathymetry, params)
    r = drain(iter_run(prep, params))
    m = r.mesh
    rng = np.random.default_rng(7)
    edges = m.edges()
    length = np.hypot(*(m.points[edges[:, 1]] - m.points[edges[:, 0]]).T)
    near = np.full(m.n_vertices, np.inf)
    np.minimum.at(near, edges.ravel(), np.repeat(length, 2))
    interior = np.ones(m.n_vertices, bool)
    interior[m.boundary_edges.ravel()] = False
    pts = m.points + (interior * near * 0.35)[:, None] * rng.uniform(-1, 1, m.points.shape)
    while True:  # put back the vertices of inverted triangles until there are none
        area = dataclasses.replace(m, points=pts).areas()
        if (area > 0).all():
            break
        back = np.unique(m.triangles[area <= 0])
        pts[back] = m.points[back]
    lon, lat = prep.projector.inverse(pts[:, 0], pts[:, 1])
    shaken = dataclasses.replace(m, points=pts, lonlat=np.column_stack([lon, lat]))
    shaken.validate()
    return prep, r.metric, shaken


def test_poor_elements_are_repaired_and_the_boundary_and_anisotropy_kept(jittered):
    prep, metric, mesh = jittered
    before = assess(mesh, metric)
    out, info = drain(iter_optimise(mesh, metric, prep.projector))
    after = assess(out, metric)
    out.validate()
    poor_before, poor_after = int((before.beta < 0.5).sum()), int((after.beta < 0.5).sum())
    assert poor_before > 200
    assert poor_after < 0.5 * poor_before
    assert after.beta.mean() > before.beta.mean() + 0.01
    assert after.beta.min() >= before.beta.min()
    # the boundary kept: the same edges, tags and coordinates; interior vertices moved, added
    # (splits) or removed (collapses), two triangles per interior vertex (Euler, fixed boundary)
    added, removed = info["vertices_added"], info["vertices_removed"]
    assert out.n_vertices == mesh.n_vertices + added - removed
    assert out.n_elements == mesh.n_elements + 2 * (added - removed)
    np.testing.assert_array_equal(out.points[out.boundary_edges], mesh.points[mesh.boundary_edges])
    np.testing.assert_array_equal(out.boundary_tags, mesh.boundary_tags)
    # every vertex of the output is an input vertex (moved or not) or a new one, and its lon/lat
    # is the projection's inverse of its point
    lon, lat = prep.projector.inverse(out.points[:, 0], out.points[:, 1])
    np.testing.assert_allclose(out.lonlat, np.column_stack([lon, lat]), atol=1e-9)
    assert info["vertices_moved"] > 50
    # the guard: no more elements elongated beyond R_SLACK × the metric's r than before
    def too_long(m):
        c = m.points[m.triangles].mean(axis=1)
        r = element_sizes(m.points, m.triangles, prep.grid.sample(c)[2])[2]
        return int((r > R_SLACK * metric.at(c).anisotropy).sum())
    assert too_long(out) <= too_long(mesh)


def test_the_searched_moves_shrink_the_tail_unless_left_out(jittered):
    """The same shaken mesh, optimised with and without the tail (its collapses and the searched
    moves of meshviz.core.meshing.search; the explorer's view-first preview leaves them out):
    with it, fewer elements with β < 0.5 and no worse a worst β; without, no time spent on it."""
    prep, metric, mesh = jittered
    on, info_on = drain(iter_optimise(mesh, metric, prep.projector))
    off, info_off = drain(iter_optimise(mesh, metric, prep.projector, search=False))
    b_on, b_off = assess(on, metric).beta, assess(off, metric).beta
    assert (b_on < 0.5).sum() < (b_off < 0.5).sum()
    assert b_on.min() >= b_off.min()
    for stage in ("tail_collapses", "search"):
        assert info_on["cpu_seconds"][stage] > 0.0 and info_off["cpu_seconds"][stage] == 0.0


def test_the_pipeline_optimises_by_default_and_reports_it(jittered, synthetic_bathymetry):
    prep, _, _ = jittered
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1))
    assert params.mesher.optimise is True
    r = drain(iter_run(prepare(synthetic_bathymetry, params), params))
    assert r.meshed.optimised["flips"] + r.meshed.optimised["moves"] > 0
    assert "optimise" in r.meshed.seconds


def test_a_flip_that_gains_nothing_is_not_made():
    """A 4 × 1 rectangle split by a diagonal: the other diagonal gives the same two triangles
    (sides 1, 4, √17; β = 0.368 by eq. 8, below the 0.6 worked on), so a flip gains nothing and
    is not made (a flip must raise the worst β of the pair, by more than MIN_GAIN)."""
    pts = np.array([[0.0, 0.0], [12.0, 0.0], [12.0, 3.0], [0.0, 3.0]])
    tri = np.array([[0, 1, 2], [0, 2, 3]])
    be = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    mesh = Mesh(pts, tri, be, np.full(4, COAST, np.int8), pyproj.CRS("EPSG:32630"), pts.copy())
    metric = IsotropicMetric()  # h = 3: the rectangle is 4 × 1 in the metric
    assert _beta(mesh, metric) == pytest.approx([0.368, 0.368], abs=1e-3)
    out, info = drain(iter_optimise(mesh, metric, Identity()))
    assert info["flips"] == 0 and info["moves"] == 0
    np.testing.assert_array_equal(out.triangles, mesh.triangles)


def test_the_guard_bounds_by_hand(monkeypatch):
    """keeps_anisotropy on hand-made values (its measurement, anisotropy, stubbed with them):
    a new triangle may reach 1.2 × the metric's r or the old triangle's r, whichever is larger,
    and no more; h⊥ may fall to 0.8 × the metric's or the old one's, whichever is smaller."""
    import meshviz.core.meshing.guards as opt

    # metric: r 2, h⊥ 1000 m at every centroid; five candidates' realised r and h⊥
    r_new = np.array([2.3, 2.5, 3.0, 3.3, 2.0])
    h_new = np.array([900.0, 900.0, 900.0, 900.0, 450.0])
    monkeypatch.setattr(opt, "anisotropy", lambda *a: (r_new, h_new, np.full(5, 2.0), np.full(5, 1000.0)))
    r_old = np.array([1.0, 1.0, 3.0, 3.0, 1.0])
    h_old = np.array([2000.0, 2000.0, 2000.0, 2000.0, 500.0])
    ok = opt.keeps_anisotropy((None, None, None), (r_old, h_old), metric=None)
    # 2.3 ≤ 2.4; 2.5 > 2.4; 3.0 ≤ the old 3.0; 3.3 > the old 3.0 (not 20 % on top of it);
    # h⊥ 450 < min(800, 500)
    assert ok.tolist() == [True, False, True, False, False]
    h_new[4] = 600.0  # ≥ the old 500 m, though < 0.8 × 1000
    assert opt.keeps_anisotropy((None, None, None), (r_old, h_old), metric=None)[4]


def test_the_guard_takes_the_metric_of_the_corners_by_hand(monkeypatch):
    """Read at the corners too (hand-made values: r 2, h⊥ 1000 m at the centroid; corners r 2, 5
    and 1, the second with h⊥ 400 m), h⊥ may fall to 0.8 × 400 = 320 m and no further; r may
    reach 1.2 × their mean 2.5 = 3 (MEAN: flips and moves) or 1.2 × their largest 5 = 6
    (EXTREME: splits and collapses), and no further."""
    import meshviz.core.meshing.guards as opt

    r_new = np.array([2.9, 3.1, 5.9, 6.1, 2.0, 2.0])
    h_new = np.array([900.0, 900.0, 900.0, 900.0, 330.0, 310.0])
    monkeypatch.setattr(opt, "anisotropy", lambda *a: (r_new, h_new, np.full(6, 2.0), np.full(6, 1000.0)))
    sizes = [(np.full(6, 2000.0), np.full(6, 1000.0)), (np.full(6, 2000.0), np.full(6, 400.0)),
             (np.full(6, 1000.0), np.full(6, 1000.0))]
    old = (np.ones(6), np.full(6, 2000.0))
    got = {}
    for at in (opt.MEAN, opt.EXTREME):
        corners = iter(sizes)
        monkeypatch.setattr(opt, "_sizes", lambda xy, metric: next(corners))
        got[at] = opt.keeps_anisotropy((None, None, None), old, metric=None, at=at).tolist()
    assert got[opt.MEAN] == [True, False, False, False, True, False]
    assert got[opt.EXTREME] == [True, True, True, False, True, False]
