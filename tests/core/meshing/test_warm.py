"""Warm remesh (meshviz.core.meshing.warm): a finished run adapted to new parameters, on the synthetic sea.

Checked against independent references: a cold run of the new parameters (sizes, gauges), the
closed form of a metric's length change, and the geometry of the islands (shapely)."""

import dataclasses

import numpy as np
import pytest
import shapely

from meshviz.core.gauges.quality import assess
from meshviz.core.mesh import MeshArrays
from meshviz.core.meshing.loops import boundary_loops
from meshviz.core.meshing.mesher import finished_mesh
from meshviz.core.meshing.warm import adjust_islands, change, cold_reason
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import Heartbeat, MeshLanded, drain
from meshviz.core.remesh import iter_warm

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0,
                                                                h_max=20000.0))
NEW = dataclasses.replace(PARAMS, metric=dataclasses.replace(PARAMS.metric, s=0.24))  # a slider step


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


@pytest.fixture(scope="module")
def base(prepared):
    return drain(iter_run(prepared, PARAMS))


@pytest.fixture(scope="module")
def warm(base):
    progress = []
    return drain(iter_warm(base, NEW), progress.append), progress


def test_change_is_the_length_ratio_of_the_metrics():
    rng = np.random.default_rng(3)
    a = rng.uniform(1, 2, 50)
    m0 = np.column_stack([a, 0.3 * np.ones(50), a + 1])
    assert np.allclose(change(m0, m0), 0.0)
    assert np.allclose(change(m0, 4.0 * m0), 1.0)  # M ×4: every length doubles
    assert np.allclose(change(m0, m0 / 4.0), 1.0)  # halves: |log ½| = log 2 as well
    # one direction only: diag(1, 1) → diag(1, 9) triples the lengths along y
    assert np.allclose(change(np.array([[1.0, 0, 1]]), np.array([[1.0, 0, 9]])), 2.0)


def test_warm_mesh_is_valid_and_for_the_new_parameters(warm, prepared):
    r, _ = warm
    r.mesh.validate()
    assert r.params == NEW
    assert r.meshed.warm is not None and "cold" not in r.meshed.warm
    # the headline gauges are those of the paper's metric of the NEW parameters
    q = assess(r.mesh, prepared.metric(NEW.metric))
    assert np.array_equal(q.beta, r.quality.beta)
    assert not np.array_equal(assess(r.mesh, prepared.metric(PARAMS.metric)).gamma, r.quality.gamma)


def test_warm_matches_a_cold_run_of_the_new_parameters(warm, prepared, base):
    r, _ = warm
    cold = drain(iter_run(prepared, NEW))
    # the change is real: the new parameters ask for more elements than the old mesh had
    assert cold.mesh.n_elements > 1.02 * base.mesh.n_elements
    # and the warm mesh follows it, in size and quality, both ways
    assert abs(r.mesh.n_elements / cold.mesh.n_elements - 1.0) < 0.08
    assert abs(r.quality.beta.mean() - cold.quality.beta.mean()) < 0.02
    assert abs(r.quality.gamma.mean() - cold.quality.gamma.mean()) < 0.02


def test_every_landed_pass_is_shown_before_the_final_mesh(warm):
    r, progress = warm
    landed = [p for p in progress if isinstance(p, MeshLanded)]
    assert len(landed) >= 2 and all(p.stage == "warm" for p in landed)
    assert [p.final for p in landed] == [False] * (len(landed) - 1) + [True]
    for p in landed:
        p.mesh.validate()
        assert p.params == NEW
    final = landed[-1].mesh
    assert np.array_equal(final.points, r.mesh.points) and np.array_equal(final.triangles, r.mesh.triangles)
    # the gauges come after the final mesh is shown
    assert [p.stage for p in progress].index("quality") > progress.index(landed[-1])


def test_large_or_structural_changes_mesh_from_scratch(base):
    other = dataclasses.replace(PARAMS, domain=dataclasses.replace(PARAMS.domain, channel_factor=0.0))
    assert "domain" in cold_reason(base, other)
    big = dataclasses.replace(PARAMS, metric=dataclasses.replace(PARAMS.metric, h_min=2000.0, h_star=2000.0))
    assert "predicted size" in cold_reason(base, big)
    assert cold_reason(base, NEW) is None
    progress = []
    r = drain(iter_warm(base, other), progress.append)
    assert r.meshed.warm == {"cold": cold_reason(base, other)}
    assert any("meshing from scratch" in p.message for p in progress)
    r.mesh.validate()


