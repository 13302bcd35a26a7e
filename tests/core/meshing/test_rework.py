"""Patches around the elements the optimiser left poor, meshed again (meshviz.core.meshing.rework):
on Table 1's coarse mesh as the optimiser leaves it (with a hand-made sliver pair in the deep
sea, since which poor elements a machine's own mesh holds, and whether they can be mended,
moves with the last bit of its metric), each claim measured here apart: β by the midpoint
rule, areas by the shoelace formula, the untouched elements by their coordinates."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.meshing import rework
from meshviz.core.meshing.rework import BELOW, LAYERS, iter_rework, seeds_and_patches
from meshviz.core.params import COARSE
from meshviz.core.progress import drain
from tests.core.gauges.test_tail_and_timestep import _beta


def _areas(points, tri):
    p = points[tri]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0]))


def _keys(points, tri):
    """Each triangle as the sorted tuple of its corners' coordinates, a list in element order."""
    return [tuple(sorted(map(tuple, points[t].tolist()))) for t in tri]


def _damaged(c):
    """The optimiser's coarse mesh with one deep-sea vertex pushed 85 % of the way to a
    neighbour: a hand-made sliver pair (β < BELOW) where the metric is smooth, so that a patch
    to mend is there whatever this machine's own mesh holds. (mesh, the damaged elements)."""
    mesh, metric = c.optimised, c.metric
    beta, _ = _beta(mesh.points, mesh.triangles, metric)
    depth = c.prepared.grid.sample(mesh.points)[0]
    boundary = np.zeros(mesh.n_vertices, bool)
    boundary[mesh.boundary_edges.ravel()] = True
    for v in np.argsort(-np.nan_to_num(depth)):
        star = np.flatnonzero((mesh.triangles == v).any(axis=1))
        if boundary[v] or beta[star].min() < 0.7:
            continue
        for w in np.setdiff1d(mesh.triangles[star], [v]):
            pts = mesh.points.copy()
            pts[v] += 0.85 * (pts[w] - pts[v])
            if _areas(pts, mesh.triangles[star]).min() <= 0:
                continue
            lonlat = mesh.lonlat.copy()
            lonlat[v] = np.ravel(c.prepared.projector.inverse(pts[v:v + 1, 0], pts[v:v + 1, 1]))
            out = dataclasses.replace(mesh, points=pts, lonlat=lonlat)
            hit = star[(mesh.triangles[star] == w).any(axis=1)]
            b, _ = _beta(out.points, out.triangles[hit], metric)
            if b.max() < BELOW:
                return out, hit
    raise AssertionError("no deep-sea vertex to damage")


@pytest.fixture(scope="module")
def reworked(coarse_meshes):
    """The damaged mesh (:func:`_damaged`), its patches meshed again with the coast held (no isobath)."""
    c = coarse_meshes
    mesh, hit = _damaged(c)
    out, info = drain(iter_rework(mesh, c.metric, COARSE.mesher, c.prepared.projector))
    return c, mesh, hit, out, info


def _rings(tri, elements, layers):
    """(m,) bool: ``layers`` rings of elements around the corners of ``elements``, by a
    breadth-first walk written here."""
    near = set(tri[elements].ravel().tolist())
    for _ in range(layers - 1):
        hit = np.isin(tri, list(near)).any(axis=1)
        near |= set(tri[hit].ravel().tolist())
    return np.isin(tri, list(near)).any(axis=1)


def test_patches_hold_the_poor_elements_and_their_layers_and_share_no_vertex(coarse_meshes):
    mesh, metric = coarse_meshes.optimised, coarse_meshes.metric
    beta, _ = _beta(mesh.points, mesh.triangles, metric)
    patches = seeds_and_patches(mesh, beta)
    poor = np.flatnonzero(beta < BELOW)
    assert len(poor) >= 1  # on every coarse mesh measured (docs/testing.md's spread): 1-11
    union = np.logical_or.reduce(patches)
    assert union[poor].all()
    np.testing.assert_array_equal(union, _rings(mesh.triangles, poor, LAYERS))
    corners = [set(mesh.triangles[p].ravel().tolist()) for p in patches]
    for i in range(len(corners)):
        for j in range(i + 1, len(corners)):
            assert not corners[i] & corners[j]


