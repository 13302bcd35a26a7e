"""The view-first remesh (meshviz.core.remesh.iter_view_first, meshviz.core.meshing.patch): the sea in
view meshed to new values against the frozen rim of the mesh shown.

Checked against an independent cold run of the same values (iter_run from scratch: nothing of
the view's code), inside the view: the element count, the gauges (eqs 8 and 10 against the
paper's metric) and the realised anisotropy (an SVD of each element laid out by geodesics,
tests.independent.true_element_sizes); the rim against the mesh it came from (its nodes are the
old mesh's, bit for bit to round-off, by a second method: the merged whole mesh validates).
"""

import dataclasses

import numpy as np
import pytest
import shapely

from meshviz.bookmarks import BOOKMARKS
from meshviz.core.errors import MeshingError
from meshviz.core.geo.projection import lonlat_box_to_xy
from meshviz.core.mesh import INTERFACE
from meshviz.core.meshing.mesher import finished_mesh
from meshviz.core.meshing.patch import merged
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run
from meshviz.core.progress import drain
from meshviz.core.remesh import VIEW_SHARE, iter_view_first, view_patch

pytestmark = pytest.mark.slow

NEW = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, s=0.24))


@pytest.fixture(scope="module")
def base(coarse_prepared):
    return drain(iter_run(coarse_prepared, COARSE))


@pytest.fixture(scope="module")
def cold(coarse_prepared):
    """The independent reference: the new values meshed from scratch over the whole sea."""
    return drain(iter_run(coarse_prepared, NEW))


def _box(prepared, name):
    return lonlat_box_to_xy(prepared.projector, BOOKMARKS[name])


def _in(mesh, box):
    x0, x1, y0, y1 = box
    c = mesh.points[mesh.triangles].mean(axis=1)
    return (c[:, 0] >= x0) & (c[:, 0] <= x1) & (c[:, 1] >= y0) & (c[:, 1] <= y1)


def _gamma_in(mesh, q, sel):
    """Mean γ (eq. 10) over the edges whose two ends are vertices of the selected elements."""
    on = np.zeros(mesh.n_vertices, bool)
    on[mesh.triangles[sel].ravel()] = True
    e = q.edges
    return float(q.gamma[on[e[:, 0]] & on[e[:, 1]]].mean())


@pytest.mark.parametrize("camera", ["irish-sea", "north-channel"])
def test_the_view_is_the_mesh_a_cold_run_makes_there(coarse_prepared, base, cold, camera):
    """Views whose cold-vs-cold spread (last-bit changes of the metric) is small: counts within
    5 %, β and γ within 0.01 of an independent cold run inside the view."""
    from tests.independent import true_element_sizes

    box = _box(coarse_prepared, camera)
    view = drain(iter_view_first(base, NEW, box))
    assert view.params == NEW
    a, b = _in(view.mesh, box), _in(cold.mesh, box)
    assert abs(a.sum() / b.sum() - 1) <= 0.05
    assert abs(view.quality.beta[a].mean() - cold.quality.beta[b].mean()) <= 0.01
    assert abs(_gamma_in(view.mesh, view.quality, a) - _gamma_in(cold.mesh, cold.quality, b)) <= 0.01
    # realised anisotropy, two-sided, by an independent layout of the elements
    hv = true_element_sizes(view.mesh.lonlat, view.mesh.triangles[a])
    hc = true_element_sizes(cold.mesh.lonlat, cold.mesh.triangles[b])
    rv, rc = np.percentile(hv[0] / hv[1], 99), np.percentile(hc[0] / hc[1], 99)
    assert 0.8 * rc <= rv <= 1.25 * rc
    assert 0.5 * np.percentile(hc[1], 5) <= np.percentile(hv[1], 5) <= 2.0 * np.percentile(hc[1], 5)