def test_islands_are_filled_and_cut_in(base, prepared):
    m = base.mesh
    dom = base.domain
    assert len(dom.islands) == 1
    island = shapely.Polygon(dom.islands[0].xy)
    no_island = dom.with_min_island_area(1e30)
    metric = prepared.metric(PARAMS.metric)
    # dropped: the hole is filled, the mesh has one boundary loop fewer and covers the island
    out = adjust_islands(MeshArrays.of(m), dom, no_island, metric, PARAMS.mesher.hausdorff)
    assert (out.dropped, out.added) == (1, 0)
    touched = out.touched
    filled = finished_mesh(no_island, out.mesh)
    assert len(boundary_loops(filled.boundary_edges)) == len(boundary_loops(m.boundary_edges)) - 1
    c = shapely.point_on_surface(island)
    tri = shapely.polygons(filled.points[filled.triangles])
    assert shapely.contains(tri, c).any()
    # added back: a new hole whose vertices lie on the island's ring, no element inside it
    assert 0 < touched.sum() < 0.2 * len(touched)
    out = adjust_islands(out.mesh, no_island, dom, metric, PARAMS.mesher.hausdorff)
    assert (out.dropped, out.added) == (0, 1)
    cut = finished_mesh(dom, out.mesh)
    assert len(boundary_loops(cut.boundary_edges)) == len(boundary_loops(m.boundary_edges))
    inner = island.buffer(-PARAMS.mesher.hausdorff * PARAMS.metric.h_min)
    cen = cut.points[cut.triangles].mean(axis=1)
    assert not shapely.contains_xy(inner, cen[:, 0], cen[:, 1]).any()
    hole = max(boundary_loops(cut.boundary_edges), key=lambda lp: -shapely.distance(
        shapely.Point(cut.points[lp].mean(axis=0)), shapely.point_on_surface(island)))
    on_ring = shapely.distance(shapely.points(cut.points[hole]), island.exterior)
    assert on_ring.max() < 1.0  # the hole's vertices lie on the island's 0 m isobath


def test_a_change_inside_mmg2ds_tolerance_band_is_acted_on(prepared, base):
    """D* ×1.2 shortens h∥ by 9 % between the clips, inside MMG2D's [1/√2, √2] band: without the
    coarsening pass the warm mesh kept the old density (measured here: 6 % fewer elements than a
    cold run of the new values, γ −0.011); with it, within 5 % and 0.01. Both figures move with
    the last bit of the metric: over ten last-bit changes the warm mesh had 1.5–4.3 % fewer
    elements and γ 0.002–0.0095 lower (1.6–3.3 % and 0.004–0.008 with the tail collapses)."""
    new = dataclasses.replace(PARAMS, metric=dataclasses.replace(PARAMS.metric, D_star=1.2 * PARAMS.metric.D_star))
    cold = drain(iter_run(prepared, new))
    warm = drain(iter_warm(base, new))
    assert cold.mesh.n_elements > 1.05 * base.mesh.n_elements  # the change asks for more
    assert abs(warm.mesh.n_elements / cold.mesh.n_elements - 1.0) < 0.05
    assert abs(warm.quality.gamma.mean() - cold.quality.gamma.mean()) < 0.01


def test_the_gauges_heartbeats_are_not_taken_for_the_finished_mesh(prepared, base, monkeypatch):
    """On a big mesh the gauges yield heartbeat Progress (stage "quality", no mesh in its data)
    while they measure; the warm remesh must forward them, not read a mesh from them (it raised
    KeyError on coarse in the explorer, every step then meshed again from scratch)."""
    import meshviz.core.remesh as remesh
    from meshviz.core.progress import Measuring, relay

    real = remesh.iter_finish

    def with_heartbeats(*args, **kw):
        def beat_after(prog):
            if isinstance(prog, Measuring):
                return prog, Heartbeat("quality", prog.step, prog.total, prog.vertices, prog.elements,
                                       prog.seconds, "measuring gauges: 1 s", running=1.0)
            return prog

        return (yield from relay(real(*args, **kw), beat_after))

    monkeypatch.setattr(remesh, "iter_finish", with_heartbeats)
    new = dataclasses.replace(PARAMS, metric=dataclasses.replace(PARAMS.metric, s=0.8 * PARAMS.metric.s))
    seen = []
    r = drain(iter_warm(base, new), seen.append)
    finals = [p for p in seen if isinstance(p, MeshLanded) and p.final]
    assert len(finals) == 1 and finals[0].mesh is not None
    assert any(isinstance(p, Heartbeat) and p.running == 1.0 for p in seen)  # forwarded
    assert r.meshed.warm is not None and "cold" not in r.meshed.warm
