"""A grid regular in a projected CRS (meshviz.core.inputs.survey), read onto lon/lat.

Every survey here is written by hand with netCDF4 (not by meshviz's own writer, except where
the writer is what is checked) and read back; the reference is pyproj's transformer and
geodesic (not meshviz's), and a plane in x, y, which bilinear resampling reproduces exactly.
"""

from __future__ import annotations

import math

import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.core.errors import BathymetryError, ReadError
from meshviz.core.inputs.survey import is_projected, load_projected, write_projected

UTM29 = pyproj.CRS.from_epsg(32629)
GEOD = pyproj.Geod(ellps="WGS84")
X0, Y0 = 640_000.0, 6_250_000.0  # UTM 29N metres: west of Mull, 56.4°N 6.7°W


def plane(x, y):
    """Elevation, m: 100 m deep at (X0, Y0), 1 m deeper per km east and 3 m per km north."""
    return -(100.0 + 1e-3 * (x - X0) + 3e-3 * (y - Y0))


def write_survey(path, x, y, elevation, *, unit="m", north_up=True, x_descending=False,
                 positive="down", dims=("y", "x")):
    """A GDAL-style netCDF survey written with netCDF4 alone: coordinates ``x``, ``y`` in metres
    converted to ``unit`` ("m" or a km spelling), ``Band1`` depths (positive down) or heights,
    rows north-up or south-up, columns east- or west-going, dimensions in ``dims`` order."""
    factor = 1.0 if unit == "m" else 1e-3
    xs = x[::-1] if x_descending else x
    ys = y[::-1] if north_up else y
    z = np.asarray(elevation, float)
    z = z[::-1] if north_up else z
    z = z[:, ::-1] if x_descending else z
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("x", x.size)
        ds.createDimension("y", y.size)
        vx = ds.createVariable("x", "f8", ("x",))
        vx[:], vx.units, vx.standard_name = xs * factor, unit, "projection_x_coordinate"
        vy = ds.createVariable("y", "f8", ("y",))
        vy[:], vy.units, vy.standard_name = ys * factor, unit, "projection_y_coordinate"
        gm = ds.createVariable("transverse_mercator", "i4")
        gm.spatial_ref = UTM29.to_wkt()
        band = ds.createVariable("Band1", "f8", dims)
        values = -z if positive == "down" else z
        band[:] = values if dims == ("y", "x") else values.T
        band.units, band.positive, band.grid_mapping = "m", positive, "transverse_mercator"
    return path


def _axes(dx=250.0, dy=250.0, nx=41, ny=33):
    return X0 + dx * np.arange(nx), Y0 + dy * np.arange(ny)


def _resampled_against_plane(b, x, y, margin=1.0):
    """The survey's lon/lat nodes inside its footprint (projected back with pyproj), the
    elevation read there and the plane's own value."""
    lon, lat = np.meshgrid(b.lon, b.lat)
    px, py = pyproj.Transformer.from_crs(4326, UTM29, always_xy=True).transform(lon, lat)
    inside = (px > x[0] + margin) & (px < x[-1] - margin) & (py > y[0] + margin) & (py < y[-1] - margin)
    return inside, b.elevation, plane(px, py)


@pytest.mark.parametrize("unit", ["km", "kilometres", "kilometer"])
def test_coordinates_in_km_are_placed_in_metres(tmp_path, unit):
    x, y = _axes()
    X, Y = np.meshgrid(x, y)
    path = write_survey(tmp_path / "km.nc", x, y, plane(X, Y), unit=unit)
    b, crs, spacing = load_projected(path)
    assert crs.to_epsg() == 32629 and spacing == pytest.approx((250.0, 250.0))
    # the footprint is where pyproj puts the survey's corners in metres
    lon, lat = pyproj.Transformer.from_crs(UTM29, 4326, always_xy=True).transform(
        [x[0], x[-1], x[0], x[-1]], [y[0], y[0], y[-1], y[-1]])
    assert b.bbox[0] == pytest.approx(min(lon), abs=1e-6) and b.bbox[1] == pytest.approx(max(lon), abs=3e-3)
    assert b.bbox[2] == pytest.approx(min(lat), abs=1e-6) and b.bbox[3] == pytest.approx(max(lat), abs=3e-3)
    inside, got, want = _resampled_against_plane(b, x, y)
    assert inside.sum() > 500
    np.testing.assert_allclose(got[inside], want[inside], atol=1e-6)


@pytest.mark.parametrize("north_up, x_descending, dims", [(True, False, ("y", "x")), (False, False, ("y", "x")),
                                                          (True, True, ("y", "x")), (False, True, ("x", "y"))])
