"""The isobath's rings (meshviz.core.meshing.isobath) against shapely: the nearest point of the
coast, the source vertices a chord spans (the shorter way round the ring), and a chord's
deviation against tests/independent.py's measure."""

from __future__ import annotations

import numpy as np
import shapely

from meshviz.core.mesh import COAST
from meshviz.core.meshing.isobath import Isobath, deviation, violations
from tests.core.meshing._wavy_sea import domain, mesh
from tests.independent import coast_deviation


def test_the_nearest_isobath_point_is_shapelys():
    iso = Isobath(domain())
    ring = shapely.LinearRing(iso.rings[0])
    rng = np.random.default_rng(3)
    xy = np.column_stack([rng.uniform(490e3, 610e3, 300), rng.uniform(5990e3, 6120e3, 300)])
    q, r, u, d = iso.nearest(xy)
    want = shapely.get_coordinates(shapely.shortest_line(ring, shapely.points(xy)))[0::2]
    np.testing.assert_allclose(d, shapely.distance(ring, shapely.points(xy)), rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(q, want, atol=1e-5)
    assert (r == 0).all()
    # the parameter is the float vertex index: at it, the ring's own point
    k = np.floor(u).astype(int)
    t = u - k
    rr = iso.rings[0]
    np.testing.assert_allclose(rr[k] + t[:, None] * (rr[k + 1] - rr[k]), q, atol=1e-6)


def test_spans_go_the_shorter_way_round():
    iso = Isobath(domain())
    n = len(iso.rings[0]) - 1
    chord, idx, _ = iso.spans(np.array([0, 0]), np.array([1.0, n - 2.0]), np.array([n - 2.0, 1.0]))
    # from vertex 1 to vertex n − 2 either way: the short way is through the start (n − 1, 0)
    assert set(idx[chord == 0].tolist()) == {n - 1, 0} and set(idx[chord == 1].tolist()) == {n - 1, 0}
    chord, idx, _ = iso.spans(np.array([0]), np.array([3.5]), np.array([7.0]))
    assert idx.tolist() == [4, 5, 6]


def test_deviation_of_the_first_discretisation_is_the_independent_one():
    dom, pts, tri, edges, tags = mesh()
    iso = Isobath(dom)
    d = deviation(pts, edges, tags, iso)
    dev, off = coast_deviation(pts, edges, tags, [r.xy for r in dom.rings])
    assert off == 0 and d["off_isobath"] == 0
    assert d["max_deviation"] == np.float64(dev.max()) or abs(d["max_deviation"] - dev.max()) < 1e-9
    assert d["max_deviation"] <= 0.25 * (1 + 1e-9)
    assert len(violations(pts, edges, tags, iso, 0.25)) == 0
    # a coarser bound makes some of the same chords violations, as many as the independent count
    strict = 0.5 * d["max_deviation"]
    assert len(violations(pts, edges, tags, iso, strict)) == int((dev > strict * (1 + 1e-9)).sum())
    assert (tags == COAST).sum() > 20
