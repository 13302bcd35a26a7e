"""Tests of meshviz.core.inputs.bathymetry on small synthetic netCDF files, the bundled asset and,
when installed, ferret's full ETOPO-5 file."""

from __future__ import annotations

import math
import pathlib

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import BathymetryError, MeshvizError, ParameterError, ReadError
from meshviz.core.inputs import bathymetry as bm
from meshviz.core.inputs.bathymetry import Bathymetry, default_asset_path, describe, load

FERRET_ETOPO5 = pathlib.Path("/usr/share/ferret-vis/data/etopo5.cdf")
PAPER_BBOX = (-20.0, 13.0, 43.0, 63.0)


# --------------------------------------------------------------------------------------------
# helpers


def field(lon2d: np.ndarray, lat2d: np.ndarray) -> np.ndarray:
    """A smooth synthetic elevation (m) whose value identifies its node: -1000 + 10 lon + lat."""
    return -1000.0 + 10.0 * lon2d + lat2d


def expected(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """``field`` on the (lat, lon) grid with lon taken modulo 360 into [0, 360)."""
    lon2d, lat2d = np.meshgrid(np.mod(lon, 360.0), lat)
    return field(lon2d, lat2d)


def write_grid(path, lon, lat, values, *, var="elevation", lon_name="lon", lat_name="lat",
               lonlat_order=False, dtype="f4", var_attrs=None, lon_attrs=None, lat_attrs=None,
               fill_value=None, extra=None, fmt="NETCDF4"):
    """Write a (lat, lon) grid ``values`` (NaN -> fill) to ``path`` and return the path.

    ``lonlat_order`` stores the variable as (lon, lat). ``var_attrs`` may hold scale_factor /
    add_offset, in which case ``values`` are packed by netCDF4's auto-scaling.
    """
    lon_attrs = {"units": "degrees_east"} if lon_attrs is None else lon_attrs
    lat_attrs = {"units": "degrees_north"} if lat_attrs is None else lat_attrs
    with netCDF4.Dataset(path, "w", format=fmt) as ds:
        ds.createDimension(lat_name, len(lat))
        ds.createDimension(lon_name, len(lon))
        for name, data, attrs in ((lon_name, lon, lon_attrs), (lat_name, lat, lat_attrs)):
            v = ds.createVariable(name, "f8", (name,))
            v.setncatts(attrs)
            v[:] = data
        dims = (lon_name, lat_name) if lonlat_order else (lat_name, lon_name)
        v = ds.createVariable(var, dtype, dims, fill_value=fill_value)
        attrs = dict(var_attrs or {})
        v.setncatts(attrs)
        data = np.asarray(values, dtype=np.float64)
        data = data.T if lonlat_order else data
        v[:] = np.ma.array(np.nan_to_num(data), mask=np.isnan(data))
        if extra:
            extra(ds)
    return pathlib.Path(path)


@pytest.fixture
def grid_1deg():
    """Global 1° grid, lon 0..359, lat -10..10: ``(lon, lat, values)``."""
    lon = np.arange(0.0, 360.0, 1.0)
    lat = np.arange(-10.0, 10.5, 1.0)
    lon2d, lat2d = np.meshgrid(lon, lat)
    return lon, lat, field(lon2d, lat2d)


@pytest.fixture
def small_grid():
    """Regional grid lon -5..5 step 0.5, lat 40..45 step 0.25: ``(lon, lat, values)``."""
    lon = np.linspace(-5.0, 5.0, 21)
    lat = np.linspace(40.0, 45.0, 21)
    lon2d, lat2d = np.meshgrid(lon, lat)
    return lon, lat, -1000.0 + 10.0 * lon2d + lat2d


# --------------------------------------------------------------------------------------------
# variants of files


def test_gebco_like_int16_with_scale_factor_and_fill(tmp_path, small_grid):
    lon, lat, values = small_grid
    values = np.round(values * 2.0) / 2.0  # multiples of the 0.5 m scale factor: exact
    values[3, 4] = np.nan
    path = write_grid(tmp_path / "gebco.nc", lon, lat, values, dtype="i2", fill_value=-32767,
                      var_attrs={"scale_factor": 0.5, "add_offset": -100.0, "units": "m"})
    with netCDF4.Dataset(path) as ds:  # the file really holds packed int16
        ds.set_auto_maskandscale(False)
        assert ds["elevation"].dtype == np.int16
        assert ds["elevation"][3, 4] == -32767
    b = load(path)
    assert b.variable == "elevation"
    assert type(b.elevation) is np.ndarray and b.elevation.dtype == np.float64
    assert np.isnan(b.elevation[3, 4]) and np.isnan(b.elevation).sum() == 1
    np.testing.assert_array_equal(b.elevation, values)
    np.testing.assert_array_equal(b.lon, lon)
    np.testing.assert_array_equal(b.lat, lat)


def test_etopo2022_like_z_with_crs_variable(tmp_path, small_grid):
    lon, lat, values = small_grid

    def add_crs(ds):
        crs = ds.createVariable("crs", "i4")
        crs.grid_mapping_name = "latitude_longitude"

    path = write_grid(tmp_path / "etopo2022.nc", lon, lat, values, var="z",
                      var_attrs={"units": "meters",
                                 "standard_name": "height_above_reference_ellipsoid"},
                      lon_attrs={"standard_name": "longitude", "units": "degrees_east"},
                      lat_attrs={"standard_name": "latitude", "units": "degrees_north"},
                      extra=add_crs)
    b = load(path, (-2.0, 3.0, 41.0, 44.0))
    assert b.variable == "z"
    np.testing.assert_array_equal(b.lon, lon[(lon >= -2) & (lon <= 3)])
    np.testing.assert_array_equal(b.lat, lat[(lat >= 41) & (lat <= 44)])
    np.testing.assert_allclose(b.elevation, -1000.0 + 10.0 * b.lon[None, :] + b.lat[:, None],
                               rtol=0, atol=1e-3)


def test_ferret_like_names_and_fill(tmp_path, small_grid):
    lon, lat, values = small_grid
    values[0, 0] = np.nan
    order = np.argsort(np.mod(lon, 360.0))  # store the grid as 0..5, 355..359.5
    path = write_grid(tmp_path / "ferret.cdf", np.mod(lon, 360.0)[order], lat, values[:, order],
                      var="ROSE", lon_name="ETOPO05_X", lat_name="ETOPO05_Y", fill_value=-1e34,
                      var_attrs={"missing_value": np.float32(-1e34), "units": "meters"},
                      fmt="NETCDF3_CLASSIC")
    # The file is stored 0..360 and starts at 0: the 355..360 part comes after 5 in the file.
    b = load(path, (-5.0, 5.0, 40.0, 45.0))
    assert b.variable == "ROSE"
    np.testing.assert_allclose(b.lon, lon, atol=1e-12)
    assert np.isnan(b.elevation[0, 0]) and np.isnan(b.elevation).sum() == 1
    np.testing.assert_allclose(b.elevation[1:], values[1:], atol=1e-3)


def test_0_360_bbox_crossing_greenwich_is_continuous(tmp_path, grid_1deg):
    lon, lat, values = grid_1deg
    path = write_grid(tmp_path / "global.nc", lon, lat, values)
    b = load(path, (-20.0, 13.0, -5.0, 5.0))
    np.testing.assert_array_equal(b.lon, np.arange(-20.0, 13.5, 1.0))
    np.testing.assert_array_equal(b.lat, np.arange(-5.0, 5.5, 1.0))
    assert np.all(np.diff(b.lon) == 1.0)
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)
    # The same box given in 0..360 form gives the same grid.
    b360 = load(path, (340.0, 373.0, -5.0, 5.0))
    np.testing.assert_array_equal(b360.lon, b.lon)
    np.testing.assert_array_equal(b360.elevation, b.elevation)