def test_any_row_and_column_order_reads_the_same_plane(tmp_path, north_up, x_descending, dims):
    x, y = _axes(nx=31, ny=27)
    X, Y = np.meshgrid(x, y)
    path = write_survey(tmp_path / "s.nc", x, y, plane(X, Y), north_up=north_up,
                        x_descending=x_descending, dims=dims)
    b, _, _ = load_projected(path)
    inside, got, want = _resampled_against_plane(b, x, y)
    assert inside.sum() > 300
    # the plane rises 3 m per km north and 1 m per km east: a flip or a transpose shows
    np.testing.assert_allclose(got[inside], want[inside], atol=1e-6)


def test_depths_in_km(tmp_path):
    x, y = _axes(nx=21, ny=21)
    X, Y = np.meshgrid(x, y)
    path = write_survey(tmp_path / "kmz.nc", x, y, plane(X, Y))
    with netCDF4.Dataset(path, "a") as ds:
        ds["Band1"][:] = ds["Band1"][:] / 1000.0
        ds["Band1"].units = "km"
    b, _, _ = load_projected(path)
    inside, got, want = _resampled_against_plane(b, x, y)
    np.testing.assert_allclose(got[inside], want[inside], atol=1e-6)


@pytest.mark.parametrize("how", ["axis", "standard_name", "name"])
def test_the_axes_are_found_by_attribute_or_name(tmp_path, how):
    """Coordinates called ``xc`` / ``yc`` known by their ``axis`` or ``standard_name``, or
    named ``easting`` / ``northing``; the CRS by CF grid-mapping parameters instead of WKT."""
    x, y = _axes(nx=15, ny=11)
    X, Y = np.meshgrid(x, y)
    names = ("easting", "northing") if how == "name" else ("xc", "yc")
    path = tmp_path / "s.nc"
    with netCDF4.Dataset(path, "w") as ds:
        for (dim, values, axis, sn) in ((names[0], x, "X", "projection_x_coordinate"),
                                        (names[1], y, "Y", "projection_y_coordinate")):
            ds.createDimension(dim, values.size)
            v = ds.createVariable(dim, "f8", (dim,))
            v[:], v.units = values, "m"
            if how == "axis":
                v.axis = axis
            elif how == "standard_name":
                v.standard_name = sn
        gm = ds.createVariable("crs", "i4")
        gm.setncatts(UTM29.to_cf())  # no WKT: the CF parameters alone
        for k in ("crs_wkt", "spatial_ref"):
            if k in gm.ncattrs():
                gm.delncattr(k)
        band = ds.createVariable("depth", "f8", (names[1], names[0]))
        band[:] = -plane(X, Y)
        band.units, band.positive, band.grid_mapping = "m", "down", "crs"
    assert is_projected(path)
    b, crs, _ = load_projected(path)
    assert crs.to_epsg() == 32629
    inside, got, want = _resampled_against_plane(b, x, y)
    np.testing.assert_allclose(got[inside], want[inside], atol=1e-6)


def test_heights_and_depths(tmp_path):
    x, y = _axes(nx=21, ny=21)
    X, Y = np.meshgrid(x, y)
    up = write_survey(tmp_path / "up.nc", x, y, plane(X, Y), positive="up")
    down = write_survey(tmp_path / "down.nc", x, y, plane(X, Y), positive="down")
    for path in (up, down):
        b, _, _ = load_projected(path)
        inside, got, want = _resampled_against_plane(b, x, y)
        np.testing.assert_allclose(got[inside], want[inside], atol=1e-6)
        assert np.nanmax(got) < 0  # the sea, whichever way the file stores it


def test_spacing_is_east_then_north_and_the_finer_one_is_kept(tmp_path):
    """dx = 200 m, dy = 500 m: the spacing comes back (200, 500), and the lon/lat grid keeps the
    200 m along both axes (north–south by pyproj's geodesic, east–west at the latitude nearest
    the equator, where a degree of longitude is widest)."""
    x, y = _axes(dx=200.0, dy=500.0, nx=51, ny=21)
    X, Y = np.meshgrid(x, y)
    path = write_survey(tmp_path / "s.nc", x, y, plane(X, Y))
    b, _, spacing = load_projected(path)
    assert spacing == (200.0, 500.0)
    _, _, ns = GEOD.inv(b.lon[0], b.lat[0], b.lon[0], b.lat[1])
    _, _, ew = GEOD.inv(b.lon[0], b.lat[0], b.lon[1], b.lat[0])
    assert ns == pytest.approx(200.0, rel=1e-4) and ew == pytest.approx(200.0, rel=1e-4)
    # and what the run reports about it, in the same order
    from meshviz.core.inputs.mosaic import describe_source, load_source

    src = load_source(path)
    assert src.spacing_m == (200.0, 500.0) and src.cell_m == 500.0
    row = describe_source(src, 0, 10_000.0, 1.0, 1.0, None)
    assert row["spacing_m"] == [200.0, 500.0] and row["index"] == 1 and row["blend_km"] == 10.0
    assert row["crs"] == "WGS 84 / UTM zone 29N" and row["epsg"] == 32629


