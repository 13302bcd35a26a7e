"""Splits, collapses, tail collapses, moves for the edge lengths and the time-step collapses after
MMG2D (meshviz.core.meshing.refine, relax), on hand-made meshes in a metric of known sizes."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.gauges.quality import shape_gauge
from meshviz.core.mesh import signed_areas
from meshviz.core.meshing import refine
from meshviz.core.meshing.refine import cfl_round, collapse_round, split_round, tail_collapse_round, time_steps
from meshviz.core.meshing.relax import relax_round
from meshviz.core.meshing.workmesh import WorkMesh


class Isotropic:
    """Duck-typed metric: size ``h`` everywhere (3 by default), no projection (J = I)."""

    grid = SimpleNamespace(dx=1e9, dy=1e9,
                           sample=lambda xy: (None, None, np.tile(np.eye(2), (len(xy), 1, 1))))

    def __init__(self, h: float = 3.0):
        self.h = h

    def tensor_at(self, xy):
        return np.tile([1 / self.h**2, 0.0, 1 / self.h**2], (len(xy), 1))

    def at(self, xy):
        n = len(xy)
        return SimpleNamespace(anisotropy=np.ones(n), h_perp=np.full(n, self.h), h_par=np.full(n, self.h))


def beta_by_hand(points, triangles, h=3.0):
    """Eq. (8) on Euclidean lengths / h (the isotropic metric), written apart from the code."""
    p = points[triangles]
    b = np.stack([np.hypot(*(p[:, (i + 1) % 3] - p[:, i]).T) for i in range(3)], axis=1) / h
    per = b.sum(axis=1)
    prod = np.prod(per[:, None] - 2 * b, axis=1)
    return np.sqrt(np.maximum(3 * per * prod, 0)) / (per * b.max(axis=1))


def fan(points):
    """Triangles of a fan around vertex 0 over the ring 1..k (counter-clockwise)."""
    k = len(points) - 1
    return np.array([[0, 1 + i, 1 + (i + 1) % k] for i in range(k)])


def test_a_long_interior_edge_is_split_at_its_metric_midpoint():
    """Two flat triangles on a 12-long edge (8 in a metric of h = 1.5): by hand (sides 12, 6.32,
    6.32) β 0.281 each; the edge split at (6, 0) makes four triangles of sides 6, 2, 6.32, β
    0.459, thicker (realised h⊥ 1.97) than the guard's 0.8 × 1.5. In h = 3 they would be
    thinner than it asks, and the split is refused (the guard: h⊥ ≥ min(0.8 h⊥, old h⊥ 2.31))."""
    pts = np.array([[0.0, 0.0], [12.0, 0.0], [6.0, 2.0], [6.0, -2.0]])
    tri = np.array([[0, 1, 2], [1, 0, 3]])
    assert split_round(WorkMesh(pts, tri, Isotropic(3.0)), 0.6, 1e-3) == 0
    s = WorkMesh(pts, tri, Isotropic(1.5))
    assert beta_by_hand(pts, tri) == pytest.approx([0.281, 0.281], abs=0.001)
    assert split_round(s, 0.6, 1e-3) == 1
    np.testing.assert_allclose(s.p[4], [6.0, 0.0], atol=1e-9)
    assert len(s.t) == 4
    a = signed_areas(s.p[s.t[:, 0]], s.p[s.t[:, 1]], s.p[s.t[:, 2]])
    assert (a > 0).all() and a.sum() == pytest.approx(24.0)
    assert beta_by_hand(s.p, s.t) == pytest.approx([0.459] * 4, abs=0.002)
    np.testing.assert_allclose(s.beta(), beta_by_hand(s.p, s.t), atol=1e-9)


def test_a_vertex_next_to_another_is_collapsed():
    """A hexagon of side 3 (unit in the metric) around its centre, one more vertex 0.05 from the
    centre, inside one triangle: that triangle's three become slivers (β ≈ 0); the vertex goes
    (collapsed onto the centre) and the fan of equilateral triangles (β = 1) is back."""
    ring = 3.0 * np.column_stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)])
    pts = np.vstack([[0.0, 0.0], ring, [0.04, 0.03]])
    tri = fan(pts[:7])
    first = tri[0]  # (0, 1, 2): replaced by three around vertex 7
    tri = np.vstack([tri[1:], [[first[0], first[1], 7], [first[1], first[2], 7], [first[2], first[0], 7]]])
    s = WorkMesh(pts, tri, Isotropic())
    assert s.beta().min() < 0.1
    assert collapse_round(s, 0.6, 1e-3) == 1
    assert not s.used()[7] and len(s.t) == 6
    np.testing.assert_allclose(beta_by_hand(s.p, s.t), 1.0, atol=1e-9)


def test_a_vertex_inside_a_triangle_is_joined_to_a_corner():
    """A vertex at the centre of an equilateral triangle of side 3 (h = 3): its three triangles
    have β 0.464 by hand, the best any position gives them (the centre, by symmetry), and its
    edges are 0.577 long, too long for a collapse. The tail collapse joins it to a corner: one
    triangle, β 1 by hand, the corners where they were."""
    corners = np.array([[0.0, 0.0], [3.0, 0.0], [1.5, 1.5 * np.sqrt(3.0)]])
    pts = np.vstack([corners, corners.mean(axis=0)])
    tri = np.array([[0, 1, 3], [1, 2, 3], [2, 0, 3]])
    assert beta_by_hand(pts, tri) == pytest.approx([0.4641] * 3, abs=1e-4)
    assert collapse_round(WorkMesh(pts, tri, Isotropic(3.0)), 0.6, 1e-3) == 0
    s = WorkMesh(pts, tri, Isotropic(3.0))
    assert tail_collapse_round(s, 1e-3, 0) == 1
    assert len(s.t) == 1 and set(s.t[0]) == {0, 1, 2}
    assert beta_by_hand(s.p, s.t) == pytest.approx([1.0], abs=1e-9)
    np.testing.assert_array_equal(s.p[:3], corners)


def test_a_tail_collapse_that_would_make_an_edge_too_long_is_refused(monkeypatch):
    """A vertex 0.3 from a side of a square (β of that sliver 0.11 by hand, h = 3): joined to a
    corner, the square's two triangles are right-isosceles (β 0.717) with a new diagonal √2 × the
    side. With the side 3 (diagonal 1.41 in the metric) it is made; with the side 4.8 (2.26)
    it is refused, and made once TAIL_LONG is 3: the bound on the edge made is what refuses."""
    def square(side):
        pts = np.array([[0.0, 0.0], [side, 0.0], [side, side], [0.0, side], [side / 2, 0.3]])
        return pts, np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])

    pts, tri = square(4.8)
    assert beta_by_hand(pts, tri).min() < 0.3
    assert tail_collapse_round(WorkMesh(*square(3.0), Isotropic(3.0)), 1e-3, 0) == 1
    assert tail_collapse_round(WorkMesh(pts, tri, Isotropic(3.0)), 1e-3, 0) == 0
    monkeypatch.setattr(refine, "TAIL_LONG", 3.0)
    s = WorkMesh(pts, tri, Isotropic(3.0))
    assert tail_collapse_round(s, 1e-3, 0) == 1
    assert len(s.t) == 2 and beta_by_hand(s.p, s.t).min() == pytest.approx(0.7174, abs=1e-4)


def test_a_poor_element_on_the_boundary_keeps_its_boundary_vertices():
    """A sliver of three boundary vertices: no tail collapse (they stay)."""
    pts = np.array([[0.0, 0.0], [6.0, 0.0], [3.0, 0.4]])
    tri = np.array([[0, 1, 2]])
    assert beta_by_hand(pts, tri)[0] < 0.3
    s = WorkMesh(pts, tri, Isotropic(3.0))
    assert tail_collapse_round(s, 1e-3, 0) == 0 and tail_collapse_round(s, 1e-3, 1) == 0
    np.testing.assert_array_equal(s.t, tri)


def test_moves_for_the_edge_lengths():
    """A vertex 0.8 off the centre of the unit hexagon: its edges 2.2–3.8 long (0.73–1.27 in
    the metric). Each round moves it towards the centre, where every edge is unit (the mean of
    the points that would make each edge unit is short of it), and lowers Σ|b − 1|; the
    boundary stays."""
    ring = 3.0 * np.column_stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)])
    pts = np.vstack([[0.8, 0.0], ring])
    tri = fan(pts)
    s = WorkMesh(pts, tri, Isotropic())
    err = np.abs(s.L - 1).sum()
    assert relax_round(s, 0.6) == 1
    assert np.abs(s.L - 1).sum() < err - 0.5
    assert np.hypot(*s.p[0]) < 0.45
    for _ in range(4):
        relax_round(s, 0.6)
    assert np.hypot(*s.p[0]) < 0.05
    np.testing.assert_array_equal(s.p[1:], pts[1:])
    np.testing.assert_allclose(s.L, np.hypot(*(s.p[s.edges[:, 1]] - s.p[s.edges[:, 0]]).T) / 3.0)


@pytest.fixture(scope="module")
def synthetic_run(synthetic_bathymetry):
    from meshviz.core.params import COARSE
    from meshviz.core.pipeline import iter_run, prepare
    from meshviz.core.progress import drain

    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1))
    return drain(iter_run(prepare(synthetic_bathymetry, params), params))


def test_the_time_step_collapse_on_a_real_mesh(synthetic_run):
    """A vertex added 150 m from an interior vertex of a real mesh (in deep water) sets the
    time step; asked for the mesh's own time step before, cfl_round takes it away. The time
    steps are checked against pyproj's geodesic lengths."""
    import pyproj

    r = synthetic_run
    m, metric = r.mesh, r.metric
    depth = metric.grid.sample(m.points)[0]
    interior = np.setdiff1d(np.arange(m.n_vertices), m.boundary_edges.ravel())
    v = interior[np.argmax(depth[interior])]
    t = np.flatnonzero((m.triangles == v).any(axis=1))[0]
    others = [x for x in m.triangles[t] if x != v]
    q = m.points[v] + 150.0 * (m.points[others].mean(axis=0) - m.points[v]) / np.hypot(
        *(m.points[others].mean(axis=0) - m.points[v]))
    a, b, c = m.triangles[t]
    n = m.n_vertices
    tri = np.vstack([np.delete(m.triangles, t, axis=0), [[a, b, n], [b, c, n], [c, a, n]]])
    s = WorkMesh(np.vstack([m.points, q]), tri, metric)
    before, _ = time_steps(s, 1.0)
    target = np.sort(before)[3]  # the added vertex's three triangles are the shortest
    # independent: pyproj's geodesic on the shortest edge of the worst triangle
    worst = int(np.argmin(before))
    lon, lat = r.prepared.projector.inverse(s.p[:, 0], s.p[:, 1])
    geod = pyproj.Geod(ellps="WGS84")
    k = s.t[worst]
    lengths = [geod.inv(lon[k[i]], lat[k[i]], lon[k[(i + 1) % 3]], lat[k[(i + 1) % 3]])[2] for i in range(3)]
    d = np.maximum(metric.grid.sample(s.p[k])[0], 0).max()
    assert before[worst] == pytest.approx(min(lengths) / np.sqrt(9.81 * d), rel=1e-3)
    _, short = time_steps(s, 1.0)
    ends = set(short[worst].tolist())
    assert cfl_round(s, target, 1.0, 0.6) == 1
    after, _ = time_steps(s, 1.0)
    assert after.min() >= 0.95 * target > 2 * before.min()
    # one vertex went, an interior end of the short edge; every other stayed, every triangle
    # positive
    gone = set(np.flatnonzero(~s.used()).tolist())
    assert len(gone) == 1 and gone <= ends and not gone & set(m.boundary_edges.ravel().tolist())
    p = s.p[s.t]
    assert (signed_areas(p[:, 0], p[:, 1], p[:, 2]) > 0).all()


