"""Coast vertices slid along the isobath (meshviz.core.meshing.coastslide), on hand-made coasts in
a metric of known size: the place against a closed form, the coast against shapely, the
Hausdorff bound both ways."""

from types import SimpleNamespace

import numpy as np
import shapely

from meshviz.core.mesh import COAST, OPEN
from meshviz.core.meshing.coastrepair import _coast_links
from meshviz.core.meshing.coastslide import slide_round
from meshviz.core.meshing.isobath import Isobath
from meshviz.core.meshing.workmesh import WorkMesh
from tests.core.meshing.test_refine import Isotropic, beta_by_hand

H = 3.0
#: The sea above a coast along y = 0 (h = 3). The coast vertex c (2) lies 0.3 from its
#: neighbour t (1), so its triangle t–c–a is a sliver; t and o (3) are on open edges too, so
#: only c may move. With c at (0, 0) its three triangles are equilateral of side 3: β = 1.
POINTS = np.array([[-6.0, 0.0], [-3.0, 0.0], [-2.7, 0.0], [3.0, 0.0], [6.0, 0.0],
                   [1.5, 2.6], [-1.5, 2.6], [-4.5, 2.6], [4.5, 2.6]])
TRIANGLES = np.array([[0, 1, 7], [1, 6, 7], [1, 2, 6], [2, 5, 6], [2, 3, 5], [3, 8, 5], [3, 4, 8]])
FAN = [2, 3, 4]  # the triangles of c
EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 4], [4, 8], [8, 5], [5, 6], [6, 7], [7, 0]])
TAGS = np.array([OPEN, COAST, COAST, OPEN, OPEN, OPEN, OPEN, OPEN, OPEN], np.int8)

STRAIGHT = np.column_stack([np.linspace(-6, 6, 13), np.zeros(13)])
#: A notch 0.8 deep at t, c at its tip: a chord from t that spans the tip keeps the bound 0.25
#: only if it is 3.2 or longer, so c may go no nearer (0, 0) than (0.2, 0).
NOTCH = np.array([[-6.0, 0.0], [-3.0, 0.0], [-2.95, -0.8], [-2.9, 0.0], [6.0, 0.0]])


def isobath(bottom):
    """An Isobath of one ring: the polyline ``bottom`` (k, 2) from x = −6 to 6, closed over the sea."""
    ring = np.vstack([bottom, [[6.0, 8.0], [-6.0, 8.0]]])
    return Isobath(SimpleNamespace(rings=[SimpleNamespace(xy=ring)]))


def slide(iso, points=POINTS, hausdorff=0.25):
    s = WorkMesh(points, TRIANGLES, Isotropic(H))
    nb, movable = _coast_links(EDGES, TAGS, len(points))
    assert np.flatnonzero(movable).tolist() == [2]
    rounds = 0
    while len(slide_round(s, nb, movable, EDGES, iso, hausdorff, 0.5, 1e-3)) and rounds < 10:
        rounds += 1
    return s, rounds


def fan_beta(points):
    return beta_by_hand(points, TRIANGLES[FAN], H).min()


def deviation_by_shapely(line, a, b):
    """The largest distance of the isobath's vertices strictly between a and b (points on
    ``line``) from the chord a → b, over its length (the Hausdorff bound's measure)."""
    da, db = sorted((line.project(shapely.Point(a)), line.project(shapely.Point(b))))
    chord = shapely.LineString([a, b])
    inner = [shapely.Point(q) for q in line.coords if da + 1e-9 < line.project(shapely.Point(q)) < db - 1e-9]
    return max((chord.distance(q) for q in inner), default=0.0) / chord.length