def test_the_patch_fits_back_by_its_frozen_rim(coarse_prepared, base):
    box = _box(coarse_prepared, "hebridean-slope")
    view = drain(iter_view_first(base, NEW, box))
    for stage in ("tail_collapses", "search"):  # a preview: no tail collapses, no searched moves
        assert view.meshed.optimised["cpu_seconds"][stage] == 0.0
    m = view.mesh
    m.validate(patch=True)  # conforming, positive, its boundary exactly its tagged edges
    rim = m.boundary_edges[m.boundary_tags == INTERFACE]
    assert len(rim) > 10
    # every rim node is a node of the old mesh, at its coordinates (to MMG2D's round-off)
    from scipy.spatial import cKDTree

    d, _ = cKDTree(base.mesh.points).query(m.points[np.unique(rim)])
    assert d.max() < 1e-3  # metres
    # put back, the whole sea is one valid mesh again, covering the same area
    from meshviz.core.mesh import MeshArrays
    from meshviz.core.meshing.patch import Patch

    patch = Patch(MeshArrays(m.points, m.triangles, m.boundary_edges, m.boundary_tags), view.replaced,
                  _rim_ids(base.mesh, m), view.meshed.passes)
    whole = finished_mesh(view.domain, merged(base.mesh, patch))
    sea = shapely.union_all(shapely.polygons(base.mesh.points[base.mesh.triangles]))
    assert whole.areas().sum() == pytest.approx(sea.area, rel=2e-3)  # the coast moved within the bound
    # the view itself lies inside the patch, with its margin
    x0, x1, y0, y1 = box
    assert m.points[:, 0].min() < x0 and m.points[:, 0].max() > x1
    assert m.points[:, 1].min() < y0 and m.points[:, 1].max() > y1


def _rim_ids(old, patch_mesh):
    """The old mesh's ids of the patch's rim nodes, by nearest coordinates (a second method)."""
    from scipy.spatial import cKDTree

    rim = np.unique(patch_mesh.boundary_edges[patch_mesh.boundary_tags == INTERFACE])
    return cKDTree(old.points).query(patch_mesh.points[rim])[1]


def test_a_view_of_most_of_the_sea_does_not_go_first(coarse_prepared, base):
    g = coarse_prepared.grid
    whole = (float(g.x.min()), float(g.x.max()), float(g.y.min()), float(g.y.max()))
    assert view_patch(base, whole) is None
    with pytest.raises(MeshingError):
        drain(iter_view_first(base, NEW, whole))
    small = _box(coarse_prepared, "hebridean-slope")
    share = view_patch(base, small).mean()
    assert 0 < share < VIEW_SHARE


def test_other_domain_parameters_do_not_go_first(coarse_prepared, base):
    other = dataclasses.replace(NEW, domain=dataclasses.replace(NEW.domain, island_area_factor=4.0))
    with pytest.raises(MeshingError, match="domain"):
        drain(iter_view_first(base, other, _box(coarse_prepared, "irish-sea")))


#: The north channel as an explorer at 1600 × 1000 frames it (a narrower map than the camera's box):
#: an island that stays at h_min 7.2 km (its ring simplified another way) reaches this patch in the
#: old sea only, which must not make the view fall back to the whole sea.
NORTH_CHANNEL_IN_A_WINDOW = (234389.4, 424083.9, 6000140.4, 6219721.7)


@pytest.mark.parametrize("where, h_min", [("hebrides", 5000.0), ("hebrides", 9000.0),
                                          (NORTH_CHANNEL_IN_A_WINDOW, 7200.0)])
def test_islands_that_come_or_go_with_h_min_are_those_of_a_cold_run(coarse_prepared, base, where, h_min):
    """h_min decides which islands the sea keeps (island_area_factor · h_min²): the view must
    hold the same islands as a cold run of the new values there — the old sea's holes filled,
    the new sea's islands cut in — counted by shapely on each mesh's own boundary loops."""
    from meshviz.core.meshing.loops import boundary_loops

    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=h_min))
    cold = drain(iter_run(coarse_prepared, params))
    box = _box(coarse_prepared, where) if isinstance(where, str) else where
    view = drain(iter_view_first(base, params, box))

    def islands_in_view(mesh):
        x0, x1, y0, y1 = box
        found = []
        interface = {tuple(e) for e in np.sort(mesh.boundary_edges[mesh.boundary_tags == INTERFACE], axis=1).tolist()}
        for loop in boundary_loops(mesh.boundary_edges):
            ring = np.sort(np.column_stack([loop, np.roll(loop, -1)]), axis=1)
            if any(tuple(e) in interface for e in ring.tolist()):
                continue  # the patch's own rim
            poly = shapely.Polygon(mesh.points[loop])
            c = poly.representative_point()
            if x0 <= c.x <= x1 and y0 <= c.y <= y1 and poly.area < 0.05 * (x1 - x0) * (y1 - y0):
                found.append(poly)  # an island: a small hole in view
        return found

    want = islands_in_view(cold.mesh)
    assert len(want) != len(islands_in_view(base.mesh))  # these values really change the islands in view
    got = islands_in_view(view.mesh)
    assert len(got) == len(want)
    # and they are the same islands: each of the cold run's overlaps one of the view's
    assert all(any(a.intersects(b) for b in got) for a in want)