def test_a_kept_patch_lifts_its_worst_element_and_leaves_the_rest_alone(reworked):
    c, mesh, hit, out, info = reworked
    metric = c.metric
    out.validate()
    assert info["kept"] >= 1 and info["coast_free"] == 0
    before, _ = _beta(mesh.points, mesh.triangles, metric)
    after, _ = _beta(out.points, out.triangles, metric)
    # the elements outside the kept patches are the old ones, coordinates and all
    old, new = _keys(mesh.points, mesh.triangles), _keys(out.points, out.triangles)
    old_set, new_set = set(old), set(new)
    gone = np.array([k not in new_set for k in old])
    made = np.array([k not in old_set for k in new])
    assert gone.sum() <= info["elements_replaced"] and made.sum() <= info["elements_new"]
    assert (~gone).sum() >= mesh.n_elements - info["elements_replaced"]
    # the sea's area is the same to round-off, and no element is inverted
    assert _areas(out.points, out.triangles).min() > 0
    assert _areas(out.points, out.triangles).sum() == pytest.approx(_areas(mesh.points, mesh.triangles).sum(),
                                                                    rel=1e-12)
    # the coast held: the same boundary edges, by their end coordinates
    def ends(m):
        return {tuple(sorted(map(tuple, m.points[e].tolist()))) for e in m.boundary_edges}
    assert ends(out) == ends(mesh)
    # the gain, measured here: the replaced elements' worst against the new ones'
    assert after[made].min() > before[gone].min() + 0.5 * rework.MIN_GAIN  # the rules differ by ≤ 0.04
    assert (after < BELOW).sum() < (before < BELOW).sum()
    assert gone[hit].all()  # the hand-made slivers are mended
    # the net counts it reports are the mesh's, and a disc inside a fixed rim has two triangles a vertex
    assert out.n_vertices - mesh.n_vertices == info["vertices_added"]
    assert out.n_elements - mesh.n_elements == info["elements_added"] == 2 * info["vertices_added"]
    # the vertex and element counts barely move (a patch is meshed to the same metric)
    assert abs(out.n_elements - mesh.n_elements) <= 0.002 * mesh.n_elements


def test_a_patch_that_does_not_gain_is_not_kept(coarse_meshes, monkeypatch):
    c = coarse_meshes
    monkeypatch.setattr(rework, "MIN_GAIN", 2.0)  # β ≤ 1: no patch can gain 2
    out, info = drain(iter_rework(c.optimised, c.metric, COARSE.mesher, c.prepared.projector))
    assert info["patches"] >= 1 and info["kept"] == 0
    assert out is c.optimised


def _try(worst, fit=None, n=4, keeps=True):
    return SimpleNamespace(worst=worst, fit=fit, mesh=SimpleNamespace(n_elements=n), keeps=keeps)


@pytest.mark.parametrize("worsts, drawn, best", [
    ((0.10, 0.25), 2, 0.25),   # neither reaches BELOW: both drawn, the better kept
    ((0.25, 0.10), 2, 0.25),
    ((0.35, 0.50), 1, 0.35),   # the first reaches BELOW: the second is never made
    ((None, 0.20), 2, 0.20),   # a try that could not be triangulated is passed over
    ((0.20, None), 2, 0.20),
    ((None, None), 2, None),
])
def test_the_better_try_is_kept_and_none_made_past_the_bound(worsts, drawn, best):
    made = []

    def tries():
        for w in worsts:
            made.append(w)
            yield None if w is None else _try(w)

    got = rework.best_try(tries())
    assert len(made) == drawn
    assert (got is None) if best is None else (got.worst == best)


def test_a_try_that_thins_the_slope_is_passed_over_and_counted():
    info = rework._info()
    assert rework._guarded(_try(0.9, keeps=False), info) is None and info["refused_anisotropy"] == 1
    fair = _try(0.4)
    assert rework._guarded(fair, info) is fair and rework._guarded(None, info) is None
    assert info["refused_anisotropy"] == 1


