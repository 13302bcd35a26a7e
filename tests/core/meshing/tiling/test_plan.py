"""Whether to tile, and how much (meshviz.core.meshing.tiling.plan), from predicted counts chosen
by hand on either side of each documented limit."""

from __future__ import annotations

import dataclasses
import warnings

import pytest

from meshviz.core.errors import MeshvizWarning, ParameterError
from meshviz.core.meshing.tiling.plan import (
    AUTO_THRESHOLD,
    MIN_TILE_ELEMENTS,
    TILE_ELEMENTS,
    TilingParams,
    tile_count,
)
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def metric(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS).metric(PARAMS.metric)


def test_the_documented_defaults():
    tp = TilingParams()
    assert (tp.tiles, tp.workers, tp.scheduler) == (None, None, None)
    assert tp.threshold == AUTO_THRESHOLD == 400_000 and tp.tile_elements == TILE_ELEMENTS == 100_000
    assert tp.band_layers == 4 and MIN_TILE_ELEMENTS == 500


@pytest.mark.parametrize("predicted, k", [(399_999, 1), (400_000, 4), (449_000, 4), (451_000, 5),
                                          (470_000, 5), (1_049_000, 10), (4_600_000, 46)])
def test_the_automatic_count_is_the_nearest_whole_number_of_tiles(metric, predicted, k):
    assert tile_count(metric, TilingParams(), predicted) == k


def test_at_least_two_tiles_once_tiling(metric):
    tp = TilingParams(threshold=100, tile_elements=1000)
    assert tile_count(metric, tp, 1_400) == 2  # round(1.4) would be one tile


def test_tiles_asked_for_are_lowered_to_the_elements_they_may_hold(metric):
    assert tile_count(metric, TilingParams(tiles=5), 2_600) == 5  # 520 elements a tile
    with pytest.warns(MeshvizWarning, match=r"8 tiles asked for, but these parameters predict "
                                            r"about 2,600 elements: using 5 tiles \(at least 500"):
        assert tile_count(metric, TilingParams(tiles=8), 2_600) == 5
    with pytest.warns(MeshvizWarning, match="using 1 tile "):
        assert tile_count(metric, TilingParams(tiles=3), 999) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert tile_count(metric, TilingParams(tiles=2), 1_000) == 2  # exactly 500 each


def test_the_default_prediction_is_the_density_over_the_wet_nodes(metric):
    predicted = metric.density(metric.grid.depth > 0)
    tp = TilingParams(threshold=1, tile_elements=max(int(predicted // 3), 1))
    assert tile_count(metric, tp) == tile_count(metric, tp, predicted) == round(predicted / tp.tile_elements)


@pytest.mark.parametrize("bad", [{"tiles": 0}, {"tiles": 4097}, {"tiles": 2.0}, {"workers": 0},
                                 {"scheduler": "localhost:8786"}, {"band_layers": 0},
                                 {"threshold": -1}, {"tile_elements": 1.5}])
def test_bad_values_are_refused_by_name(bad):
    (name,) = bad
    with pytest.raises(ParameterError, match=name):
        TilingParams(**bad)
