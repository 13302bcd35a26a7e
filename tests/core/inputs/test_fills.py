"""Fill values a grid does not declare (issue 27): found by what they are and by their context,
taken as missing data with one warning, and never a real depth taken for one.

Each grid is written by the test (a user's file: no _FillValue, no missing_value); the nodes
the test wrote as fills are the independent record of which must be missing.
"""

from __future__ import annotations

import warnings

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import MeshvizWarning
from meshviz.core.inputs.bathymetry import default_asset_path, load
from tests.conftest import write_lonlat_grid

LON = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
LAT = np.arange(54.0, 59.0 + 1e-9, 1 / 12)


def _shelf(depth=100.0):
    """A sea ``depth`` m deep west of 5°W, land (50 m) east of it."""
    return np.where(LON[None, :] < -5, -depth, 50.0) * np.ones((LAT.size, 1))


def _hole(z, value, rows=slice(20, 26), cols=slice(30, 37)):
    out = z.copy()
    out[rows, cols] = value
    mask = np.zeros(z.shape, bool)
    mask[rows, cols] = True
    return out, mask


def _load(path, **kw):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        b = load(path, **kw)
    said = [str(w.message) for w in caught if issubclass(w.category, MeshvizWarning)]
    return b, said


@pytest.mark.parametrize("value, kind", [
    (-9999.0, "a round fill value"),       # inside the plausible range: found by its context
    (-999.0, "a round fill value"),        # 999 m in a 100 m sea
    (999.0, "a round fill value"),         # a 999 m hill in it: above the values around it
    (-32767.0, "deeper than 11,000 m"),
    (-99999.0, "deeper than 11,000 m"),
    (-1e30, "magnitude ≥ 1e20"),
    (1e20, "magnitude ≥ 1e20"),
])
def test_undeclared_fills_are_missing_data(tmp_path, value, kind):
    z, hole = _hole(_shelf(), value)
    path = write_lonlat_grid(tmp_path / "g.nc", LON, LAT, z)
    b, said = _load(path)
    np.testing.assert_array_equal(np.isnan(b.elevation), hole)  # exactly the hole, nothing else
    assert np.nanmin(b.elevation) == -100.0  # no pit left
    assert len(said) == 1 and f"{hole.sum():,} nodes of 'elevation' hold implausible values" in said[0]
    assert kind in said[0] and "taken as missing data" in said[0]


def test_netcdfs_default_fill_is_missing_too(tmp_path):
    """9.96921e36, netCDF's default fill of a float variable, undeclared: missing (netCDF4 masks
    it, and the magnitude test would take it if it did not)."""
    z, hole = _hole(_shelf(), 9.96921e36)
    b, _ = _load(write_lonlat_grid(tmp_path / "g.nc", LON, LAT, z))
    np.testing.assert_array_equal(np.isnan(b.elevation), hole)


def test_a_round_fill_in_a_depth_file(tmp_path):
    """Depths positive down with 9999 for no data: the fill is the file's value, the context
    the depths (elevation -9999 m among -100 m)."""
    z, hole = _hole(-_shelf(), 9999.0)
    path = write_lonlat_grid(tmp_path / "d.nc", LON, LAT, z, name="depth", positive="down")
    b, said = _load(path)
    np.testing.assert_array_equal(np.isnan(b.elevation), hole)
    assert "at 9999 (a round fill value" in said[0]
    assert "far outside the value around them, -100 m" in said[0]  # what makes it a fill


def test_a_round_value_among_its_neighbours_is_a_depth(tmp_path):
    """-999 and -9999 m as real depths: on a slope from 500 to 1500 m, in a trench from 9500 to
    10500 m, they lie within the values around them and are kept (the other side of the test
    above)."""
    x = np.linspace(0.0, 1.0, LON.size)
    slope = -(500.0 + 1000.0 * x)[None, :] * np.ones((LAT.size, 1))
    i = int(np.argmin(np.abs(slope[0] + 999.0)))
    slope[:, i] = -999.0  # a column exactly at -999 m, inside the slope's range
    trench = -(9500.0 + 1000.0 * x)[None, :] * np.ones((LAT.size, 1))
    trench[10:14, 40:44] = -9999.0
    for name, z in (("slope", slope), ("trench", trench)):
        path = write_lonlat_grid(tmp_path / f"{name}.nc", LON, LAT, z)
        b, said = _load(path)
        assert said == [] and not np.isnan(b.elevation).any(), name
        np.testing.assert_array_equal(b.elevation, z.astype(np.float32))


def test_a_spike_no_sea_floor_has(tmp_path):
    """One node 5000 m below all its neighbours 110 m away is a spike; the same step between
    nodes 0.5° (55 km) apart is a slope that exists, and stays."""
    lon = np.linspace(-6.0, -5.9, 101)  # 0.001°: 64 m east-west at 55°N
    lat = np.linspace(55.0, 55.1, 101)  # 111 m north-south
    z = np.full((101, 101), -50.0)
    z[50, 50] = -5050.0
    b, said = _load(write_lonlat_grid(tmp_path / "fine.nc", lon, lat, z))
    assert np.isnan(b.elevation[50, 50]) and np.isnan(b.elevation).sum() == 1
    assert "1 far outside all their neighbours (by 5,000 m or more" in said[0]
    coarse_lon, coarse_lat = np.arange(-20.0, 0.01, 0.5), np.arange(40.0, 60.01, 0.5)
    zc = np.full((coarse_lat.size, coarse_lon.size), -50.0)
    zc[20, 20] = -5050.0
    b, said = _load(write_lonlat_grid(tmp_path / "coarse.nc", coarse_lon, coarse_lat, zc))
    assert said == [] and b.elevation[20, 20] == -5050.0


def test_the_bundled_grid_is_untouched():
    """ETOPO-5's real deep values, its land and its 43 nodes at exactly -999 m: no node taken
    as a fill, every value the file's own."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        b = load(default_asset_path())
    assert [w for w in caught if issubclass(w.category, MeshvizWarning)] == []
    with netCDF4.Dataset(default_asset_path()) as ds:
        raw = np.asarray(ds["elevation"][:], float)
    np.testing.assert_array_equal(b.elevation, raw)
    assert (raw == -999).sum() == 43 and raw.min() < -5000


def test_a_grid_of_fills_only_is_refused(tmp_path):
    from meshviz.core.errors import BathymetryError

    z = np.full((LAT.size, LON.size), -9999.0)
    path = write_lonlat_grid(tmp_path / "all.nc", LON, LAT, z)
    with pytest.raises(BathymetryError, match=r"only missing values inside the whole grid \("
                                              f"{LAT.size * LON.size:,} of them implausible"):
        _load(path)