def test_bbox_in_0_360_form_without_crossing_is_in_minus180_180(tmp_path, grid_1deg):
    lon, lat, values = grid_1deg
    b = load(write_grid(tmp_path / "g.nc", lon, lat, values), (340.0, 350.0, -5.0, 5.0))
    np.testing.assert_array_equal(b.lon, np.arange(-20.0, -9.5, 1.0))
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)


def test_bbox_crossing_antimeridian_of_minus180_180_file(tmp_path):
    lon = np.arange(-180.0, 180.0, 2.0)
    lat = np.array([-1.0, 0.0, 1.0])
    lon2d, lat2d = np.meshgrid(np.mod(lon, 360.0), lat)
    path = write_grid(tmp_path / "pm180.nc", lon, lat, field(lon2d, lat2d))
    b = load(path, (170.0, 190.0, -1.0, 1.0))
    np.testing.assert_array_equal(b.lon, np.arange(170.0, 190.5, 2.0))
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)
    assert load(path, (-190.0, -170.0, -1.0, 1.0)).bbox == (170.0, 190.0, -1.0, 1.0)


def test_whole_global_file_is_returned_in_minus180_180(tmp_path, grid_1deg):
    lon, lat, values = grid_1deg
    b = load(write_grid(tmp_path / "g.nc", lon, lat, values))
    np.testing.assert_array_equal(b.lon, np.arange(-180.0, 180.0, 1.0))
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)


def test_repeated_seam_column_is_dropped(tmp_path):
    lon = np.arange(-180.0, 180.5, 10.0)  # both -180 and 180: the same meridian twice
    lat = np.array([0.0, 1.0])
    lon2d, lat2d = np.meshgrid(np.mod(lon, 360.0), lat)
    path = write_grid(tmp_path / "dup.nc", lon, lat, field(lon2d, lat2d))
    whole = load(path)
    np.testing.assert_array_equal(whole.lon, np.arange(-180.0, 180.0, 10.0))
    across = load(path, (170.0, 200.0, 0.0, 1.0))
    np.testing.assert_array_equal(across.lon, [170.0, 180.0, 190.0, 200.0])
    np.testing.assert_allclose(across.elevation, expected(across.lon, across.lat), atol=1e-3)


