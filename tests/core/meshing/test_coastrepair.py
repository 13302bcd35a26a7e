"""Coast vertices closer than the metric allows, merged within the Hausdorff bound
(meshviz.core.meshing.coastrepair); the bound measured with shapely (tests/independent.py)."""

import dataclasses

import numpy as np
import pytest

from meshviz.core.mesh import COAST, signed_areas
from meshviz.core.meshing.coastrepair import repair_coast
from meshviz.core.meshing.isobath import Isobath, bound_ratio, within_bound
from meshviz.core.meshing.mesher import iter_mesh
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare
from meshviz.core.progress import drain
from tests.independent import coast_deviation


@pytest.fixture(scope="module")
def sea(synthetic_bathymetry):
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(
        COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0, s=0.1))
    prep = prepare(synthetic_bathymetry, params)
    domain = prep.domain(params.metric)
    metric = prep.metric(params.metric)
    meshed = drain(iter_mesh(domain, metric, params.mesher))
    return domain, metric, meshed.mesh


def test_the_bound_is_the_independent_measure(sea):
    """For chords between points of one isobath ring, within_bound says what shapely's
    measure (tests/independent.py) says: the spanned isobath within 0.25 × the chord."""
    domain, _, _ = sea
    iso = Isobath(domain)
    rng = np.random.default_rng(11)
    a, b = [], []
    for ring in (iso.rings[0][:-1], iso.rings[-1][:-1]):  # the outer coast and an island
        i = rng.integers(0, len(ring), 150)
        j = (i + rng.integers(2, max(3, len(ring) // 3), 150)) % len(ring)
        a.append(ring[i])
        b.append(ring[j])
    a, b = np.vstack(a), np.vstack(b)
    ours = within_bound(iso, a, b, 0.25)
    pts = np.vstack([a, b])
    edges = np.column_stack([np.arange(300), 300 + np.arange(300)])
    dev, off = coast_deviation(pts, edges, np.full(300, COAST), [r.xy for r in domain.rings])
    assert off == 0
    np.testing.assert_array_equal(ours, dev <= 0.25 * (1 + 1e-9))
    assert 20 < ours.sum() < 280  # both answers occur


def test_the_bound_of_chords_with_ends_off_the_isobath_is_the_independent_measure(sea):
    """Chords whose ends were moved off the isobath (up to 0.3 × the chord, as coastshift's
    vertices are): bound_ratio is shapely's measure (tests/independent.py), the ends' own
    distances counted, to round-off, but where the shorter way round the ring differs by vertex
    count (ours) and by length (shapely's) — seen on one chord in 200, both far beyond the bound
    — and both measures always take the same side of the bound."""
    domain, _, _ = sea
    iso = Isobath(domain)
    rng = np.random.default_rng(12)
    ring = iso.rings[0][:-1]
    i = rng.integers(0, len(ring), 200)
    j = (i + rng.integers(2, max(3, len(ring) // 4), 200)) % len(ring)
    a, b = ring[i], ring[j]
    length = np.hypot(*(b - a).T)[:, None]
    a = a + rng.uniform(-0.3, 0.3, (200, 2)) * length / np.sqrt(2)
    b = b + rng.uniform(-0.3, 0.3, (200, 2)) * length / np.sqrt(2)
    ours = bound_ratio(iso, a, b)
    edges = np.column_stack([np.arange(200), 200 + np.arange(200)])
    dev, off = coast_deviation(np.vstack([a, b]), edges, np.full(200, COAST), [r.xy for r in domain.rings])
    assert off > 300
    same = np.isfinite(dev)
    assert same.sum() > 150
    agree = np.isclose(ours[same], dev[same], rtol=1e-6, atol=1e-9)
    assert agree.mean() > 0.98
    np.testing.assert_array_equal(ours[same] <= 0.25, dev[same] <= 0.25)
    assert (ours > 0.25).any() and (ours <= 0.25).any()


def test_a_chord_between_two_rings_is_never_within_the_bound(sea):
    """A chord from the mainland's coast to the island's (or a vertex moved off the isobath
    nearer another ring than its neighbour's) spans no isobath the bound can measure: inf,
    refused, however short. The same chords along one ring are measured (finite)."""
    domain, _, _ = sea
    iso = Isobath(domain)
    main, island = iso.rings[0][:-1], iso.rings[-1][:-1]
    a = main[np.argsort(np.hypot(*(main - island.mean(axis=0)).T))[:5]]  # the mainland nearest the island
    b = island[np.argsort(np.hypot(*(island[:, None] - a[None]).T).min(axis=1))[:5]]
    assert np.isinf(bound_ratio(iso, a, b)).all() and not within_bound(iso, a, b, 1e9).any()
    assert np.isfinite(bound_ratio(iso, a, np.roll(a, 1, axis=0))).all()


def test_a_coast_vertex_next_to_another_is_merged(sea):
    """A coast vertex put on the isobath 1 % of a coast edge from its end (as the coast fit's
    splits make them) is merged away; the coast stays on the isobath within the bound, by
    shapely's measure, and the mesh stays valid."""
    domain, metric, mesh = sea
    iso = Isobath(domain)
    pts, tri = mesh.points, mesh.triangles
    edges, tags = mesh.boundary_edges, mesh.boundary_tags
    coast = np.flatnonzero(tags == COAST)
    length = np.hypot(*(pts[edges[coast, 1]] - pts[edges[coast, 0]]).T)
    k = coast[np.argmax(length)]
    a, b = edges[k]
    q = iso.nearest((pts[a] + 0.01 * (pts[b] - pts[a]))[None])[0]
    t = np.flatnonzero(np.isin(tri, [a, b]).sum(axis=1) == 2)[0]
    c = next(x for x in tri[t] if x not in (a, b))
    i = list(tri[t]).index(a)
    a_, b_ = (a, b) if tri[t][(i + 1) % 3] == b else (b, a)
    n = len(pts)
    pts2 = np.vstack([pts, q])
    tri2 = np.vstack([np.delete(tri, t, axis=0), [[a_, n, c], [n, b_, c]]])
    assert (signed_areas(pts2[tri2[:, 0]], pts2[tri2[:, 1]], pts2[tri2[:, 2]]) > 0).all()
    edges2 = np.vstack([np.delete(edges, k, axis=0), [[a, n], [n, b]]])
    tags2 = np.concatenate([np.delete(tags, k), [COAST, COAST]]).astype(np.int8)
    out_p, out_t, out_e, out_g, fig = repair_coast(pts2, tri2, edges2, tags2, iso, metric, 0.25)
    assert fig["merged"] >= 1
    # the added vertex, or the end it was next to, is gone: no coast edge that short is left
    ce = out_e[out_g == COAST]
    shortest = np.hypot(*(out_p[ce[:, 1]] - out_p[ce[:, 0]]).T).min()
    assert shortest > 0.05 * length.max()
    dev, off = coast_deviation(out_p, out_e, out_g, [r.xy for r in domain.rings])
    # vertices off the isobath are those the shifts moved (coastshift, here and in iter_mesh's
    # own repair), within the bound
    assert off == fig["off_isobath"] and dev.max() <= 0.25 * (1 + 1e-9)
    assert fig["max_deviation"] == pytest.approx(dev.max(), rel=1e-6)
    m = dataclasses.replace(mesh, points=out_p, triangles=out_t, boundary_edges=out_e, boundary_tags=out_g,
                            lonlat=np.zeros((len(out_p), 2)))
    m.validate()


def test_a_mesh_without_coast_is_left_as_it_is(sea):
    """A tile of open sea (no coast edge): nothing to merge, the arrays come back unchanged."""
    from meshviz.core.mesh import OPEN

    domain, metric, mesh = sea
    tags = np.full(len(mesh.boundary_tags), OPEN, np.int8)
    out = repair_coast(mesh.points, mesh.triangles, mesh.boundary_edges, tags, Isobath(domain), metric, 0.25)
    assert out[4]["merged"] == 0
    np.testing.assert_array_equal(out[1], mesh.triangles)


@pytest.mark.slow
@pytest.mark.parametrize("h_min", [7000.0])
def test_the_repaired_coast_is_a_valid_boundary_on_coarse(coarse_prepared, h_min):
    """Small islands of three or four coast vertices: no merge may fold one shut (two merges of
    a round making one coast edge, or a merge making an edge that exists). Coarse at h_min 7 km
    has such islands; its pass loop must hand on a mesh whose tagged boundary is its boundary."""
    import dataclasses

    from meshviz.core.meshing.mesher import iter_mesh
    from meshviz.core.params import COARSE
    from meshviz.core.progress import drain

    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=h_min))
    metric = coarse_prepared.metric(params.metric)
    meshed = drain(iter_mesh(coarse_prepared.domain(params.metric), metric, params.mesher))
    mesh = meshed.mesh  # validated by finished_mesh: raises when the boundary is wrong
    n = mesh.n_vertices
    e = np.concatenate([mesh.triangles[:, [0, 1]], mesh.triangles[:, [1, 2]], mesh.triangles[:, [2, 0]]])
    key, count = np.unique(e.min(1) * n + e.max(1), return_counts=True)
    tagged = np.sort(mesh.boundary_edges.min(1) * n + mesh.boundary_edges.max(1))
    np.testing.assert_array_equal(tagged, key[count == 1])  # each boundary edge once, no other
    assert meshed.coast_fit["merged"] > 0
    assert meshed.coast_fit["slid"] > 0  # where merging would break the bound (coastslide)
