"""When a slider step remeshes warm and when from scratch (meshviz.core.remesh.iter_warm).

Checked through iter_warm's first event (a warm remesh starts adapting; a cold one first says
"meshing from scratch" and why), two-sided around each documented limit: the predicted element
count may change by at most ×2 or ÷2 (the prediction is the density integral the run itself
reports, so the test picks its parameters on either side of the limit and asserts that they
are), and another tidal file or constituent always means a cold run. The meshes themselves are
checked in tests/core/meshing/test_warm.py.
"""

from __future__ import annotations

import dataclasses

import pytest

import tests.synthetic_tides as syn
from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import ColdStart, drain
from meshviz.core.remesh import iter_warm

SIZES = {"h_min": 8000.0, "h_star": 8000.0, "h_max": 20000.0}  # small: a run of a few seconds
COARSE16 = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=16000.0, h_star=16000.0,
                                                                  h_max=30000.0))
#: h_min 22 km: islands below 22² = 484 km² are dropped (the synthetic sea's one island is 459 km²)
#: while the predicted size changes by −8 %: a warm remesh, not a cold one.
COARSE22 = dataclasses.replace(COARSE16, metric=dataclasses.replace(COARSE16.metric, h_min=22000.0))


@pytest.fixture(scope="module")
def tidal(tmp_path_factory):
    """The synthetic channel case with two constituents, OTIS layout, and a finished run of it
    with M2 steering the metric."""
    bathy, model = syn.channel_case()
    path = str(syn.write_otis(model, tmp_path_factory.mktemp("otis")))
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, **SIZES),
                                 tides=TideParams(path=path, constituent="m2"))
    prepared = prepare(bathy, params)
    return drain(iter_run(prepared, params)), path


def first_event(previous, params):
    """The first Progress of iter_warm (the generator is then closed: nothing is meshed)."""
    gen = iter_warm(previous, params)
    try:
        return next(gen)
    finally:
        gen.close()


def is_cold(previous, params) -> str | None:
    event = first_event(previous, params)
    reason = event.reason if isinstance(event, ColdStart) else None
    assert (reason is not None) == ("meshing from scratch" in event.message)
    return reason


def scaled(params, f):
    m = params.metric
    return dataclasses.replace(params, metric=dataclasses.replace(
        m, h_min=m.h_min * f, h_star=m.h_star * f, h_max=m.h_max * f))


@pytest.mark.parametrize("f, cold", [(1.6, True), (1.2, False), (1 / 1.6, True), (1 / 1.2, False)])
def test_the_predicted_size_may_change_by_a_factor_two_either_way(tidal, f, cold):
    previous, _ = tidal
    new = scaled(previous.params, f)
    ratio = previous.prepared.predicted_elements(new.metric, new.tides) / previous.predicted_elements
    # the parameters are on the intended side of ÷2 … ×2
    assert (ratio < 0.5 or ratio > 2.0) == cold, ratio
    reason = is_cold(previous, new)
    assert (reason is not None) == cold
    if cold:
        assert "predicted size" in reason


@pytest.mark.parametrize("change, cold", [({"constituent": "s2"}, True), ({"path": None}, True),
                                          ({"tidal_fraction": 0.3}, False)])
def test_another_tidal_file_or_constituent_means_a_cold_run(tidal, change, cold):
    previous, path = tidal
    tides = dataclasses.replace(previous.params.tides, **change)
    new = dataclasses.replace(previous.params, tides=tides)
    reason = is_cold(previous, new)
    assert (reason is not None) == cold
    if cold:
        assert "tidal file or constituent" in reason


def test_tides_switched_on_after_a_run_without_them_mean_a_cold_run(synthetic_bathymetry, tidal):
    _, path = tidal
    previous = drain(iter_run(prepare(synthetic_bathymetry, COARSE16), COARSE16))
    on = dataclasses.replace(COARSE16, tides=TideParams(path=path))
    assert "tidal file or constituent" in is_cold(previous, on)


def test_another_tidal_file_of_the_same_model_means_a_cold_run(tidal, tmp_path):
    previous, _ = tidal
    _, model = syn.channel_case()
    other = str(syn.write_otis(model, tmp_path))  # the same tide, written elsewhere
    new = dataclasses.replace(previous.params, tides=dataclasses.replace(previous.params.tides, path=other))
    assert "tidal file or constituent" in is_cold(previous, new)


def test_a_cold_remesh_says_why_and_records_it(tidal):
    previous, _ = tidal
    new = dataclasses.replace(previous.params, tides=dataclasses.replace(previous.params.tides, constituent="s2"))
    seen = []
    r = drain(iter_warm(previous, new), seen.append)
    assert isinstance(seen[0], ColdStart) and r.meshed.warm == {"cold": seen[0].reason}
    assert r.params == new
    r.mesh.validate()


# ------------------------------------------------------------------ islands across a slider step

def _island_covered(result) -> bool:
    """Whether a triangle of the mesh covers the synthetic island's centre (5.5°W 55.5°N)."""
    import numpy as np
    import shapely

    x, y = result.prepared.projector.forward(np.array([-5.5]), np.array([55.5]))
    tri = shapely.polygons(result.mesh.points[result.mesh.triangles])
    return bool(shapely.contains_xy(tri, x[0], y[0]).any())


@pytest.mark.parametrize("old, new, dropped, added", [(COARSE16, COARSE22, 1, 0), (COARSE22, COARSE16, 0, 1)])
def test_an_island_the_new_sea_drops_or_keeps_is_filled_or_cut_in(synthetic_bathymetry, old, new, dropped, added):
    from meshviz.core.meshing.loops import boundary_loops

    prepared = prepare(synthetic_bathymetry, old)
    previous = drain(iter_run(prepared, old))
    assert len(previous.domain.islands) == dropped  # the old sea has the island the new one drops
    r = drain(iter_warm(previous, new))
    assert "cold" not in r.meshed.warm
    assert (r.meshed.warm["islands_dropped"], r.meshed.warm["islands_added"]) == (dropped, added)
    assert len(r.domain.islands) == added
    assert len(boundary_loops(r.mesh.boundary_edges)) == 1 + added
    assert _island_covered(r) == (dropped == 1)
    r.mesh.validate()
