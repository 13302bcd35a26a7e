"""Coast vertices moved off the isobath within the Hausdorff bound (meshviz.core.meshing.coastshift),
on hand-made coasts in a metric of known size (test_coastslide's): β by hand, the bound by
shapely (distances of the spanned isobath and of the vertex, and the Hausdorff distance of the
curves), and the bound shown to be what holds the vertex back."""

import numpy as np
import shapely
import shapely.ops

from meshviz.core.meshing.coastrepair import _coast_links
from meshviz.core.meshing.coastshift import MIN_GAIN, _on_arc, shift_round
from meshviz.core.meshing.coastslide import arcs, slide_round
from meshviz.core.meshing.workmesh import WorkMesh
from tests.core.meshing.test_coastslide import EDGES, POINTS, STRAIGHT, TAGS, TRIANGLES, fan_beta, isobath
from tests.core.meshing.test_refine import Isotropic

H = 3.0
#: A peninsula 2.3 long on the coast y = 0, its tip c (vertex 2) 0.3 below the two vertices
#: above it: c's triangle (c, 5, 6) is a sliver (β 0.17 by hand). Both chords from c's coast
#: neighbours (±3, 0) to the tip keep the bound 0.25 (1.5 · 2.3 / (9 + 2.3²) = 0.24).
SPIKE = np.array([[-6.0, 0.0], [-3.0, 0.0], [-1.5, 0.0], [0.0, 2.3], [1.5, 0.0], [3.0, 0.0], [6.0, 0.0]])
TIP = POINTS.copy()
TIP[2] = SPIKE[3]


def shift(iso, points, hausdorff=0.25):
    s = WorkMesh(points, TRIANGLES, Isotropic(H))
    nb, movable = _coast_links(EDGES, TAGS, len(points))
    assert np.flatnonzero(movable).tolist() == [2]
    rounds = 0
    while len(shift_round(s, nb, movable, EDGES, iso, hausdorff)) and rounds < 10:
        rounds += 1
    return s, rounds


def chord_ratio_by_shapely(line, a, b, through):
    """The bound's measure of the chord a → b against ``line`` (the isobath), by shapely: the
    largest distance from the chord of the isobath's vertices between a's and b's nearest points
    (the arc through ``through``), and of a and b from the isobath, over the chord's length."""
    da, db = sorted((line.project(shapely.Point(a)), line.project(shapely.Point(b))))
    assert da <= line.project(shapely.Point(through)) <= db
    chord = shapely.LineString([a, b])
    inner = [shapely.Point(q) for q in line.coords if da + 1e-9 < line.project(shapely.Point(q)) < db - 1e-9]
    far = max([chord.distance(q) for q in inner] + [line.distance(shapely.Point(a)), line.distance(shapely.Point(b))])
    return far / chord.length


def test_a_peninsula_tip_too_near_the_coast_above_moves_back_along_it_within_the_bound():
    """c at the peninsula's tip, its worst β 0.17. No place on the isobath mends it (a slide
    reaches 0.29: the tip must stay spanned within the bound). Off the isobath c moves back
    down the peninsula, into its land, until the chord to a neighbour passes the tip at the
    bound: worst β > 0.55. Both new coast edges keep the bound by shapely's measure (the bound is
    worked to: ≥ 0.22), and the Hausdorff distance of the coast t → c → o from the isobath
    between t and o is within 0.25 × the longer edge. Nothing else moves."""
    line = shapely.LineString(SPIKE)
    before = fan_beta(TIP)
    assert before < 0.2
    s, nb_slide = WorkMesh(TIP, TRIANGLES, Isotropic(H)), _coast_links(EDGES, TAGS, len(TIP))
    slide_round(s, *nb_slide, EDGES, isobath(SPIKE), 0.25, 0.5, 1e-3)
    assert fan_beta(s.p) < 0.3  # the slide cannot mend it
    s, rounds = shift(isobath(SPIKE), TIP)
    c = s.p[2]
    assert rounds >= 1
    assert fan_beta(s.p) > max(0.55, before + MIN_GAIN)
    assert line.distance(shapely.Point(c)) > 0.1  # off the isobath, inside the peninsula
    assert shapely.Polygon(SPIKE[[2, 3, 4]]).contains(shapely.Point(c))
    ratios = [chord_ratio_by_shapely(line, TIP[1], c, c), chord_ratio_by_shapely(line, c, TIP[3], c)]
    assert 0.22 <= max(ratios) <= 0.25 + 1e-9
    coast = shapely.LineString([TIP[1], c, TIP[3]])
    arc = shapely.ops.substring(line, line.project(shapely.Point(TIP[1])), line.project(shapely.Point(TIP[3])))
    longer = max(np.hypot(*(c - TIP[1])), np.hypot(*(c - TIP[3])))
    assert shapely.hausdorff_distance(coast, arc, densify=0.01) <= 0.25 * longer
    keep = np.arange(len(TIP)) != 2
    np.testing.assert_array_equal(s.p[keep], TIP[keep])
    np.testing.assert_array_equal(s.t, TRIANGLES)


