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


def test_land_written_as_zeros_is_land(tmp_path):
    """Some FES files have amplitude 0 and phase 0 on land instead of a fill value: such cells
    hold no current (not still water)."""
    import netCDF4
    import numpy as np

    d = syn.write_fes(tide.model(), tmp_path / "fes")
    for sub, names in (("eastward_velocity", ("Ua", "Ug")), ("northward_velocity", ("Va", "Vg"))):
        with netCDF4.Dataset(d / sub / "m2.nc", "a") as ds:
            for n in names:
                v = ds[n]
                v.set_auto_mask(True)
                a = v[:]
                v[:] = np.ma.filled(a, 0.0)  # land: zeros, not the fill value
    tide.check(fes.read(d, "m2"))