def test_moves_for_the_edge_lengths_are_checked_with_the_integrated_lengths(synthetic_run):
    """On a real mesh (the estimate of the new lengths is not exact there), every vertex moved
    lowers Σ|b − 1| over its edges, measured afresh with eq. (9), and keeps its triangles' worst
    β within the slack (moved vertices share no triangle, so each can be judged alone)."""
    from meshviz.core.meshing.relax import BETA_SLACK, GAIN
    from meshviz.core.metric.paper import segment_lengths

    m, metric = synthetic_run.mesh, synthetic_run.metric
    rng = np.random.default_rng(5)
    pts = m.points.copy()
    inner = np.setdiff1d(np.arange(m.n_vertices), m.boundary_edges.ravel())
    pts[inner] += rng.normal(0, 300.0, (len(inner), 2))  # off the lengths MMG2D gave them
    pts[inner[signed_bad(pts, m.triangles, inner)]] = m.points[inner[signed_bad(pts, m.triangles, inner)]]
    s = WorkMesh(pts, m.triangles, metric)

    def star(points, v):
        tri = m.triangles[(m.triangles == v).any(axis=1)]
        nb = np.setdiff1d(tri.ravel(), [v])
        err = np.abs(segment_lengths(np.repeat(points[v][None], len(nb), 0), points[nb], metric) - 1).sum()
        p = points[tri]
        b = np.stack([segment_lengths(p[:, i], p[:, (i + 1) % 3], metric) for i in range(3)], axis=1)
        return err, shape_gauge(b).min()

    assert relax_round(s, 0.6) > 20
    moved = np.flatnonzero((s.p[:m.n_vertices] != pts).any(axis=1))
    for v in moved:
        e0, b0 = star(pts, v)
        e1, b1 = star(s.p, v)
        assert e1 < e0 - GAIN + 1e-9
        assert b1 >= min(b0 - BETA_SLACK, b0) - 1e-9 and b1 >= min(b0, 0.6) - 1e-9


def signed_bad(points, triangles, verts):
    """Which of ``verts`` belong to an inverted triangle."""
    p = points[triangles]
    bad = signed_areas(p[:, 0], p[:, 1], p[:, 2]) <= 0
    return np.isin(verts, np.unique(triangles[bad]))
