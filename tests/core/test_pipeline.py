"""The whole job as cached steps (meshviz.core.pipeline): the metric of a parameter set is
built once and kept (the last four), the domain drops islands by h_min² and channels by h_min,
the prediction is the density integral, a budget is enforced before meshing, and a run's
stages come in the order a run takes."""

from __future__ import annotations

import dataclasses

import pytest

from meshviz.core.errors import BudgetError
from meshviz.core.params import COARSE
from meshviz.core.pipeline import check_budget, iter_run, prepare
from meshviz.core.progress import Heartbeat, drain

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=8000.0, h_star=8000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


def test_metrics_are_kept_for_the_last_four_parameter_sets(prepared):
    m = [dataclasses.replace(PARAMS.metric, s=0.2 + 0.01 * k) for k in range(6)]
    first = prepared.metric(m[0])
    assert prepared.metric(m[0]) is first
    for p in m[1:5]:
        prepared.metric(p)
    assert prepared.metric(m[0]) is not first  # pushed out by four newer ones
    assert prepared.metric(m[4]) is prepared.metric(m[4])


def test_the_domain_follows_h_min(prepared):
    islands = prepared.sea._all_islands or prepared.sea.islands
    area = islands[0].area  # the synthetic island, 459 km²
    keep = dataclasses.replace(PARAMS.metric, h_min=(0.9 * area) ** 0.5, h_max=30_000.0)
    drop = dataclasses.replace(PARAMS.metric, h_min=(1.1 * area) ** 0.5, h_max=30_000.0)
    assert len(prepared.domain(keep).islands) == 1 and len(prepared.domain(drop).islands) == 0


def test_the_prediction_is_the_density_integral_and_the_budget_holds(prepared):
    predicted = prepared.predicted_elements(PARAMS.metric)
    assert predicted == round(prepared.metric(PARAMS.metric).density(prepared.sea_mask))
    small = dataclasses.replace(PARAMS, mesher=dataclasses.replace(PARAMS.mesher, max_elements=predicted - 1))
    with pytest.raises(BudgetError, match=f"{predicted:,}"):
        check_budget(predicted, small)
    exact = dataclasses.replace(small.mesher, max_elements=predicted)
    check_budget(predicted, dataclasses.replace(small, mesher=exact))  # at the budget: allowed
    seen = []
    with pytest.raises(BudgetError):
        drain(iter_run(prepared, small), seen.append)
    assert seen == []  # refused before any meshing


def test_a_runs_stages_in_order(prepared):
    seen = []
    r = drain(iter_run(prepared, PARAMS), seen.append)
    stages = [p.stage for p in seen if not isinstance(p, Heartbeat)]
    order = [s for k, s in enumerate(stages) if s not in stages[:k]]
    assert order.index("remesh") < order.index("quality")
    assert r.params == PARAMS and r.prepared is prepared
    assert r.predicted_elements == prepared.predicted_elements(PARAMS.metric)
    assert 0.7 < r.mesh.n_elements / r.predicted_elements < 1.3