def test_regional_file_crossing_antimeridian_stays_continuous(tmp_path):
    lon = np.arange(100.0, 200.5, 5.0)  # a Pacific grid stored 100..200
    lat = np.array([0.0, 1.0])
    lon2d, lat2d = np.meshgrid(lon, lat)
    b = load(write_grid(tmp_path / "pacific.nc", lon, lat, field(lon2d, lat2d)))
    np.testing.assert_array_equal(b.lon, lon)


def test_rolled_longitudes_are_unwrapped(tmp_path):
    lon = np.array([350.0, 355.0, 0.0, 5.0, 10.0])  # stored -10..10 but in 0..360 values
    lat = np.array([0.0, 1.0])
    lon2d, lat2d = np.meshgrid(lon, lat)
    b = load(write_grid(tmp_path / "rolled.nc", lon, lat, field(lon2d, lat2d)))
    np.testing.assert_array_equal(b.lon, [-10.0, -5.0, 0.0, 5.0, 10.0])
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)


def test_descending_latitude_is_flipped(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "desc.nc", lon, lat[::-1], values[::-1])
    b = load(path, (-1.0, 1.0, 41.0, 43.0))
    assert np.all(np.diff(b.lat) > 0)
    np.testing.assert_array_equal(b.lat, lat[(lat >= 41) & (lat <= 43)])
    np.testing.assert_allclose(b.elevation, -1000.0 + 10.0 * b.lon[None, :] + b.lat[:, None],
                               atol=1e-3)


def test_descending_longitude_is_flipped(tmp_path, small_grid):
    lon, lat, values = small_grid
    b = load(write_grid(tmp_path / "desc_lon.nc", lon[::-1], lat, values[:, ::-1]))
    np.testing.assert_array_equal(b.lon, lon)
    np.testing.assert_allclose(b.elevation, values, atol=1e-3)


def test_lon_lat_dimension_order_is_transposed(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "lonlat.nc", lon, lat, values, lonlat_order=True)
    with netCDF4.Dataset(path) as ds:
        assert ds["elevation"].dimensions == ("lon", "lat")
    b = load(path, (0.0, 5.0, 40.0, 42.0))
    assert b.shape == (9, 11)
    np.testing.assert_allclose(b.elevation, -1000.0 + 10.0 * b.lon[None, :] + b.lat[:, None],
                               atol=1e-3)


@pytest.mark.parametrize("attrs", [{"positive": "down"}, {"positive": "Down"}, {"positive": "DOWN"},
                                   {"standard_name": "sea_floor_depth_below_geoid"}])
def test_depth_positive_down_from_file_attributes(tmp_path, small_grid, attrs):
    lon, lat, values = small_grid
    depth = -values  # positive down
    b = load(write_grid(tmp_path / "depth.nc", lon, lat, depth, var="depth", var_attrs=attrs))
    np.testing.assert_allclose(b.elevation, values, atol=1e-3)
    # Agreeing with the file is fine; contradicting it is refused (it would mesh the land).
    np.testing.assert_allclose(load(tmp_path / "depth.nc", positive="down").elevation, values,
                               atol=1e-3)
    with pytest.raises(BathymetryError, match=r"depth\.nc.*--positive up contradicts.*'depth'"):
        load(tmp_path / "depth.nc", positive="up")


@pytest.mark.parametrize("attrs", [{"positive": "up"}, {"positive": "Up"}, {"standard_name": "altitude"}])
def test_positive_down_on_a_positive_up_file_is_refused(tmp_path, small_grid, attrs):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "up.nc", lon, lat, values, var_attrs={"units": "m", **attrs})
    message = _refused(BathymetryError, "up.nc", path, positive="down")
    said = (attrs.get("positive") or attrs["standard_name"]).lower()  # CF: case-insensitive
    assert f'"{said}"' in message.lower() and "positive up" in message


def test_non_length_units_are_refused(tmp_path, small_grid):
    lon, lat, values = small_grid

    def add_sst(ds):
        v = ds.createVariable("sst", "f4", ("lat", "lon"))
        v.units = "K"
        v[:] = values + 1300.0

    path = write_grid(tmp_path / "ocean.nc", lon, lat, values / 100.0, var="temperature",
                      var_attrs={"units": "degC"}, extra=add_sst)
    msg = _refused(ReadError, "ocean.nc", path)
    assert "--variable NAME" in msg and "temperature is in 'degC'" in msg and "sst is in 'K'" in msg
    with pytest.raises(ReadError, match=r"'sst' is in 'K', not a length"):
        load(path, variable="sst")


def test_a_single_grid_in_degrees_celsius_is_not_taken(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "t.nc", lon, lat, values, var="t", var_attrs={"units": "degC"})
    with pytest.raises(ReadError, match="no elevation/depth variable.*t is in 'degC'"):
        load(path)