def test_a_coast_vertex_next_to_another_slides_to_where_its_triangles_are_equilateral():
    """On a straight coast every place between t and o keeps the bound: c slides from the
    sliver (β 0.1 by hand) to within 0.05 of (0, 0), its triangles' worst β ≥ 0.99 (1 there);
    c stays on the coast line; nothing else moves and the triangles stay."""
    assert fan_beta(POINTS) < 0.15
    s, rounds = slide(isobath(STRAIGHT))
    assert rounds >= 1
    assert fan_beta(s.p) >= 0.99
    assert np.hypot(*s.p[2]) < 0.05
    assert shapely.LineString(STRAIGHT).distance(shapely.Point(s.p[2])) < 1e-9
    keep = np.arange(len(POINTS)) != 2
    np.testing.assert_array_equal(s.p[keep], POINTS[keep])
    np.testing.assert_array_equal(s.t, TRIANGLES)
    np.testing.assert_allclose(s.beta(), beta_by_hand(s.p, s.t, H), atol=1e-9)


def test_a_slide_keeps_the_bound_and_the_bound_is_what_holds_it_back():
    """c at the tip of a notch 0.8 deep of the isobath. With the bound 0.25 it slides out of
    the notch to the nearest place to (0, 0) that keeps it, (0.2, 0) by hand (0.8 / (0.2 + 3) =
    0.25), within one step of the search's second level (0.05); both new coast edges keep the
    bound by shapely's measure and c is on the isobath. With the bound lifted it reaches (0, 0)
    (worst β ≥ 0.99): the bound, not the search, held it back."""
    pts = POINTS.copy()
    pts[2] = NOTCH[2]
    line = shapely.LineString(NOTCH)
    before = fan_beta(pts)
    s, rounds = slide(isobath(NOTCH), pts)
    c = s.p[2]
    assert rounds >= 1
    assert 0.2 - 1e-9 <= c[0] <= 0.25 and abs(c[1]) < 1e-9
    assert max(deviation_by_shapely(line, pts[1], c), deviation_by_shapely(line, c, pts[3])) <= 0.25 + 1e-9
    assert line.distance(shapely.Point(c)) < 1e-9
    assert before + 0.3 < fan_beta(s.p) < 0.97
    free, rounds = slide(isobath(NOTCH), pts, hausdorff=1e9)
    assert rounds >= 1 and fan_beta(free.p) >= 0.99
    assert line.distance(shapely.Point(free.p[2])) < 1e-9


def test_a_coast_vertex_with_well_shaped_triangles_is_left_where_it_is():
    """c already at (0, 0), its triangles equilateral: nothing to gain, nothing moves."""
    pts = POINTS.copy()
    pts[2] = [0.0, 0.0]
    s, rounds = slide(isobath(STRAIGHT), pts)
    assert rounds == 0
    np.testing.assert_array_equal(s.p, pts)


def thinness_by_hand(points, triangles):
    """h⊥ of each triangle's implied metric (the tensor in which its three edges have unit
    length), by solving for the tensor: the smaller of its two sizes, (m,)."""
    out = []
    for tri in triangles:
        p = points[tri]
        e = np.array([p[1] - p[0], p[2] - p[1], p[0] - p[2]])
        rows = np.column_stack([e[:, 0] ** 2, 2 * e[:, 0] * e[:, 1], e[:, 1] ** 2])
        m11, m12, m22 = np.linalg.solve(rows, np.ones(3))
        out.append(1 / np.sqrt(np.linalg.eigvalsh([[m11, m12], [m12, m22]]).max()))
    return np.array(out)


def test_a_slide_that_would_make_a_triangle_thinner_than_the_metric_asks_is_refused():
    """A notch 0.9 deep: the bound leaves c the places from (0.6, 0) on, and there its third
    triangle is thinner (h⊥ 2.36 by hand at 0.6, less further on) than the guard's 0.8 × 3, and
    than it was (2.97). c stays, although its worst β would rise from 0.18 to 0.88."""
    notch = NOTCH.copy()
    notch[2] = [-2.95, -0.9]
    pts = POINTS.copy()
    pts[2] = notch[2]
    near = pts.copy()
    near[2] = [0.6, 0.0]
    assert thinness_by_hand(near, TRIANGLES[FAN]).min() < 0.8 * H
    assert fan_beta(near) > fan_beta(pts) + 0.5
    s, rounds = slide(isobath(notch), pts)
    assert rounds == 0
    np.testing.assert_array_equal(s.p, pts)
