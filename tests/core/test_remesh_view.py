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
