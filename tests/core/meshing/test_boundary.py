"""The coastline's discretisation (boundary.py) and the sea's opening (Domain.opened)."""


import numpy as np
import pytest
import shapely

from meshviz.core.geo.projection import Projector, utm_crs
from meshviz.core.geo.sea import Domain, Ring
from meshviz.core.mesh import COAST, OPEN
from meshviz.core.meshing.boundary import SHORT, _deviation, _merged, discretise
from meshviz.core.metric.paper import segment_lengths
from meshviz.core.params import COARSE
from tests.core.meshing._wavy_sea import Uniform
from tests.independent import coast_deviation


def _square_domain(side=100_000.0, spike=None):
    """A square sea (projected metres) with, optionally, a thin spike of width ``spike``."""
    x0, y0 = 500_000.0, 6_000_000.0
    pts = [(x0, y0), (x0 + side, y0), (x0 + side, y0 + side)]
    if spike:
        mid = x0 + side / 2
        pts += [(mid + spike / 2, y0 + side), (mid + spike / 2, y0 + 1.5 * side),
                (mid - spike / 2, y0 + 1.5 * side), (mid - spike / 2, y0 + side)]
    pts += [(x0, y0 + side)]
    xy = np.asarray(pts)
    proj = Projector(utm_crs(-3.0, 55.0))
    lon, lat = proj.inverse(xy[:, 0], xy[:, 1])
    tags = np.full(len(xy), COAST, np.int8)
    tags[0] = OPEN  # the south side is open sea
    ring = Ring(np.column_stack([lon, lat]), xy, tags, 1.0)
    return Domain(ring, (), proj)


def test_a_straight_coast_is_cut_into_unit_edges():
    dom = _square_domain()
    bnd = discretise(dom, Uniform(10_000.0), 0.25)
    L = segment_lengths(bnd.points[bnd.edges[:, 0]], bnd.points[bnd.edges[:, 1]], Uniform(10_000.0))
    assert L == pytest.approx(np.ones(40), rel=1e-9)  # 4 sides of 100 km at h = 10 km
    assert bnd.max_deviation == pytest.approx(0.0, abs=1e-12)
    assert (bnd.tags == OPEN).sum() == 10 and (bnd.tags == COAST).sum() == 30
    assert bnd.polygon().area == pytest.approx(1e10)


def test_a_run_gets_the_nearest_whole_number_of_edges():
    """h = 9.4 km: the open south side (100 km, 10.64 h) gets 11 equal edges, not 10; the
    coast's three sides (300 km, 31.9 h) 32, and the two corners their chords cut are put back
    (the Hausdorff bound), 34; by hand."""
    dom = _square_domain()
    metric = Uniform(9_400.0)
    bnd = discretise(dom, metric, 0.25)
    assert (bnd.tags == OPEN).sum() == 11 and (bnd.tags == COAST).sum() == 34
    L = segment_lengths(bnd.points[bnd.edges[:, 0]], bnd.points[bnd.edges[:, 1]], metric)
    np.testing.assert_allclose(L[bnd.tags == OPEN], 100 / 9.4 / 11)


def test_a_small_thin_island_is_still_a_polygon():
    """An island 10 km × 100 m, its perimeter 0.67 h: one run, given at least 3 edges, so its
    ring keeps an area; two chords along its long sides would be within the Hausdorff bound
    (100 m off a 10 km chord) but enclose nothing."""
    base = _square_domain()
    proj = base.projector
    x0, y0 = 540_000.0, 6_040_000.0
    xy = np.array([(x0, y0), (x0, y0 + 100.0), (x0 + 10_000.0, y0 + 100.0), (x0 + 10_000.0, y0)])  # clockwise
    lon, lat = proj.inverse(xy[:, 0], xy[:, 1])
    island = Ring(np.column_stack([lon, lat]), xy, np.full(4, COAST, np.int8), 1e6)
    dom = Domain(base.exterior, (island,), proj)
    bnd = discretise(dom, Uniform(30_000.0), 0.25)
    a, b = bnd.ring_offsets[1], bnd.ring_offsets[2]
    assert b - a >= 3
    ring = shapely.Polygon(bnd.points[bnd.edges[a:b, 0]])
    assert ring.is_valid and ring.area > 0.3 * 1e6
    assert bnd.polygon().is_valid


