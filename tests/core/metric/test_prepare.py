"""Tides in the pipeline (meshviz.core.metric.tides.prepare): read once onto the prepared grid
for a file, format and constituent; the metric of other tide parameters (a fraction, a depth)
needs no new read, another constituent does and says so."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.metric.tides.prepare import tidal_metric, with_tides
from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import prepare
from tests import synthetic_tides as syn


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    bathy, model = syn.channel_case()
    path = str(syn.write_otis(model, tmp_path_factory.mktemp("otis")))
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=8000.0, h_star=8000.0,
                                                                    h_max=20000.0))
    return prepare(bathy, params), params, path


def test_the_tides_are_read_once_per_file_and_constituent(case):
    prepared, params, path = case
    assert prepared.tides is None
    tp = TideParams(path=path, constituent="M2")
    withm2 = with_tides(prepared, tp)
    assert withm2.grid is prepared.grid and withm2.tides[1].cov.shape[:2] == prepared.grid.shape
    assert "tides" in withm2.seconds
    m = tidal_metric(withm2, params.metric, tp)
    # other tide parameters use the same field
    m2 = tidal_metric(withm2, params.metric, dataclasses.replace(tp, tidal_fraction=0.4))
    assert m2.tides is m.tides
    assert not np.array_equal(m2.anisotropy_on_grid, m.anisotropy_on_grid)
    with pytest.raises(ParameterError, match=r"\(s2\) were not read for this bathymetry"):
        tidal_metric(withm2, params.metric, dataclasses.replace(tp, constituent="s2"))
    with pytest.raises(ParameterError, match="were not read"):
        tidal_metric(prepared, params.metric, tp)
