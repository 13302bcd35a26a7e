"""Valid but implausible values (meshviz.core.inputs.plausible): which values are flagged, in
which words, two-sided around each bound of the table (a value on a bound is plausible)."""

from __future__ import annotations

import dataclasses

import pytest

from meshviz.core.inputs.plausible import BOUNDS, implausible
from meshviz.core.params import COARSE, FINE


def with_metric(**kw):
    return dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, **kw))


def test_the_presets_are_plausible():
    assert implausible(COARSE) == [] and implausible(FINE) == []


def test_a_size_in_metres_where_km_was_meant_is_named_with_its_unit():
    (f,) = implausible(with_metric(h_min=6.0, h_star=6.0 * 1000))
    assert (f.bound.section, f.bound.field, f.value) == ("metric", "h_min", 6.0)
    assert f.below and f.crossed == "under 10 m"
    (f,) = implausible(with_metric(h_max=2e6))
    assert not f.below and f.crossed == "over 1000 km"


@pytest.mark.parametrize("field, on, beyond", [("h_min", 10.0, 9.99), ("h_max", 1e6, 1.0001e6),
                                               ("s", 1.0, 1.01), ("D_star", 11_000.0, 11_001.0),
                                               ("max_anisotropy", 100.0, 101.0)])
def test_a_value_on_a_bound_is_plausible_and_just_beyond_it_is_not(field, on, beyond):
    base = {"h_min": COARSE.metric.h_min, "h_max": COARSE.metric.h_max}
    kw = dict(base, **{field: on})
    if field == "h_max":
        kw["h_star"] = COARSE.metric.h_star
    assert implausible(with_metric(**kw)) == []
    found = implausible(with_metric(**dict(base, **{field: beyond})))
    assert [f.bound.field for f in found] == [field]


def test_findings_come_in_the_table_order():
    p = dataclasses.replace(with_metric(s=5.0, h_min=5.0, h_star=5.0),
                            domain=dataclasses.replace(COARSE.domain, channel_factor=50.0))
    fields = [f.bound.field for f in implausible(p)]
    order = [b.field for b in BOUNDS]
    assert fields == sorted(fields, key=order.index) and set(fields) == {"h_star", "h_min", "s",
                                                                           "channel_factor"}


def test_bound_texts_carry_the_core_unit():
    by_field = {b.field: b for b in BOUNDS}
    assert by_field["h_min"].limit(True) == "10 m" and by_field["h_min"].limit(False) == "1000 km"
    assert by_field["D_star"].limit(False) == "11 km"
    assert by_field["s"].limit(False) == "1" and by_field["max_anisotropy"].limit(False) == "100"