def test_the_bound_is_what_holds_the_vertex_back():
    """With the bound lifted the same vertex goes near the foot of the peninsula (|c| < 0.6),
    its worst β ≥ 0.9: the bound, not the search, stopped it at 0.58."""
    held, _ = shift(isobath(SPIKE), TIP)
    free, rounds = shift(isobath(SPIKE), TIP, hausdorff=1e9)
    assert rounds >= 1
    assert fan_beta(free.p) >= 0.9 > fan_beta(held.p) + 0.2
    assert np.hypot(*free.p[2]) < 0.6


def test_a_vertex_whose_triangles_are_not_slivers_stays_on_the_isobath():
    """c at (0, 0) on a straight coast, its triangles equilateral (β 1): nothing is moved."""
    pts = POINTS.copy()
    pts[2] = [0.0, 0.0]
    s, rounds = shift(isobath(STRAIGHT), pts)
    assert rounds == 0
    np.testing.assert_array_equal(s.p, pts)


def test_a_shift_must_gain_more_than_min_gain(monkeypatch):
    """The peninsula's shift gains 0.40 (0.17 → 0.58): with MIN_GAIN at 0.35 it is made, at 0.45
    it is not, and c stays at the tip."""
    import meshviz.core.meshing.coastshift as shift_module

    gained = fan_beta(shift(isobath(SPIKE), TIP)[0].p) - fan_beta(TIP)
    assert 0.35 < gained < 0.45
    monkeypatch.setattr(shift_module, "MIN_GAIN", 0.35)
    assert shift(isobath(SPIKE), TIP)[1] >= 1
    monkeypatch.setattr(shift_module, "MIN_GAIN", 0.45)
    s, rounds = shift(isobath(SPIKE), TIP)
    assert rounds == 0
    np.testing.assert_array_equal(s.p, TIP)


def test_a_place_nearest_to_another_part_of_the_ring_is_not_on_the_arc():
    """_on_arc: on the peninsula ring, a place just off the arc from t to o through the tip
    is on it; a place nearest the coast beyond o (x = 4.5) or beyond t is not."""
    iso = isobath(SPIKE)
    P = TIP
    ok, ring, start, span = arcs(iso, P, np.array([1]), np.array([2]), np.array([3]))
    assert ok.all()
    places = np.array([[-0.2, 1.5], [1.0, 0.1], [4.5, 0.1], [-4.5, 0.1], [2.9, 0.05]])
    got = _on_arc(iso, places, np.repeat(ring, 5), np.repeat(start, 5), np.repeat(span, 5))
    assert got.tolist() == [True, True, False, False, True]


def test_a_shift_refused_by_the_guard_or_off_the_arc_is_not_made(monkeypatch):
    """The peninsula's shift, with the anisotropy guard (guards.star_keeps_anisotropy, tested in
    test_coastslide and test_optimise; called by coastslide.best_places, which the slides and
    the shifts share) or the arc test refusing every place: c stays at the tip. What is checked
    is that their verdicts are applied, not the verdicts themselves."""
    import meshviz.core.meshing.coastshift as shift_module
    import meshviz.core.meshing.coastslide as slide_module

    for module, name, refuse in (
            (slide_module, "star_keeps_anisotropy", lambda places, *a: np.zeros(len(places), bool)),
            (shift_module, "_on_arc", lambda iso, xy, *a: np.zeros(len(xy), bool))):
        with monkeypatch.context() as m:
            m.setattr(module, name, refuse)
            s, rounds = shift(isobath(SPIKE), TIP)
            assert rounds == 0, name
            np.testing.assert_array_equal(s.p, TIP)
