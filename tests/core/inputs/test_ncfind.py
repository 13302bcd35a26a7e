"""What a grid file's coordinates and attributes say, read right or refused in one line (issue
27): radians, latitudes beyond the pole, grids inside HDF5 groups, depths told by their name, a
bbox between the nodes, and sizes known from the coordinates before any data is read.

Every file is written by the test.
"""

from __future__ import annotations

import math
import warnings

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import BathymetryError, MeshvizWarning, ReadError
from meshviz.core.inputs import bathymetry as bm
from meshviz.core.inputs.bathymetry import check_source_size, load, peek
from tests.conftest import write_lonlat_grid, write_unwritten_grid

LON = np.arange(-20.0, 13.0 + 1e-9, 1 / 12)  # the paper's box at 5′
LAT = np.arange(43.0, 63.0 + 1e-9, 1 / 12)
Z = np.where(LON[None, :] < 0, -100.0, 50.0) * np.ones((LAT.size, 1))


def _caught(fn, *a, **k):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        out = fn(*a, **k)
    return out, [str(w.message) for w in caught if issubclass(w.category, MeshvizWarning)]


def _radians(path, units):
    with netCDF4.Dataset(path, "w") as ds:
        for name, v in (("lon", LON), ("lat", LAT)):
            ds.createDimension(name, v.size)
            c = ds.createVariable(name, "f8", (name,))
            c[:], c.units = np.radians(v), units
        z = ds.createVariable("elevation", "f4", ("lat", "lon"))
        z[:], z.units = Z, "m"
    return path


def test_radian_coordinates_are_read_as_degrees(tmp_path):
    b, said = _caught(load, _radians(tmp_path / "r.nc", "radians"))
    np.testing.assert_allclose(b.lon, LON, atol=1e-9)
    np.testing.assert_allclose(b.lat, LAT, atol=1e-9)
    assert said == []


def test_radians_labelled_degrees_are_warned_about(tmp_path):
    """Radians with units "degrees": read as the file says, but the line says what they look
    like and what to do; a real 1° × 1° grid at 0°E 0°N (round spacing) is not warned about."""
    path = _radians(tmp_path / "r.nc", "degrees")
    with netCDF4.Dataset(path, "a") as ds:
        ds["lon"].standard_name, ds["lat"].standard_name = "longitude", "latitude"
    b, said = _caught(load, path)
    assert b.bbox[1] == pytest.approx(math.radians(13.0))
    assert len(said) == 1 and "all lie within ±π and ±π/2" in said[0]
    assert 'if they are radians, set their units attribute to "radians"' in said[0]
    small = write_lonlat_grid(tmp_path / "small.nc", np.linspace(0, 1, 21), np.linspace(0, 1, 21),
                              -np.ones((21, 21)))
    assert _caught(load, small)[1] == []


def test_latitudes_beyond_the_pole_are_refused_naming_them(tmp_path):
    path = write_lonlat_grid(tmp_path / "g.nc", LON, np.linspace(80.0, 95.0, LAT.size), Z)
    with pytest.raises(ReadError, match=r"coordinate 'lat' runs from 80 to 95, but latitudes lie "
                                        r"within ±90°"):
        load(path)


def test_a_grid_inside_an_hdf5_group(tmp_path):
    """The variable in a group, its coordinates in the root (dimensions are inherited): found
    without --variable, or named as GROUP/NAME; two groups with a grid each: say which to
    choose."""
    path = tmp_path / "g.nc"
    with netCDF4.Dataset(path, "w") as ds:
        for name, v in (("lon", LON), ("lat", LAT)):
            ds.createDimension(name, v.size)
            c = ds.createVariable(name, "f8", (name,))
            c[:], c.units = v, f"degrees_{'east' if name == 'lon' else 'north'}"
        g = ds.createGroup("bathymetry_data")
        z = g.createVariable("elevation", "f4", ("lat", "lon"))
        z[:], z.units = Z, "m"
    b = load(path)
    np.testing.assert_array_equal(b.elevation, Z)
    assert load(path, variable="bathymetry_data/elevation").shape == Z.shape
    with netCDF4.Dataset(path, "a") as ds:
        z = ds.createGroup("other").createVariable("depth", "f4", ("lat", "lon"))
        z[:], z.units = -Z, "m"
    with pytest.raises(ReadError, match=r"several groups hold a grid \(bathymetry_data/elevation, "
                                        r"other/depth\); choose one with --variable GROUP/NAME"):
        load(path)
    with pytest.raises(ReadError, match="variables: lon.*bathymetry_data/elevation"):
        load(path, variable="nothing")


def test_depths_told_by_their_name(tmp_path):
    """A variable named "depth" with no attribute: depths (positive down), said in one warning;
    a variable whose name says nothing: elevations, said too, with what to give otherwise; named
    elevation: no word."""
    depth = write_lonlat_grid(tmp_path / "d.nc", LON, LAT, -Z, name="depth")
    b, said = _caught(load, depth)
    np.testing.assert_array_equal(b.elevation, Z)
    assert len(said) == 1 and "'depth' has no positive or standard_name attribute; its name says " \
        "depth: its values are taken as depths (positive down)" in said[0]
    assert "if that is wrong, give --positive up" in said[0]
    odd = write_lonlat_grid(tmp_path / "o.nc", LON, LAT, Z, name="bathy")
    b, said = _caught(load, odd)
    np.testing.assert_array_equal(b.elevation, Z)
    sea = 100 * np.mean(Z < 0)
    assert len(said) == 1 and f"taken as elevations (positive up), which makes {sea:.0f} % of the " \
        "nodes with data sea; if that is wrong, give --positive down" in said[0]
    assert _caught(load, odd, positive="up")[1] == []
    assert _caught(load, write_lonlat_grid(tmp_path / "e.nc", LON, LAT, Z))[1] == []


def test_a_bbox_between_nodes_is_not_outside_the_grid(tmp_path):
    path = write_lonlat_grid(tmp_path / "g.nc", LON, LAT, Z)
    with pytest.raises(BathymetryError, match=r"bbox W -5.01° E -5.005° S 50.01° N 50.02° holds "
                                              r"0 × 0 nodes of the grid .*0.08333° apart"):
        load(path, (-5.01, -5.005, 50.01, 50.02))
    with pytest.raises(BathymetryError, match=r"is outside the grid \(grid bbox W -20° E 13°"):
        load(path, (20.0, 30.0, 50.0, 51.0))


def test_the_size_is_known_before_the_data_are_read(tmp_path, monkeypatch):
    """A 10 000 × 10 000 grid (its data never written: the file is a few hundred kB) is refused
    from its coordinates, naming what to give; the data are never read."""
    path = write_unwritten_grid(tmp_path / "big.nc", 10_000, 1.0)
    assert path.stat().st_size < 5e6

    def boom(*a, **k):
        raise AssertionError("the data were read")

    monkeypatch.setattr(bm, "_read_runs", boom)
    w = peek(path)
    assert w.shape == (10_000, 10_000) and w.nodes == 10**8
    with pytest.raises(BathymetryError, match=r"holds 10,000 × 10,000 = 100,000,000 nodes inside "
                                              r"the bbox, more than the 40,000,000 .*give a --bbox"):
        check_source_size(w)
    with pytest.raises(BathymetryError, match="100,000,000 nodes"):
        load(path)
    # a window of it is read (to the data, which this test forbids)
    with pytest.raises(AssertionError, match="the data were read"):
        load(path, (-6.0, -5.9, 55.0, 55.1))
