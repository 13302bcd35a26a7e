"""Searched vertex moves for the worst elements (meshviz.core.meshing.search), on hand-made stars
in a metric of known size, against a brute-force search written apart from the code."""

import numpy as np

from meshviz.core.meshing import guards
from meshviz.core.meshing.search import TAIL, search_round
from meshviz.core.meshing.workmesh import WorkMesh
from tests.core.meshing.test_refine import Isotropic, beta_by_hand, fan

#: An irregular ring of six vertices (radii 3.0–3.9, h = 3): no position of the centre vertex
#: makes every triangle equilateral, so the best is found only by searching.
ANGLES = np.radians([0, 55, 118, 178, 242, 300])
RADII = np.array([3.9, 3.0, 3.6, 3.1, 3.8, 3.2])
RING = np.column_stack([RADII * np.cos(ANGLES), RADII * np.sin(ANGLES)])


def star_at(v):
    return np.vstack([v, RING])


def brute_force_best(n=241):
    """The best worst-β of the fan over an n × n grid of the ring's box (β by hand, eq. 8 on
    Euclidean lengths / 3), only positions that keep every triangle positive."""
    lo, hi = RING.min(axis=0), RING.max(axis=0)
    xs, ys = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))
    tri = fan(star_at([0.0, 0.0]))
    best, where = -1.0, None
    for x, y in zip(xs.ravel(), ys.ravel()):
        p = star_at([x, y])
        a = p[tri]
        cross = ((a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
                 - (a[:, 1, 1] - a[:, 0, 1]) * (a[:, 2, 0] - a[:, 0, 0]))
        if (cross <= 0).any():
            continue
        b = beta_by_hand(p, tri).min()
        if b > best:
            best, where = b, (x, y)
    return best, np.array(where)


def test_the_search_finds_the_best_position_of_a_brute_force_search():
    """The centre vertex starts 0.3 from the ring (worst β 0.02). Searched rounds until none
    moves it end within 0.01 of the best worst-β of a 241 × 241 brute-force grid, and within
    0.1 of its position; the ring stays."""
    start = 0.92 * RING[0] + [0.0, 0.3]
    pts, tri = star_at(start), fan(star_at(start))
    s = WorkMesh(pts, tri, Isotropic())
    before = beta_by_hand(pts, tri).min()
    assert before < 0.1
    rounds = 0
    while search_round(s, 1e-3) and rounds < 20:
        rounds += 1
    assert rounds >= 1
    best, where = brute_force_best()
    got = beta_by_hand(s.p, s.t).min()
    assert best - 0.01 <= got <= best + 0.002  # a grid of 241² cannot be beaten by much
    assert np.hypot(*(s.p[0] - where)) < 0.1
    np.testing.assert_array_equal(s.p[1:], RING)
    np.testing.assert_allclose(s.beta(), beta_by_hand(s.p, s.t), atol=1e-9)


def test_good_stars_and_boundary_vertices_stay():
    """Only interior vertices of elements with β < TAIL are searched: a regular hexagon's centre
    (β = 1) stays, and a flat triangle whose three vertices are all on the boundary stays too."""
    ring = 3.0 * np.column_stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3)])
    pts = np.vstack([[0.0, 0.0], ring])
    s = WorkMesh(pts, fan(pts), Isotropic())
    assert search_round(s, 1e-3) == 0
    flat = np.array([[0.0, 0.0], [6.0, 0.0], [3.0, 0.2]])
    s = WorkMesh(flat, np.array([[0, 1, 2]]), Isotropic())
    assert beta_by_hand(flat, np.array([[0, 1, 2]]))[0] < TAIL
    assert search_round(s, 1e-3) == 0
    np.testing.assert_array_equal(s.p, flat)


def test_a_position_the_guard_refuses_is_not_taken(monkeypatch):
    """With the anisotropy guard refusing every new triangle, the poor star of the first test
    is left as it is: β is never bought past the guard."""
    # the guard of a star's trial places (guards.star_keeps_anisotropy) asks this for each triangle
    monkeypatch.setattr(guards, "keeps_anisotropy", lambda new, old, metric, at: np.zeros(len(new[0]), bool))
    start = 0.92 * RING[0] + [0.0, 0.3]
    pts = star_at(start)
    s = WorkMesh(pts, fan(pts), Isotropic())
    assert search_round(s, 1e-3) == 0
    np.testing.assert_array_equal(s.p, pts)


def test_a_move_must_gain_more_than_asked():
    """From worst β 0.02 the best position reaches 0.88 (the brute-force search): a move is
    made for a gain of 0.001, and not when a gain of 0.88 is asked."""
    start = 0.92 * RING[0] + [0.0, 0.3]
    best, _ = brute_force_best(61)
    assert 0.5 < best < 0.9
    for gain, moved in ((1e-3, 1), (best, 0)):
        pts = star_at(start)
        assert search_round(WorkMesh(pts, fan(pts), Isotropic()), gain) == moved
