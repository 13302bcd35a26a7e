"""Mesh validity, boundary fidelity, progress and cancel, on a small synthetic sea."""

import dataclasses

import numpy as np
import pytest
import shapely

from meshviz.core.errors import BudgetError, Cancelled
from meshviz.core.mesh import COAST, OPEN
from meshviz.core.meshing.loops import boundary_loops
from meshviz.core.meshing.mesher import mesh_domain
from meshviz.core.params import COARSE, MesherParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import Heartbeat, drain
from tests.independent import coast_deviation

PARAMS = dataclasses.replace(
    COARSE, metric=dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


@pytest.fixture(scope="module")
def result(prepared):
    progress = []
    return drain(iter_run(prepared, PARAMS), progress.append), progress


def test_mesh_is_valid_and_conforming(result):
    r, _ = result
    m = r.mesh
    assert m.n_elements > 100
    assert m.areas().min() > 0  # counter-clockwise, no inverted or zero-area triangle
    t = np.sort(m.triangles, axis=1)
    assert len(np.unique(t, axis=0)) == m.n_elements  # no duplicate
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [0, 2]]])
    edges, counts = np.unique(e, axis=0, return_counts=True)
    assert counts.max() == 2  # conforming: an edge has at most two triangles
    boundary = {tuple(x) for x in edges[counts == 1]}
    tagged = {tuple(sorted(x)) for x in m.boundary_edges.tolist()}
    assert boundary == tagged  # every boundary edge is tagged, and only those
    assert set(np.unique(m.boundary_tags)) == {COAST, OPEN}
    used = np.zeros(m.n_vertices, bool)
    used[m.triangles.ravel()] = True
    assert used.all()  # no orphan vertex
    # the elements tile the polygon of the mesh's own boundary loops exactly ...
    loops = [m.points[lp] for lp in boundary_loops(m.boundary_edges)]
    areas = sorted((abs(shapely.Polygon(lp).area) for lp in loops), reverse=True)
    assert m.areas().sum() == pytest.approx(areas[0] - sum(areas[1:]), rel=1e-9)
    # ... and that polygon is the sea to within the coastline's Hausdorff band
    assert m.areas().sum() == pytest.approx(r.domain.polygon.area, rel=2e-3)


def test_island_is_a_hole_and_boundary_stays_on_the_isobath(result):
    r, _ = result
    m, domain = r.mesh, r.domain
    assert len(domain.islands) == 1
    assert len(boundary_loops(m.boundary_edges)) == len(domain.rings)  # the island is a hole
    c = m.points[m.triangles].mean(axis=1)
    # no element inside the island beyond the Hausdorff band of its coast (chords cut the arc)
    band = PARAMS.mesher.hausdorff * PARAMS.metric.h_min
    island = shapely.Polygon(domain.islands[0].xy).buffer(-band)
    assert not shapely.contains_xy(island, c[:, 0], c[:, 1]).any()
    # the coast was moved by MMG2D, then put back: its vertices lie on the 0 m isobath polyline,
    # but those the coast repair moved off it where no place on it mends a sliver (coastshift)
    fit = r.meshed.coast_fit
    bv = np.unique(m.boundary_edges)
    rings = shapely.MultiLineString([np.vstack([rg.xy, rg.xy[:1]]) for rg in domain.rings])
    d = shapely.distance(shapely.points(m.points[bv]), rings)
    assert (d >= 1e-3).sum() == fit["off_isobath"] == fit["shifted"]
    assert fit["off_isobath"] < 0.05 * len(bv)
    # and every coast edge stays within hausdorff × its length of the isobath it spans,
    # measured apart from coastfit (shapely), and the figure reported is that measure
    dev, off = coast_deviation(m.points, m.boundary_edges, m.boundary_tags, [rg.xy for rg in domain.rings])
    assert off == fit["off_isobath"]
    assert dev.max() <= PARAMS.mesher.hausdorff * (1 + 1e-9)
    assert fit["max_deviation"] == pytest.approx(dev.max(), rel=1e-6, abs=1e-12)
    assert r.meshed.boundary.max_deviation <= PARAMS.mesher.hausdorff  # the first discretisation


def test_progress_is_reported_and_gauges_are_good(result):
    r, progress = result
    progress = [p for p in progress if not isinstance(p, Heartbeat)]  # beats come as a pass runs long
    stages = [p.stage for p in progress]
    k = stages.count("remesh")
    # the sequence the generator promises: boundary, triangulate, seed, passes 1..k, done,
    # the flips and moves after MMG2D (at least one round each), gauges
    j = stages.count("optimise")
    assert j >= 2
    assert stages == (["boundary", "triangulate", "seed"] + ["remesh"] * k + ["done"]
                      + ["optimise"] * j + ["quality"])
    assert [p.step for p in progress if p.stage == "remesh"] == list(range(1, k + 1))
    assert 2 <= k <= PARAMS.mesher.max_passes
    secs = [p.seconds for p in progress]
    assert all(b > a for a, b in zip(secs, secs[1:]))  # strictly later at every step
    assert progress[-3 - j].elements == r.meshed.passes[-1]["elements"]
    s = r.quality.summary()
    assert s["beta"]["mean"] > 0.8 and s["gamma"]["mean"] > 0.8
    # the density integral predicts the count (measured: 0.95 of it here, 0.995 on coarse)
    assert 0.85 < r.mesh.n_elements / r.predicted_elements < 1.15


def test_cancel_between_passes(prepared):
    calls = []

    def cancel():
        calls.append(1)
        return len(calls) > 1

    domain = prepared.domain(PARAMS.metric)
    with pytest.raises(Cancelled):
        mesh_domain(domain, prepared.metric(PARAMS.metric), PARAMS.mesher, cancel=cancel)


def test_budget_is_checked_before_meshing(prepared):
    small = dataclasses.replace(PARAMS, mesher=MesherParams(max_elements=100))
    gen = iter_run(prepared, small)
    with pytest.raises(BudgetError, match="budget"):
        next(gen)