def test_a_bbox_reads_only_its_part_and_all_of_it(tmp_path):
    x, y = _axes(nx=81, ny=81)  # 20 × 20 km
    X, Y = np.meshgrid(x, y)
    path = write_survey(tmp_path / "s.nc", x, y, plane(X, Y))
    full, _, _ = load_projected(path)
    # a box in the survey's north-east quarter, in degrees
    lon, lat = pyproj.Transformer.from_crs(UTM29, 4326, always_xy=True).transform(
        [X0 + 11_000.0, X0 + 17_000.0], [Y0 + 12_000.0, Y0 + 18_000.0])
    box = (min(lon), max(lon), min(lat), max(lat))
    part, _, _ = load_projected(path, box)
    assert part.bbox[0] >= box[0] - 1e-9 and part.bbox[1] <= box[1] + 1e-9
    assert part.bbox[2] >= box[2] - 1e-9 and part.bbox[3] <= box[3] + 1e-9
    assert part.lon.size < full.lon.size and part.lat.size < full.lat.size
    # every node of the box has the plane's value: no row or column of the box was cut off
    inside, got, want = _resampled_against_plane(part, x, y)
    assert inside.all()
    np.testing.assert_allclose(got, want, atol=1e-6)
    far = (-2.0, -1.0, 40.0, 41.0)
    with pytest.raises(BathymetryError, match="does not overlap|no data of the survey falls inside"):
        load_projected(path, far)


def test_the_writer_writes_what_a_gdal_reader_expects(tmp_path):
    """write_projected's file read with netCDF4: x/y in metres, rows north-up, depths positive
    down with -9999 for missing, the CRS's WKT; then read back by load_projected."""
    x, y = _axes(nx=11, ny=7)
    X, Y = np.meshgrid(x, y)
    z = plane(X, Y)
    z[0, 0] = np.nan
    path = write_projected(tmp_path / "w.nc", x, y, z, UTM29)
    with netCDF4.Dataset(path) as ds:
        assert ds["x"].units == "m" and ds["y"].units == "m"
        assert np.all(np.diff(ds["y"][:]) < 0)  # north-up
        band = ds["Band1"]
        assert band.positive == "down" and band._FillValue == -9999.0
        assert band[-1, 0] is np.ma.masked  # the south-west node is the last row
        np.testing.assert_allclose(band[0, :], -z[-1, :], rtol=1e-6)
        assert pyproj.CRS.from_wkt(ds[band.grid_mapping].crs_wkt).to_epsg() == 32629
    assert is_projected(path)
    assert not list(tmp_path.glob(".*.tmp"))
    # no CRS: refused with the reason
    bare = write_projected(tmp_path / "bare.nc", x, y, z, None)
    assert not is_projected(tmp_path / "nothere.nc")
    with pytest.raises(ReadError, match="names no CRS"):
        load_projected(bare)


def test_a_lonlat_grid_is_not_a_survey(tmp_path):
    from tests.conftest import write_lonlat_grid

    path = write_lonlat_grid(tmp_path / "ll.nc", np.linspace(-8, -4, 9), np.linspace(55, 58, 7),
                             -100.0 * np.ones((7, 9)))
    assert not is_projected(path)


def test_a_geographic_grid_mapping_is_refused(tmp_path):
    x, y = _axes(nx=5, ny=5)
    path = write_survey(tmp_path / "geo.nc", x, y, -np.ones((5, 5)))
    with netCDF4.Dataset(path, "a") as ds:
        ds["transverse_mercator"].spatial_ref = pyproj.CRS.from_epsg(4326).to_wkt()
    with pytest.raises(ReadError, match="not a projected CRS"):
        load_projected(path)


def test_the_resampled_spacing_matches_the_closed_form_of_the_radii():
    """The lat step for 250 m is 250 / M(φ) radians: M from the WGS 84 closed form."""
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    phi = math.radians(56.4)
    m = a * (1 - e2) / (1 - e2 * math.sin(phi) ** 2) ** 1.5
    from meshviz.core.geo.projection import radii_of_curvature

    assert float(radii_of_curvature(np.array([56.4]))[0][0]) == pytest.approx(m, rel=1e-12)
