"""netCDF helpers of the tidal readers (meshviz.core.metric.tides.ncutil), on files written by
hand: fill values read as NaN, a 2-D variable read at scattered indices equals numpy's fancy
indexing of the whole array (either storage order), character variables as text."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import ReadError
from meshviz.core.metric.tides.ncutil import is_nc_with, open_nc, read_2d, text, values


@pytest.fixture
def nc(tmp_path):
    path = tmp_path / "x.nc"
    a = np.arange(6 * 8, dtype=float).reshape(6, 8)  # (lat, lon)
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lat", 6)
        ds.createDimension("lon", 8)
        ds.createDimension("n", 4)
        v = ds.createVariable("a", "f8", ("lat", "lon"), fill_value=-1.0)
        v[:] = np.ma.masked_where(a == 10, a)
        ds.createVariable("b", "f8", ("lon", "lat"))[:] = a.T
        c = ds.createVariable("con", "S1", ("n",))
        c[:] = np.array([b"M", b"2", b" ", b" "], dtype="S1")
    return path, a


def test_values_and_scattered_reads(nc):
    path, a = nc
    ii, jj = np.array([6, 7, 0, 1, 3]), np.array([1, 2, 4])  # a seam: 6, 7 then 0, 1
    with open_nc(path) as ds:
        got = values(ds["a"])
        assert np.isnan(got[1, 2]) and np.nansum(got) == a.sum() - 10
        want = a[np.ix_(jj, ii)]
        want[want == 10] = np.nan
        np.testing.assert_array_equal(read_2d(ds["a"], ii, jj, lon_first=False), want)
        np.testing.assert_array_equal(read_2d(ds["b"], ii, jj, lon_first=True), a[np.ix_(jj, ii)])
        assert text(ds["con"]) == "m2"
    assert is_nc_with(path, ("a", "b")) and not is_nc_with(path, ("a", "zz"))


def test_not_netcdf(tmp_path):
    bad = tmp_path / "bad.nc"
    bad.write_text("CDF but not really")
    assert not is_nc_with(tmp_path / "none.nc", ())
    with pytest.raises(ReadError, match="cannot read .* as netCDF"):
        open_nc(bad)
