"""CF ellipse files (meshviz.core.metric.tides.cfellipse), written by hand with netCDF4: the
inclination in degrees or radians, the semi-axes in m/s or cm/s, a minor axis longer than the
major refused whatever its sign, another constituent refused."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import ReadError
from meshviz.core.metric.tides.cfellipse import detect, read


def _write(path, major=0.8, minor=0.2, inc=30.0, inc_units="degrees", axis_units="m/s", constituent="m2"):
    lon, lat = np.arange(-8.0, -4.0, 0.5), np.arange(55.0, 58.0, 0.5)
    with netCDF4.Dataset(path, "w") as ds:
        ds.constituent = constituent
        ds.createDimension("lat", lat.size)
        ds.createDimension("lon", lon.size)
        for name, v, u in (("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")):
            var = ds.createVariable(name, "f8", (name,))
            var[:], var.units = v, u
        shape = (lat.size, lon.size)
        for name, value, units in (("semi_major_axis", major, axis_units), ("semi_minor_axis", minor, axis_units),
                                   ("inclination", inc, inc_units)):
            var = ds.createVariable(name, "f8", ("lat", "lon"))
            var[:], var.units = np.full(shape, value), units
    return path


@pytest.mark.parametrize("inc, units", [(30.0, "degrees"), (np.radians(30.0), "radians"), (np.radians(30.0), "rad")])
def test_the_inclination_in_degrees_or_radians(tmp_path, inc, units):
    path = _write(tmp_path / "e.nc", inc=inc, inc_units=units)
    assert detect(path)
    e = read(path, "m2").ellipses()
    np.testing.assert_allclose(e.inclination, 30.0)
    np.testing.assert_allclose(e.major, 0.8)
    np.testing.assert_allclose(e.minor, 0.2)


def test_axes_in_cm_per_s(tmp_path):
    e = read(_write(tmp_path / "e.nc", major=80.0, minor=-20.0, axis_units="cm/s"), "m2").ellipses()
    np.testing.assert_allclose(e.major, 0.8)
    np.testing.assert_allclose(e.minor, -0.2)  # clockwise stays clockwise


@pytest.mark.parametrize("minor", [0.9, -0.9])
def test_a_minor_axis_longer_than_the_major_is_refused(tmp_path, minor):
    with pytest.raises(ReadError, match=r"\|semi-minor axis\| exceeds the semi-major axis"):
        read(_write(tmp_path / "e.nc", minor=minor), "m2")


def test_another_constituent_is_refused(tmp_path):
    with pytest.raises(ReadError, match="holds constituent 'k1', not 'm2'"):
        read(_write(tmp_path / "e.nc", constituent="k1"), "m2")
    assert not detect(tmp_path / "missing.nc")