def test_depth_is_chosen_among_non_length_grids(tmp_path, small_grid):
    lon, lat, values = small_grid

    def add_temperature(ds):
        v = ds.createVariable("temperature", "f4", ("lat", "lon"))
        v.units = "degC"
        v[:] = np.full(values.shape, 12.0)

    path = write_grid(tmp_path / "both.nc", lon, lat, -values, var="h",
                      var_attrs={"units": "metres", "positive": "down"}, extra=add_temperature)
    b = load(path)
    assert b.variable == "h"
    np.testing.assert_allclose(b.elevation, values, atol=1e-3)


def test_depth_positive_down_from_argument(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "bathy.nc", lon, lat, -values, var="bathymetry")
    np.testing.assert_allclose(load(path, positive="down").elevation, values, atol=1e-3)
    np.testing.assert_allclose(load(path, positive="DOWN").elevation, values, atol=1e-3)
    np.testing.assert_allclose(load(path).elevation, -values, atol=1e-3)  # no hint: up


def test_zero_depth_gives_positive_zero(tmp_path):
    lon, lat = np.array([0.0, 1.0]), np.array([0.0, 1.0])
    path = write_grid(tmp_path / "zero.nc", lon, lat, np.zeros((2, 2)), var="depth",
                      var_attrs={"positive": "down"})
    assert not np.any(np.signbit(load(path).elevation))


def test_nan_values_without_fill_attribute_become_nan(tmp_path, small_grid):
    lon, lat, values = small_grid
    values[2:4, 5] = np.nan
    b = load(write_grid(tmp_path / "nan.nc", lon, lat, values, dtype="f8"))
    assert np.isnan(b.elevation).sum() == 2
    assert np.isnan(b.elevation[2:4, 5]).all()
    np.testing.assert_array_equal(b.elevation[~np.isnan(b.elevation)],
                                  values[~np.isnan(values)])


def test_kilometre_units_are_converted(tmp_path, small_grid):
    lon, lat, values = small_grid
    b = load(write_grid(tmp_path / "km.nc", lon, lat, values / 1000.0, dtype="f8",
                        var_attrs={"units": "km"}))
    np.testing.assert_allclose(b.elevation, values, rtol=1e-12)


def test_gdal_band1_with_extra_size1_dimension(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = tmp_path / "band1.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", 1)
        ds.createDimension("y", lat.size)
        ds.createDimension("x", lon.size)
        ds.createVariable("x", "f8", ("x",), fill_value=False)[:] = lon
        ds.createVariable("y", "f8", ("y",), fill_value=False)[:] = lat
        ds["x"].axis, ds["y"].axis = "X", "Y"
        ds.createVariable("Band1", "f4", ("time", "y", "x"))[:] = values[None]
    b = load(path)
    assert b.variable == "Band1"
    np.testing.assert_allclose(b.elevation, values, atol=1e-3)


def test_single_2d_variable_with_unknown_name_is_used(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "odd.nc", lon, lat, values, var="relief_v3",
                      lon_attrs={"units": "degree_east"}, lat_attrs={"units": "degree_N"})
    assert load(path).variable == "relief_v3"


def test_standard_name_finds_the_variable_among_several(tmp_path, small_grid):
    lon, lat, values = small_grid

    def add_other(ds):
        ds.createVariable("quality", "i1", ("lat", "lon"))[:] = 1

    path = write_grid(tmp_path / "sn.nc", lon, lat, values, var="grid_a",
                      var_attrs={"standard_name": "altitude"}, extra=add_other)
    b = load(path)
    assert b.variable == "grid_a"
    np.testing.assert_allclose(b.elevation, values, atol=1e-3)
    assert load(path, variable="quality").variable == "quality"


def test_projected_metre_coordinates_are_not_taken_for_lon_lat(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "utm.nc", lon * 1e5, lat * 1e5, values, lon_name="x",
                      lat_name="y", lon_attrs={"units": "m"}, lat_attrs={"units": "m"})
    with pytest.raises(ReadError, match="utm.nc.*lon/lat"):
        load(path)


def test_only_the_window_is_read(tmp_path, grid_1deg, monkeypatch):
    lon, lat, values = grid_1deg
    path = write_grid(tmp_path / "g.nc", lon, lat, values)
    reads = []
    real = bm.read_grid

    def spy(*args):
        block = real(*args)
        reads.append(block.shape)
        return block

    monkeypatch.setattr(bm, "read_grid", spy)
    load(path, (-20.0, 13.0, -5.0, 5.0))
    # the data only (the coordinates are read by ncfind): two slices either side of 0°E, 20 + 14
    # columns
    assert reads == [(11, 20), (11, 14)]


# --------------------------------------------------------------------------------------------
# Bathymetry value and subset


@pytest.fixture
def bathy(small_grid):
    lon, lat, values = small_grid
    return Bathymetry(lon, lat, values, "synthetic", "elevation")


