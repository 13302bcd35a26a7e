"""The moving coast put back on the isobath (meshviz.core.meshing.coastfit), on the wavy sea:
coast vertices moved off the coast come back onto it (shapely's distance), the open boundary's
ends stay, no element inverts; chords straying beyond the bound are split until the
independent deviation (tests/independent.py) is within it."""

from __future__ import annotations

import numpy as np
import shapely

from meshviz.core.mesh import COAST, signed_areas
from meshviz.core.meshing.coastfit import close_coast, snap_coast
from meshviz.core.meshing.isobath import Isobath
from tests.core.meshing._wavy_sea import mesh
from tests.independent import coast_deviation


def test_coast_vertices_moved_off_come_back_onto_the_isobath():
    dom, pts, tri, edges, tags = mesh()
    coast = np.unique(edges[tags == COAST].ravel())
    fixed = np.unique(edges[tags != COAST].ravel())
    movable = np.setdiff1d(coast, fixed)
    moved = pts.copy()
    rng = np.random.default_rng(0)
    moved[movable] += rng.uniform(-300.0, 300.0, (len(movable), 2))  # a pass moved the coast
    out, info = snap_coast(moved, tri, edges, tags, Isobath(dom))
    ring = shapely.LinearRing(dom.exterior.xy)
    d = shapely.distance(ring, shapely.points(out[movable]))
    assert info["moved"] == len(movable) and info["kept"] == 0 and d.max() < 1e-6
    assert 0 < info["max_offset"] <= 300.0 * np.sqrt(2)
    np.testing.assert_array_equal(out[fixed], moved[fixed])  # the open boundary's ends stay
    interior = np.setdiff1d(np.arange(len(pts)), coast)
    np.testing.assert_array_equal(out[interior], moved[interior])
    assert (signed_areas(*(out[tri[:, k]] for k in range(3))) > 0).all()


def test_chords_beyond_the_bound_are_split_until_within_it():
    dom, pts, tri, edges, tags = mesh(h=25_000.0)  # a coarse coast: chords over whole waves
    bound = 0.1
    before, _ = coast_deviation(pts, edges, tags, [r.xy for r in dom.rings])
    assert before.max() > bound
    p, t, e, g, info = close_coast(pts, tri, edges, tags, Isobath(dom), bound)
    after, off = coast_deviation(p, e, g, [r.xy for r in dom.rings])
    assert off == 0 and after.max() <= bound * (1 + 1e-9)
    assert info["split"] > 0 and info["split"] == len(p) - len(pts) and info["vertices"] == len(p)
    assert info["max_deviation"] <= bound * (1 + 1e-9) and info["refused"] == 0
    assert (signed_areas(*(p[t[:, k]] for k in range(3))) > 0).all()
    # the sea is still the sea: the triangles cover the boundary polygon they bound
    area = signed_areas(*(p[t[:, k]] for k in range(3))).sum()
    assert abs(area - shapely.union_all(shapely.polygons(p[t])).area) < 1e-6 * area
