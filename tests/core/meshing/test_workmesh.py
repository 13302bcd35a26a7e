"""The optimiser's working mesh (meshviz.core.meshing.workmesh): flips made in place, star rows
and their partners, and the lookup tables, against tables rebuilt from scratch and numpy's own."""

import numpy as np
from scipy.spatial import Delaunay

from meshviz.core.gauges.quality import shape_gauge
from meshviz.core.meshing.workmesh import WorkMesh, beta_of, distinct, member
from tests.core.meshing.test_refine import Isotropic


def cross(u, v):
    """z of the cross product of 2-D vectors (k, 2) or (2,)."""
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def jittered_mesh(seed: int = 3):
    """A Delaunay triangulation of a jittered 9 × 9 lattice, counter-clockwise."""
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(np.arange(9.0), np.arange(9.0)), axis=-1).reshape(-1, 2) * 3.0
    pts = g + rng.uniform(-0.8, 0.8, g.shape)
    tri = Delaunay(pts).simplices.astype(np.int64)
    p = pts[tri]
    cw = cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]) < 0
    tri[cw] = tri[cw][:, ::-1]
    return pts, tri


def flippable(s: WorkMesh):
    """Interior edges whose two triangles share no triangle with another chosen one and whose
    other diagonal gives two positive triangles, picked by hand from the triangles' vertices."""
    _, t1, k1, t2, k2 = s.pairs()
    taken = np.zeros(len(s.t), bool)
    pick = []
    for i in range(len(t1)):
        a, b = s.t[t1[i]], s.t[t2[i]]
        p, q, c = a[k1[i]], a[(k1[i] + 1) % 3], a[(k1[i] + 2) % 3]
        d = b[(k2[i] + 2) % 3]
        x = s.p
        if taken[t1[i]] or taken[t2[i]]:
            continue
        if cross(x[p] - x[c], x[d] - x[c]) > 0 and cross(x[d] - x[c], x[q] - x[c]) > 0 and len(pick) < 12:
            pick.append(i)
            taken[[t1[i], t2[i]]] = True
    pick = np.array(pick)
    return t1[pick], k1[pick], t2[pick], k2[pick]


def edge_sets(triangles):
    """{undirected edge: sorted triangle indices} by looping over the triangles."""
    out = {}
    for i, t in enumerate(triangles.tolist()):
        for j in range(3):
            out.setdefault(tuple(sorted((t[j], t[(j + 1) % 3]))), []).append(i)
    return {k: sorted(v) for k, v in out.items()}


def test_flips_in_place_match_tables_built_from_scratch():
    pts, tri = jittered_mesh()
    s = WorkMesh(pts, tri, Isotropic())
    s.pairs()  # built before the flips: they must be carried through them
    t1, k1, t2, k2 = flippable(s)
    assert len(t1) >= 8
    a = s.t[t1, (k1 + 2) % 3]
    b = s.t[t2, (k2 + 2) % 3]
    p, q = s.t[t1, k1], s.t[t1, (k1 + 1) % 3]
    ab = np.hypot(*(pts[a] - pts[b]).T) / 3.0
    s.flipped(t1, k1, t2, k2, ab)
    fresh = WorkMesh(s.p, s.t.copy(), Isotropic())
    # every slot's edge is the one between the slot's vertices, with its Euclidean length / h
    for j in range(3):
        e = s.edges[s.ee[:, j]]
        want = np.sort(np.column_stack([s.t[:, j], s.t[:, (j + 1) % 3]]), axis=1)
        np.testing.assert_array_equal(e, want)
    np.testing.assert_allclose(s.L, np.hypot(*(pts[s.edges[:, 0]] - pts[s.edges[:, 1]]).T) / 3.0, rtol=1e-12)
    # the pairs as a set: each interior edge with its two (triangle, slot)s
    def pair_set(w):
        inner, p1, q1, p2, q2 = w.pairs()
        return {tuple(w.edges[e]): tuple(sorted([(int(x), int(y)), (int(z), int(v))]))
                for e, x, y, z, v in zip(inner, p1, q1, p2, q2)}
    assert pair_set(s) == pair_set(fresh)
    assert {k: v for k, v in edge_sets(s.t).items() if len(v) == 2} == {
        k: sorted(t for t, _ in v) for k, v in pair_set(s).items()}
    # the new diagonals are found, the old ones are gone
    assert (s.find(a, b) >= 0).all() and (s.find(p, q) < 0).all()


def test_star_partners_by_brute_force():
    pts, tri = jittered_mesh(5)
    s = WorkMesh(pts, tri, Isotropic())
    inner = np.flatnonzero(~s.boundary & s.used())
    star = s.star(inner)
    assert star.cnt.sum() == len(star.tri)
    for i in range(len(star.tri)):
        g = np.searchsorted(star.first, i, side="right") - 1
        rows = np.arange(star.first[g], star.first[g] + star.cnt[g])
        j = rows[star.u[rows] == star.w[i]]
        assert len(j) == 1 and star.mate[i] == j[0] and star.v[j[0]] == star.v[i]
        assert set(s.edges[star.vu[i]]) == {star.v[i], star.u[i]}
        assert set(s.edges[star.uw[i]]) == {star.u[i], star.w[i]}


def test_beta_of_and_the_tables_agree_with_numpy():
    rng = np.random.default_rng(1)
    L = rng.uniform(0.2, 2.0, (5000, 3))
    np.testing.assert_array_equal(beta_of(L[:, 0], L[:, 1], L[:, 2]), shape_gauge(L))
    idx, chosen = rng.integers(0, 300, 4000), rng.choice(300, 90, replace=False)
    np.testing.assert_array_equal(member(idx, chosen, 300), np.isin(idx, chosen))
    np.testing.assert_array_equal(distinct(idx, 300), np.unique(idx))