def test_bathymetry_properties(bathy):
    assert bathy.shape == (21, 21)
    assert bathy.bbox == (-5.0, 5.0, 40.0, 45.0)
    assert all(type(v) is float for v in bathy.bbox)
    with pytest.raises(AttributeError):
        bathy.source = "other"  # frozen


def test_bathymetry_rejects_inconsistent_arrays():
    lon, lat = np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0])
    with pytest.raises(ParameterError, match="shape"):
        Bathymetry(lon, lat, np.zeros((3, 2)), "s", "v")
    with pytest.raises(ParameterError, match="increasing"):
        Bathymetry(lon[::-1], lat, np.zeros((2, 3)), "s", "v")
    with pytest.raises(ParameterError, match=">= 2"):
        Bathymetry(lon, lat[:1], np.zeros((1, 3)), "s", "v")


def test_subset_is_inclusive_and_tolerant_to_float_noise(bathy):
    s = bathy.subset((-1.0 + 1e-12, 2.0 - 1e-12, 41.0 + 1e-12, 42.0 - 1e-12))
    np.testing.assert_array_equal(s.lon, [-1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_array_equal(s.lat, [41.0, 41.25, 41.5, 41.75, 42.0])
    np.testing.assert_array_equal(s.elevation, bathy.elevation[4:9, 8:15])
    assert (s.source, s.variable) == (bathy.source, bathy.variable)


def test_subset_returns_copies(bathy):
    s = bathy.subset((-1.0, 1.0, 41.0, 42.0))
    s.elevation[:] = 0.0
    assert bathy.elevation.min() < -1000.0


def test_subset_accepts_0_360_longitudes(bathy):
    s = bathy.subset((356.0, 358.0, 40.0, 45.0))
    np.testing.assert_array_equal(s.lon, [-4.0, -3.5, -3.0, -2.5, -2.0])


def test_subset_outside_grid_raises(bathy):
    with pytest.raises(BathymetryError, match="synthetic.*outside"):
        bathy.subset((10.0, 20.0, 40.0, 45.0))
    # a bbox between the nodes is inside the grid: said so, with the spacing (issue 27)
    with pytest.raises(BathymetryError, match=r"synthetic: .* holds 21 × 0 nodes .*0\.5° apart"
                                              r".*at least 2 × 2 nodes; widen it"):
        bathy.subset((0.1, 0.2, 40.0, 45.0))  # no node in between
    with pytest.raises(BathymetryError, match="synthetic: .* holds 21 × 1 nodes"):
        bathy.subset((0.1, 0.6, 40.0, 45.0))  # a single column (0.5)


def test_subset_of_seam_crossing_grid_is_continuous(tmp_path, grid_1deg):
    lon, lat, values = grid_1deg
    whole = load(write_grid(tmp_path / "g.nc", lon, lat, values))
    s = whole.subset((170.0, 190.0, 0.0, 2.0))
    np.testing.assert_array_equal(s.lon, np.arange(170.0, 190.5, 1.0))
    np.testing.assert_allclose(s.elevation, expected(s.lon, s.lat), atol=1e-3)


@pytest.mark.parametrize("bbox", [(13.0, -20.0, 43.0, 63.0), (0.0, 0.0, 43.0, 63.0),
                                  (-20.0, 13.0, 63.0, 43.0), (-20.0, 13.0, 43.0),
                                  (-20.0, 13.0, 43.0, math.nan), (-20.0, 13.0, -95.0, 0.0),
                                  (-200.0, 200.0, 0.0, 1.0), "west,east"])
def test_bad_bbox_raises_parameter_error(tmp_path, bathy, small_grid, bbox):
    with pytest.raises(ParameterError):
        bathy.subset(bbox)
    lon, lat, values = small_grid
    with pytest.raises(ParameterError):
        load(write_grid(tmp_path / "g.nc", lon, lat, values), bbox)


def test_bad_positive_raises_parameter_error(tmp_path, small_grid):
    lon, lat, values = small_grid
    with pytest.raises(ParameterError, match="positive"):
        load(write_grid(tmp_path / "g.nc", lon, lat, values), positive="sideways")


def test_describe(small_grid):
    lon, lat, values = small_grid
    values = values.copy()
    values[0, 0] = np.nan
    values[-1, -1] = 25.0  # one land node
    d = describe(Bathymetry(lon, lat, values, "synthetic", "elevation"))
    assert d["shape"] == (21, 21)
    assert d["bbox"] == (-5.0, 5.0, 40.0, 45.0)
    assert d["resolution_deg"] == pytest.approx((0.5, 0.25))
    assert d["elevation_min"] == pytest.approx(-1050.0 + 40.25)
    assert d["elevation_max"] == 25.0
    assert d["nan_count"] == 1
    assert d["sea_fraction"] == pytest.approx(439 / 440)
    assert (d["source"], d["variable"]) == ("synthetic", "elevation")


def test_describe_all_nan():
    b = Bathymetry([0.0, 1.0], [0.0, 1.0], np.full((2, 2), np.nan), "s", "v")
    d = describe(b)
    assert d["nan_count"] == 4 and math.isnan(d["elevation_min"]) and math.isnan(d["sea_fraction"])


# --------------------------------------------------------------------------------------------
# errors: class and a one-line message naming the file


def _refused(error, name: str, *args, **kwargs) -> str:
    """``load(*args, **kwargs)``'s message, checked to be one line of class ``error`` naming
    ``name``."""
    with pytest.raises(error) as exc_info:
        load(*args, **kwargs)
    message = str(exc_info.value)
    assert name in message
    assert "\n" not in message
    return message


def test_missing_file(tmp_path):
    message = _refused(ReadError, "nowhere.nc", tmp_path / "nowhere.nc")
    assert "not found" in message


def test_directory_is_not_a_file(tmp_path):
    _refused(ReadError, str(tmp_path), tmp_path)


def test_text_file_is_not_netcdf(tmp_path):
    path = tmp_path / "notes.txt"
    path.write_text("lon lat z\n0 0 -10\n")
    message = _refused(ReadError, "notes.txt", path)
    assert "netCDF" in message


def test_no_elevation_variable_lists_variables(tmp_path, small_grid):
    lon, lat, values = small_grid

    def add_other(ds):
        ds.createVariable("v_wind", "f4", ("lat", "lon"))[:] = values

    path = write_grid(tmp_path / "winds.nc", lon, lat, values, var="u_wind", extra=add_other)
    message = _refused(ReadError, "winds.nc", path)
    assert "u_wind" in message and "v_wind" in message


def test_only_1d_variables(tmp_path):
    path = tmp_path / "profile.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("z", 3)
        ds.createVariable("temperature", "f4", ("z",))[:] = [1, 2, 3]
    with pytest.raises(ReadError, match="profile.nc.*temperature"):
        load(path)


def test_named_variable_missing(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "g.nc", lon, lat, values)
    with pytest.raises(ReadError, match=r"g\.nc.*'topo'.*elevation"):
        load(path, variable="topo")
    with pytest.raises(ReadError, match=r"g\.nc.*1-D"):
        load(path, variable="lon")


def test_no_lon_lat_coordinates(tmp_path):
    path = tmp_path / "nocoords.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("row", 3)
        ds.createDimension("col", 4)
        ds.createVariable("elevation", "f4", ("row", "col"))[:] = np.zeros((3, 4))
    message = _refused(ReadError, "nocoords.nc", path)
    assert "lon/lat" in message


def test_extra_dimension_of_size_more_than_one(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = tmp_path / "time.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("time", 2)
        ds.createDimension("lat", lat.size)
        ds.createDimension("lon", lon.size)
        ds.createVariable("lon", "f8", ("lon",))[:] = lon
        ds.createVariable("lat", "f8", ("lat",))[:] = lat
        ds.createVariable("elevation", "f4", ("time", "lat", "lon"))[:] = np.stack([values] * 2)
    with pytest.raises(ReadError, match="time.nc.*'time' of size 2"):
        load(path)


def test_non_monotonic_coordinate(tmp_path, small_grid):
    lon, lat, values = small_grid
    lat = lat.copy()
    lat[[3, 4]] = lat[[4, 3]]
    with pytest.raises(ReadError, match="zigzag.nc.*'lat'.*monotonic"):
        load(write_grid(tmp_path / "zigzag.nc", lon, lat, values))


def test_bbox_outside_grid(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "regional.nc", lon, lat, values)
    _refused(BathymetryError, "regional.nc", path, (20.0, 30.0, 40.0, 45.0))
    with pytest.raises(BathymetryError, match="regional.nc"):
        load(path, (-5.0, 5.0, 50.0, 60.0))


def test_bbox_partly_outside_grid_gives_the_overlap_with_a_warning(tmp_path, small_grid):
    from meshviz.core.errors import MeshvizWarning

    lon, lat, values = small_grid
    path = write_grid(tmp_path / "regional.nc", lon, lat, values)
    with pytest.warns(MeshvizWarning) as record:
        b = load(path, (0.0, 30.0, 44.0, 60.0))
    assert b.bbox == (0.0, 5.0, 44.0, 45.0)
    (w,) = record
    assert str(w.message) == (f"{path}: the bbox W 0° E 30° S 44° N 60° reaches beyond the grid "
                              "(east, north); using the grid inside it: W 0° E 5° S 44° N 45°")


def test_bbox_inside_grid_gives_no_warning(tmp_path, small_grid):
    import warnings

    lon, lat, values = small_grid
    path = write_grid(tmp_path / "regional.nc", lon, lat, values)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # edges between nodes (4.9 is inside the last cell): not a clip
        assert load(path, (-4.9, 4.9, 40.1, 44.9)).bbox == (-4.5, 4.5, 40.25, 44.75)


def test_format_bbox():
    assert bm.format_bbox((-20, 13, 43, 63)) == "W -20° E 13° S 43° N 63°"
    assert bm.format_bbox((-19.996850000001, 12.9, 43, 63.0)) == "W -19.9969° E 12.9° S 43° N 63°"
    assert bm.format_bbox((166021.4, 833978.6, 0, 9329005.2), "m") == \
        "W 166021 m E 833979 m S 0 m N 9329005 m"


def test_all_nan_window(tmp_path, small_grid):
    lon, lat, values = small_grid
    values = values.copy()
    values[:, :10] = np.nan  # the western half is missing
    path = write_grid(tmp_path / "holes.nc", lon, lat, values, fill_value=-9999.0)
    _refused(BathymetryError, "holes.nc", path, (-5.0, -1.0, 40.0, 45.0))
    assert load(path, (-5.0, 5.0, 40.0, 45.0)).shape == (21, 21)  # partly missing is fine


def test_errors_are_meshviz_errors():
    assert issubclass(ReadError, MeshvizError) and issubclass(BathymetryError, MeshvizError)


# --------------------------------------------------------------------------------------------
# the bundled asset


@pytest.fixture(scope="module")
def asset():
    return load(default_asset_path())


def test_default_asset_is_package_data():
    import meshviz.data

    path = default_asset_path()
    assert path.name == "etopo5_nw_europe.nc"
    assert path.parent == pathlib.Path(meshviz.data.__file__).parent
    assert path.is_file() and path.stat().st_size < 1_000_000
    assert bm.is_default_asset(path) and not bm.is_default_asset(path.parent / "other.nc")


def test_default_asset_missing_raises(monkeypatch):
    monkeypatch.setattr(bm, "ASSET_NAME", "absent.nc")
    with pytest.raises(ReadError, match="absent.nc.*reinstall meshviz"):
        default_asset_path()


def test_asset_grid(asset):
    assert asset.shape == (241, 396)  # the paper's 396 x 241 points
    assert asset.variable == "elevation"
    west, east, south, north = asset.bbox
    assert west == pytest.approx(-20.0, abs=0.01) and east == pytest.approx(13.0, abs=0.1)
    assert (south, north) == (43.0, 63.0)
    assert -20.0 <= west and east <= 13.0  # nodes inside the paper's box only
    assert np.all(np.diff(asset.lon) > 0) and np.all(np.diff(asset.lat) > 0)
    np.testing.assert_allclose(np.diff(asset.lat), 1.0 / 12.0, rtol=1e-9)


def test_asset_values(asset):
    d = describe(asset)
    assert d["nan_count"] == 0
    assert d["elevation_min"] < -4000.0 and d["elevation_max"] > 1000.0
    assert 0.5 < d["sea_fraction"] < 0.8
    assert np.array_equal(asset.elevation, np.round(asset.elevation))  # whole metres
    # Spot checks: the North Sea is shallow, the Alps (45-47N, 6-13E) are high.
    north_sea = asset.subset((2.0, 4.0, 54.0, 56.0)).elevation
    assert -100.0 < north_sea.min() and north_sea.max() < 0.0
    assert asset.subset((6.0, 13.0, 45.0, 47.0)).elevation.max() > 2500.0


def test_asset_metadata():
    with netCDF4.Dataset(default_asset_path()) as ds:
        assert "public domain" in ds.license
        assert "88-MGG-02" in ds.references and "Legrand" in ds.references
        assert ds.title and ds.source and ds.history
        elev = ds["elevation"]
        assert elev.dtype == np.int16
        assert (elev.units, elev.positive, elev.standard_name) == ("m", "up", "altitude")
        assert ds["lon"].units == "degrees_east" and ds["lat"].units == "degrees_north"


@pytest.mark.skipif(not FERRET_ETOPO5.is_file(), reason="ferret-datasets not installed")
def test_ferret_etopo5_subset_equals_asset(asset):
    full = load(FERRET_ETOPO5, PAPER_BBOX)
    assert full.variable == "ROSE"
    assert full.shape == (241, 396)
    np.testing.assert_array_equal(full.lon, asset.lon)
    np.testing.assert_array_equal(full.lat, asset.lat)
    np.testing.assert_array_equal(full.elevation, asset.elevation)


@pytest.mark.skipif(not FERRET_ETOPO5.is_file(), reason="ferret-datasets not installed")
def test_cut_script_reproduces_asset(tmp_path):
    import importlib.util

    script = pathlib.Path(bm.__file__).resolve().parents[3] / "assets" / "cut_etopo5.py"
    spec = importlib.util.spec_from_file_location("cut_etopo5", script)
    cut = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cut)
    output = tmp_path / "cut.nc"
    assert cut.main([str(FERRET_ETOPO5), "--output", str(output)]) == 0
    again, asset = load(output), load(default_asset_path())
    np.testing.assert_array_equal(again.elevation, asset.elevation)
    np.testing.assert_array_equal(again.lon, asset.lon)


# --------------------------------------------------------------------------------------------
# real-world files (issue 18): boxes across 180°, undeclared fill values, uneven spacing


def _pacific_0_360(tmp_path):
    """A 0..360 grid at 0.5° (lat -2..2) whose value names its node, stored 0, 0.5, ... 359.5."""
    lon = np.arange(0.0, 360.0, 0.5)
    lat = np.arange(-2.0, 2.25, 0.5)
    lon2d, lat2d = np.meshgrid(lon, lat)
    return write_grid(tmp_path / "pacific360.nc", lon, lat, field(lon2d, lat2d))


@pytest.mark.parametrize("east", [-175.0, 185.0])
def test_bbox_across_the_antimeridian_both_spellings(tmp_path, east):
    b = load(_pacific_0_360(tmp_path), (175.0, east, -1.0, 1.0))
    # continuous 175..185, not wrapped to -180..180, and the values those of 175..180, 180..185
    np.testing.assert_array_equal(b.lon, np.arange(175.0, 185.25, 0.5))
    assert np.all(np.diff(b.lon) == 0.5)
    np.testing.assert_allclose(b.elevation, expected(b.lon, b.lat), atol=1e-3)


def test_swapped_bbox_edges_are_refused_with_the_spelling_of_a_box_across_180(tmp_path):
    with pytest.raises(ParameterError, match=r"swap them, or write a box across 180° as "
                                             r"175 -175 or 175 185"):
        load(_pacific_0_360(tmp_path), (13.0, -20.0, -1.0, 1.0))


def test_undeclared_fill_values_and_impossible_depths_become_missing(tmp_path, small_grid):
    """No _FillValue: -1e30 in the sea, +1e30 on land, a 15 km 'depth' and a 9.5 km 'peak'."""
    import warnings

    from meshviz.core.errors import MeshvizWarning

    lon, lat, values = small_grid
    values = values.copy()
    values[2:5, 3:6] = -1e30      # 9 nodes, lon -3.5..-2.5, lat 40.5..41
    values[10, 18:20] = 1e30      # 2 nodes on land, lon 4..4.5
    values[15, 1] = -15_000.0     # deeper than the Challenger Deep
    values[16, 2] = 9_500.0       # higher than Everest
    path = write_grid(tmp_path / "fills.nc", lon, lat, values)
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        b = load(path)
    msgs = [str(w.message) for w in record if issubclass(w.category, MeshvizWarning)]
    assert len(msgs) == 1, msgs  # one warning for all of them
    (msg,) = msgs
    assert msg.startswith(f"{path}: 13 nodes of 'elevation' hold implausible values, taken as "
                          "missing data")
    assert "11 of magnitude ≥ 1e20 (-1e+30, 1e+30: fill values the file does not declare)" in msg
    assert "1 deeper than 11,000 m (down to 15,000 m)" in msg
    assert "1 higher than 9,000 m (up to 9,500 m)" in msg
    # the box of the 13 nodes, computed here from the indices set above
    assert msg.endswith(f"within W {lon[1]:g}° E {lon[19]:g}° S {lat[2]:g}° N {lat[16]:g}°")
    bad = np.zeros(values.shape, bool)
    bad[2:5, 3:6] = bad[10, 18:20] = bad[15, 1] = bad[16, 2] = True
    np.testing.assert_array_equal(np.isnan(b.elevation), bad)
    np.testing.assert_allclose(b.elevation[~bad], values[~bad], atol=1e-3)


def test_only_fill_values_says_so(tmp_path, small_grid):
    lon, lat, values = small_grid
    path = write_grid(tmp_path / "allfill.nc", lon, lat, np.full_like(values, -1e30))
    with pytest.warns(Warning), pytest.raises(BathymetryError) as exc_info:
        load(path)
    assert str(exc_info.value) == (f"{path}: variable 'elevation' has only missing values inside "
                                   "the whole grid (441 of them implausible values taken as "
                                   "missing)")


def test_uneven_spacing_is_not_taken_for_a_clipped_bbox(tmp_path):
    import warnings

    # 0.5° spacing in the west, 2° in the east: the bbox ends 1° past a node, well inside the
    # grid (the next node is at 8°E), which a median spacing (0.5°) took for a clip
    lon = np.concatenate([np.arange(-10.0, 0.0, 0.5), np.arange(0.0, 10.5, 2.0)])
    lat = np.linspace(40.0, 45.0, 11)
    lon2d, lat2d = np.meshgrid(lon, lat)
    path = write_grid(tmp_path / "uneven.nc", lon, lat, field(lon2d, lat2d))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load(path, (-5.0, 7.0, 40.0, 45.0)).bbox == (-5.0, 6.0, 40.0, 45.0)
    from meshviz.core.errors import MeshvizWarning

    with pytest.warns(MeshvizWarning, match=r"reaches beyond the grid \(east\)"):
        load(path, (-5.0, 13.0, 40.0, 45.0))  # 3° past the last node, whose spacing is 2°