def test_a_kept_patch_is_counted_with_its_coast_shifts():
    """Two triangles by hand, vertex 2 off the isobath: a patch with its coast moved takes it
    away and brings its own fit's shifts; one with the coast held counts neither."""
    tri = np.array([[0, 1, 2], [1, 3, 2]])
    off = np.array([False, False, True, False])
    info = rework._info()
    rework.tally(info, 0.1, _try(0.4, fit={"shifted": 3}, n=5), tri, off)
    rework.tally(info, 0.2, _try(0.5, n=6), tri[:1], off)
    assert info["worst_before"] == [0.1, 0.2] and info["worst_after"] == [0.4, 0.5]
    assert info["elements_replaced"] == 3 and info["elements_new"] == 11
    assert info["coast_free"] == 1 and info["shifted_gone"] == 1 and info["shifted_new"] == 3


def _unit_triangle(metric, xy, axes=(1.0, 1.0)):
    """(1, 3, 2): a triangle equilateral in ``metric`` at ``xy`` (its edges unit there, so its
    sizes are the metric's), scaled by ``axes`` along the metric's two principal directions."""
    m11, m12, m22 = metric.tensor_at(np.array([xy]))[0]
    w, v = np.linalg.eigh(np.array([[m11, m12], [m12, m22]]))
    unit = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]]) - [0.5, np.sqrt(3) / 6]
    corners = xy + (unit * np.asarray(axes)) @ np.diag(1 / np.sqrt(w)) @ v.T
    return corners[None]


def test_a_patch_may_not_thin_or_stretch_the_sea_beyond_the_optimisers_guard(coarse_meshes):
    """By construction, in the abyssal Bay of Biscay (8°W 45°N, 4.8 km deep, the metric isotropic
    and smooth): a triangle equilateral in the metric keeps; one shrunk to 0.6 across both axes
    (0.6 × h⊥, below the guard's 0.8) and one stretched 1.6 × along one (r 1.6, above its
    1.2) are refused, unless a triangle it replaces already was as thin or as long."""
    c = coarse_meshes
    metric = c.metric
    x, y = c.prepared.projector.forward(np.array([-8.0]), np.array([45.0]))
    xy = np.array([x[0], y[0]])
    assert metric.at(xy[None]).anisotropy[0] < 1.05
    fair = _unit_triangle(metric, xy)
    thin = _unit_triangle(metric, xy, (0.6, 0.6))
    long = _unit_triangle(metric, xy, (1.6, 1.0))
    assert rework.keeps_slope(fair, fair, metric)
    assert not rework.keeps_slope(thin, fair, metric)
    assert not rework.keeps_slope(long, fair, metric)
    assert rework.keeps_slope(thin, np.vstack([fair, thin]), metric)
    assert rework.keeps_slope(long, np.vstack([long, fair]), metric)
    assert not rework.keeps_slope(np.vstack([fair, thin]), long, metric)  # r was worse, h⊥ was not


def test_a_patch_the_first_round_cannot_keep_is_tried_larger(coarse_meshes, monkeypatch):
    """The hand-made sliver pair with every try of :data:`LAYERS` rings refused (the guard told
    to refuse any patch no larger than those rings): the second round meshes the
    :data:`~meshviz.core.meshing.rework.LAYERS_AGAIN` rings around it, counted by a walk here."""
    c = coarse_meshes
    mesh, hit = _damaged(c)
    small, large = _rings(mesh.triangles, hit, LAYERS), _rings(mesh.triangles, hit, rework.LAYERS_AGAIN)
    assert large.sum() > small.sum()
    monkeypatch.setattr(rework, "keeps_slope", lambda new, old, metric: len(old) > small.sum())
    out, info = drain(iter_rework(mesh, c.metric, COARSE.mesher, c.prepared.projector))
    assert info["refused_anisotropy"] >= 1 and info["kept"] >= 1
    new_set, old_set = set(_keys(out.points, out.triangles)), set(_keys(mesh.points, mesh.triangles))
    gone = np.array([k not in new_set for k in _keys(mesh.points, mesh.triangles)])
    assert gone[large].all()  # the whole larger patch meshed again, the slivers with it
    made = np.array([k not in old_set for k in _keys(out.points, out.triangles)])
    after, _ = _beta(out.points, out.triangles, c.metric)
    assert info["worst_made"] == pytest.approx(after[made].min(), abs=0.04)  # the two rules differ by ≤ 0.04
