"""TPXO atlas netCDF (meshviz.core.metric.tides.atlas): int32 transports in cm²/s on the faces,
(nx, ny) variables, 0–360° longitudes, written by tests/synthetic_tides.py and read back as the
model's uniform current over varying depths."""

from __future__ import annotations

import pytest

from meshviz.core.metric.tides import atlas
from tests import synthetic_tides as syn
from tests.core.metric import _uniform_tide as tide


@pytest.mark.parametrize("version", ["tpxo9", "tpxo10"])
def test_a_uniform_current_over_varying_depths(tmp_path, version):
    d = syn.write_atlas(tide.model(), tmp_path / version, version)
    assert atlas.detect(d)
    tide.check(atlas.read(d, "m2"))
    tide.check(atlas.read(d, "s2"), scale=0.5)
