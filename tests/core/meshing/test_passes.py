"""The pass loop (meshviz.core.meshing.passes) as a run reports it (iter_run's result and its
progress): pass 1 cheap then full passes, stopping at the first full pass whose vertex count
changed by less than ``tolerance`` from the full pass before, never beyond ``max_passes``;
the rule is re-applied by hand to the recorded counts."""

from __future__ import annotations

import dataclasses

import pytest

from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import Heartbeat, drain

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=8000.0, h_star=8000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


def _run(prepared, **mesher):
    params = dataclasses.replace(PARAMS, mesher=dataclasses.replace(PARAMS.mesher, **mesher))
    seen = []
    r = drain(iter_run(prepared, params), seen.append)
    landed = [p for p in seen if p.stage == "remesh" and not isinstance(p, Heartbeat)]
    return r, landed, params


def _stop_by_hand(passes, tolerance, max_passes) -> int:
    """How many passes the documented rule runs, from the recorded vertex counts."""
    prev_full = None
    for k, q in enumerate(passes, 1):
        if prev_full is not None and abs(q["vertices"] - prev_full) / prev_full < tolerance:
            return k
        if q["full"]:
            prev_full = q["vertices"]
        if k == max_passes:
            return k
    return len(passes)


@pytest.mark.parametrize("max_passes, tolerance", [(1, 0.01), (4, 1e-9), (6, 1.0), (4, 0.01)])
def test_the_loop_stops_by_its_documented_rule(prepared, max_passes, tolerance):
    r, landed, _ = _run(prepared, max_passes=max_passes, tolerance=tolerance)
    passes = r.meshed.passes
    assert 1 <= len(passes) <= max_passes
    assert len(passes) == _stop_by_hand(passes, tolerance, max_passes)
    assert [q["pass"] for q in passes] == list(range(1, len(passes) + 1))
    # pass 1 is cheap when more follow, the rest are full
    assert [q["full"] for q in passes] == [max_passes == 1] + [True] * (len(passes) - 1)
    if tolerance == 1.0:
        assert len(passes) == 3  # the first full pass with a full one before it
    # what the progress said is what the run recorded
    assert [(p.step, p.vertices, p.elements) for p in landed] == \
        [(q["pass"], q["vertices"], q["elements"]) for q in passes]
    assert all(p.total == max_passes for p in landed)
