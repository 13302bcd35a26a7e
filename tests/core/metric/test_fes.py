"""FES netCDF (meshviz.core.metric.tides.fes): amplitudes in cm/s and phase lags in degrees,
fill values on land, written by tests/synthetic_tides.py and read back as the model's uniform
current."""

from __future__ import annotations

import pytest

from meshviz.core.metric.tides import fes
from tests import synthetic_tides as syn
from tests.core.metric import _uniform_tide as tide


@pytest.mark.parametrize("version", ["fes2014", "fes2022"])
def test_a_uniform_current(tmp_path, version):
    d = syn.write_fes(tide.model(), tmp_path / version, version)
    assert fes.detect(d)
    tide.check(fes.read(d, "m2"))