def test_merging_drops_a_stub_only_within_the_bound():
    poly = np.array([[0.0, 0.0], [1000.0, 0.0], [1100.0, 0.0], [3000.0, 0.0], [3100.0, 300.0]])
    metric = Uniform(1000.0)
    u = np.array([0.0, 1.0, 2.0, 3.0, 4.0])  # edges of 1, 0.1, 1.9, 0.32 in the metric
    out = _merged(poly, u, metric, 0.25)
    lengths = segment_lengths(poly[out[:-1].astype(int)], poly[out[1:].astype(int)], metric)
    assert 2.0 in out.tolist() or 1.0 in out.tolist()  # one of the stub's points stays
    assert len(out) < len(u)
    assert (lengths[:-1] >= SHORT).all()  # the 0.1 stub is gone; collinear, so within the bound
    assert _deviation(poly, out)[0].max() <= 0.25
    # the corner at (3000, 0) may not be cut: 300 m off a 3.1 km chord is within 0.25 of it,
    # but the merged edge would be longer than 1.3 in the metric
    assert 3.0 in out.tolist()


def test_merging_never_makes_an_edge_longer_than_long():
    """A straight run of edges 1, 0.1 and 0.45 (h = 1 km): the 0.1 stub is merged (a chord of
    1.1), but merging the 0.45 one too would make a chord of 1.55 > LONG = 1.3 in the metric,
    so it stays, though the line is straight (always within the Hausdorff bound)."""
    from meshviz.core.meshing.boundary import LONG

    poly = np.array([[0.0, 0.0], [1000.0, 0.0], [1100.0, 0.0], [1550.0, 0.0]])
    metric = Uniform(1000.0)
    out = _merged(poly, np.array([0.0, 1.0, 2.0, 3.0]), metric, 0.25)
    lengths = np.diff(np.interp(out, np.arange(4), poly[:, 0])) / 1000.0
    assert LONG == 1.3 and out[0] == 0.0 and out[-1] == 3.0
    assert lengths.max() <= LONG and lengths == pytest.approx([1.1, 0.45])


def test_opening_removes_a_spike_and_keeps_the_rest_exactly():
    dom = _square_domain(spike=2_000.0)
    opened = dom.opened(1_500.0)  # removes features narrower than 3 km
    assert opened.polygon.area == pytest.approx(1e10, rel=1e-9)  # the 100 km square, exactly
    assert shapely.equals_exact(shapely.normalize(opened.polygon),
                                shapely.normalize(_square_domain().polygon), tolerance=1e-6)
    assert (opened.exterior.tags == OPEN).sum() >= 1  # the open side stays open
    assert dom.opened(0.0) is dom


def test_asset_coast_has_few_short_edges_and_keeps_the_bound(coarse_prepared):
    prep = coarse_prepared
    metric = prep.metric(COARSE.metric)
    bnd = discretise(prep.domain(COARSE.metric), metric, 0.25)
    L = segment_lengths(bnd.points[bnd.edges[:, 0]], bnd.points[bnd.edges[:, 1]], metric)
    assert bnd.max_deviation <= 0.25
    # measured apart (shapely): every edge within the bound, and that is the figure reported
    dev, off = coast_deviation(bnd.points, bnd.edges, bnd.tags, [r.xy for r in prep.domain(COARSE.metric).rings])
    assert off == 0 and dev.max() <= 0.25 * (1 + 1e-9)
    assert bnd.max_deviation == pytest.approx(dev.max(), rel=1e-6)
    # measured: 286 of 3 541 below 0.5 (343 before merging), 35 below 0.3 (63); the rest are
    # forced by the Hausdorff bound on the 5′ contour's zig-zags
    assert (L < 0.5).sum() < 300 and (L < 0.3).sum() < 40
