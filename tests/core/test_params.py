"""The checks on inputs that live in the parameter dataclasses and the parameter-file reader:
every bad value is refused with a ParameterError naming it, every unit is converted by hand."""

from __future__ import annotations

import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.inputs.paramfile import length
from meshviz.core.meshing.tiling import TilingParams
from meshviz.core.params import DomainParams, MesherParams, MetricParams, Params


@pytest.mark.parametrize("kwargs", [
    dict(hausdorff=0.0), dict(hausdorff=-0.25), dict(tolerance=0.0), dict(max_passes=0),
    dict(max_passes=21), dict(max_passes=True), dict(max_passes=2.5), dict(max_elements=0),
    dict(hgrad=1.0), dict(hgrad=0.5), dict(move_coast="yes"), dict(optimise=1),
])
def test_bad_mesher_parameters_are_refused(kwargs):
    name = next(iter(kwargs))
    with pytest.raises(ParameterError, match=name):
        MesherParams(**kwargs)


@pytest.mark.parametrize("name", ["D_star", "h_star", "s", "h_min", "h_max", "depth_min"])
@pytest.mark.parametrize("value", [True, False, float("inf"), -1.0, 0.0])
def test_metric_parameters_must_be_positive_numbers_not_booleans(name, value):
    with pytest.raises(ParameterError, match=name):
        MetricParams(**{name: value, **({"h_max": 1e9} if name == "h_min" else {})})


@pytest.mark.parametrize("kwargs", [dict(island_area_factor=-1.0), dict(channel_factor=float("nan")),
                                    dict(crs=32630), dict(grid_spacing=0.0), dict(grid_spacing=True)])
def test_bad_domain_parameters_are_refused(kwargs):
    with pytest.raises(ParameterError, match=next(iter(kwargs))):
        DomainParams(**kwargs)


@pytest.mark.parametrize("kwargs", [dict(tiles=0), dict(tiles=4097), dict(workers=0),
                                    dict(scheduler="localhost:8786"), dict(band_layers=0)])
def test_bad_tiling_parameters_are_refused(kwargs):
    with pytest.raises(ParameterError):
        TilingParams(**kwargs)


def test_good_values_are_kept_exactly():
    p = MesherParams(hausdorff=0.1, max_passes=20, hgrad=1.3, tolerance=0.5)
    assert (p.hausdorff, p.max_passes, p.hgrad, p.tolerance) == (0.1, 20, 1.3, 0.5)
    assert MetricParams(h_min=6000, h_max=6000).h_min == 6000  # equal bounds are allowed


@pytest.mark.parametrize("text, metres", [("6 km", 6000.0), ("30km", 30000.0), ("25 m", 25.0),
                                          ("0.5 kilometres", 500.0), ("1e3 m", 1000.0),
                                          ("2 KM", 2000.0), (25000, 25000), (2.5, 2.5)])
def test_lengths_in_a_parameter_file(text, metres):
    assert length(text, "h_min") == metres


@pytest.mark.parametrize("text", ["6 furlongs", "km", "six km", "6 km 2"])
def test_lengths_that_are_not_lengths_are_refused(text):
    with pytest.raises(ParameterError, match='h_min must be a length such as 25000, "25 km"'):
        length(text, "h_min")


def test_unknown_keys_and_sections_are_refused():
    with pytest.raises(ParameterError, match="unknown metric parameter"):
        Params.from_dict({"metric": {"h_minimum": 6000}})
    with pytest.raises(ParameterError, match="unknown parameter section"):
        Params.from_dict({"mesh": {}})
