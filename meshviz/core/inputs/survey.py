"""A bathymetry grid that is regular in a projected CRS (a local survey), read onto lon/lat.

What "another CRS" means here: a netCDF grid whose 1-D coordinates are eastings and northings
in metres (or km) of a projected CRS that the file declares the way CF and GDAL write it — the
data variable's ``grid_mapping`` attribute names a variable carrying ``crs_wkt`` or
``spatial_ref`` (WKT), or the CF grid-mapping parameters. ``gdal_translate -of netCDF`` of a
GeoTIFF survey in UTM or a national grid writes exactly this. The data variable is found, and its
sign and units read, as :func:`meshviz.core.inputs.bathymetry.load` does for lon/lat grids.

The grid is resampled (bilinearly) onto a regular lon/lat grid whose spacing in metres is the
survey's own finest spacing, over the survey's footprint; nodes outside the survey are NaN. That
is the normal form every other source has (:class:`~meshviz.core.inputs.bathymetry.Bathymetry`), so a
survey blends with ETOPO or GEBCO like any lon/lat grid (:mod:`meshviz.core.inputs.mosaic`). The
vertical datum is not converted: every source is taken as referenced to the same mean sea level.
"""

from __future__ import annotations

import math
import pathlib
from dataclasses import dataclass

import netCDF4
import numpy as np
import pyproj

from ..errors import BathymetryError, ReadError, one_line
from ..geo.projection import box_outline, radii_of_curvature
from . import bathymetry as _bathy
from .bathymetry import MAX_SOURCE_NODES, Bathymetry
from .ncfind import attr, direction, find_variable, open_dataset, read_grid
from .units import metres_per

__all__ = ["is_projected", "load_projected", "write_projected"]

_X_NAMES = ("x", "easting", "eastings", "projection_x_coordinate")
_Y_NAMES = ("y", "northing", "northings", "projection_y_coordinate")


def _length_scale(var) -> float | None:
    """Metres per unit of a coordinate variable (m, km, ft, US survey foot, ...: see
    :mod:`meshviz.core.inputs.units`), None when it is not a length."""
    return metres_per(attr(var, "units")) if attr(var, "units") else None


def _xy_kind(var) -> str | None:
    """``"x"``, ``"y"`` or None for a 1-D coordinate variable in metres or km."""
    if var.ndim != 1 or _length_scale(var) is None:
        return None
    standard_name = attr(var, "standard_name").lower()
    axis = attr(var, "axis").upper()
    name = var.name.lower()
    if standard_name == "projection_x_coordinate" or axis == "X" or name in _X_NAMES:
        return "x"
    if standard_name == "projection_y_coordinate" or axis == "Y" or name in _Y_NAMES:
        return "y"
    return None


def _coordinates(ds, var) -> dict:
    """``{"x": (position, variable), "y": ...}`` for the dims of ``var`` that are x / y."""
    found = {}
    for position, dim in enumerate(var.dimensions):
        coord = ds.variables.get(dim)
        kind = None if coord is None else _xy_kind(coord)
        if kind is not None and kind not in found:
            found[kind] = (position, coord)
    return found


def _crs(ds, var, path) -> pyproj.CRS:
    """The projected CRS of ``var`` from its ``grid_mapping`` variable (WKT or CF parameters)."""
    name = attr(var, "grid_mapping")
    gm = ds.variables.get(name.split(":")[0].strip()) if name else None
    if gm is None:
        raise ReadError(f"{path}: {var.name!r} is on x/y coordinates in metres but names no CRS "
                        "(no grid_mapping variable with crs_wkt or spatial_ref); add one, e.g. "
                        "with gdal_translate -of netCDF -a_srs EPSG:XXXX")
    attrs = {k: gm.getncattr(k) for k in gm.ncattrs()}
    try:
        wkt = attrs.get("crs_wkt") or attrs.get("spatial_ref")
        crs = pyproj.CRS.from_wkt(wkt) if wkt else pyproj.CRS.from_cf(attrs)
    except (pyproj.exceptions.CRSError, TypeError, ValueError, KeyError) as exc:
        raise ReadError(f"{path}: the grid mapping {gm.name!r} is not a CRS pyproj reads "
                        f"({one_line(exc)})") from None
    if not crs.is_projected:
        raise ReadError(f"{path}: x/y coordinates in metres but the grid mapping {gm.name!r} is "
                        f"not a projected CRS ({crs.name})")
    return crs


def is_projected(path) -> bool:
    """Whether ``path`` is a netCDF grid on projected x/y coordinates (never raises)."""
    try:
        with open_dataset(pathlib.Path(path)) as ds:
            var = find_variable(ds, pathlib.Path(path), None)
            return len(_coordinates(ds, var)) == 2
    except (ReadError, OSError, RuntimeError, ValueError):
        return False


def _axis(values: np.ndarray, scale: float, path, name: str) -> tuple[np.ndarray, bool]:
    values = np.asarray(values, float) * scale
    if values.size < 2 or not np.all(np.isfinite(values)):
        raise ReadError(f"{path}: coordinate {name!r} has missing values or < 2 nodes")
    flipped = values[-1] < values[0]
    if flipped:
        values = values[::-1]
    if not np.all(np.diff(values) > 0):
        raise ReadError(f"{path}: coordinate {name!r} is not strictly monotonic")
    return values, bool(flipped)


def _check_nodes(path, ny: int, nx: int, what: str) -> None:
    """BathymetryError, before the data are read or resampled, over MAX_SOURCE_NODES nodes."""
    if ny * nx > MAX_SOURCE_NODES:
        raise BathymetryError(f"{path}: {what} {ny:,} × {nx:,} nodes inside the bbox, more than "
                              f"the {MAX_SOURCE_NODES:,} meshviz reads at once; give a smaller "
                              "--bbox, or a coarser copy of the survey")


def load_projected(path, bbox=None, *, variable: str | None = None,
                   positive: str | None = None) -> tuple[Bathymetry, pyproj.CRS, tuple[float, float]]:
    """Read a projected grid (the part over ``bbox``) and resample it onto lon/lat.

    Parameters
    ----------
    path : str or os.PathLike
        netCDF grid on 1-D x/y coordinates (metres or km) with a ``grid_mapping`` (see the
        module docstring).
    bbox : (west, east, south, north), optional
        Degrees: only the part of the survey inside it is read and resampled.
    variable, positive
        As for :func:`meshviz.core.inputs.bathymetry.load`.

    Returns
    -------
    (Bathymetry, pyproj.CRS, (dx, dy))
        The survey on a regular lon/lat grid (NaN outside its footprint), its own CRS, and its
        node spacing in metres of that CRS.

    Raises
    ------
    ReadError
        Unreadable file, no data variable, no CRS, a CRS that is not projected.
    BathymetryError
        ``bbox`` misses the survey, or the window holds only missing values.
    """
    path = pathlib.Path(path)
    window = None if bbox is None else _bathy._check_bbox(bbox)
    with open_dataset(path) as ds:
        s = _open_survey(ds, path, variable)
        to_xy = pyproj.Transformer.from_crs(4326, s.crs, always_xy=True)
        i0, i1, j0, j1 = _survey_window(s, to_xy, window, path)
        _check_nodes(path, j1 - j0, i1 - i0, "the survey's grid holds")
        block = read_grid(s.var, path, (s.xdim, _file_slice(s.x.size, i0, i1, s.xflip), s.xflip),
                          (s.ydim, _file_slice(s.y.size, j0, j1, s.yflip), s.yflip))
        sign = -1.0 if direction(s.var, path, positive)[0] == "down" else 1.0
        scale = metres_per(attr(s.var, "units")) or 1.0
        name = s.var.name
    x, y = s.x[i0:i1], s.y[j0:j1]
    elev = sign * scale * block + 0.0
    # fills are taken out before the resampling below would smear them into their neighbours
    _bathy._implausible(path, name, block, elev, (x, y, "m"), min(s.dx, s.dy))
    if np.isnan(elev).all():
        raise BathymetryError(f"{path}: variable {name!r} has only missing values over "
                              f"{_bathy.format_bbox(window)}")
    lon, lat = _lonlat_nodes((x, y), s.crs, min(s.dx, s.dy), window)
    _check_nodes(path, lat.size, lon.size, f"the survey read onto lon/lat at its own "
                 f"{min(s.dx, s.dy):.0f} m would hold")
    out = _resample(elev, (x, y), (lon, lat), to_xy)
    if np.isnan(out).all():
        raise BathymetryError(f"{path}: no data of the survey falls inside the bbox "
                              f"{_bathy.format_bbox(window)}")
    return Bathymetry(lon, lat, out, str(path), name), s.crs, (s.dx, s.dy)


@dataclass(frozen=True, eq=False)
class _Survey:
    """An open survey's data variable, its CRS and its x / y axes (metres, increasing)."""

    var: object
    crs: pyproj.CRS
    xdim: int
    x: np.ndarray
    xflip: bool
    ydim: int
    y: np.ndarray
    yflip: bool

    @property
    def dx(self) -> float:
        """Median node spacing along x, metres (> 0)."""
        return abs(float(np.median(np.diff(self.x))))

    @property
    def dy(self) -> float:
        """Median node spacing along y, metres (> 0)."""
        return abs(float(np.median(np.diff(self.y))))


def _open_survey(ds, path, variable) -> _Survey:
    """The data variable of an open file, its CRS and its x / y axes (only coordinates read)."""
    var = find_variable(ds, path, variable)
    coords = _coordinates(ds, var)
    if len(coords) != 2:
        raise ReadError(f"{path}: no 1-D x/y coordinates in metres for {var.name!r}")
    crs = _crs(ds, var, path)
    (xdim, xvar), (ydim, yvar) = coords["x"], coords["y"]
    x, xflip = _axis(xvar[:], _length_scale(xvar), path, xvar.name)
    y, yflip = _axis(yvar[:], _length_scale(yvar), path, yvar.name)
    return _Survey(var, crs, xdim, x, xflip, ydim, y, yflip)


def _survey_window(s: _Survey, to_xy, window, path) -> tuple[int, int, int, int]:
    """(i0, i1, j0, j1): the node ranges along x and y over the bbox ``window`` (all of them
    without one), two nodes wider on every side; BathymetryError when it misses the survey."""
    if window is None:
        return 0, s.x.size, 0, s.y.size
    bx, by = to_xy.transform(*box_outline(window, 64))
    i0 = max(int(np.searchsorted(s.x, np.nanmin(bx))) - 2, 0)
    i1 = min(int(np.searchsorted(s.x, np.nanmax(bx))) + 2, s.x.size)
    j0 = max(int(np.searchsorted(s.y, np.nanmin(by))) - 2, 0)
    j1 = min(int(np.searchsorted(s.y, np.nanmax(by))) + 2, s.y.size)
    if i1 - i0 < 2 or j1 - j0 < 2:
        raise BathymetryError(f"{path}: the survey does not overlap the bbox "
                              f"{_bathy.format_bbox(window)}")
    return i0, i1, j0, j1


def _file_slice(n: int, lo: int, hi: int, flipped: bool) -> slice:
    """File indices of the increasing node range ``lo:hi`` of an axis of ``n`` nodes."""
    return slice(n - hi, n - lo) if flipped else slice(lo, hi)


def _lonlat_nodes(xy, crs: pyproj.CRS, step: float, window) -> tuple[np.ndarray, np.ndarray]:
    """The lon/lat grid the survey is read onto: over its footprint (the box of ``xy``, metres
    of ``crs``) cut to the bbox ``window``, at a spacing of ``step`` metres where the footprint
    is nearest the equator. Returns (lon (nx,), lat (ny,)) degrees."""
    x, y = xy
    to_ll = pyproj.Transformer.from_crs(crs, 4326, always_xy=True)
    flon, flat = to_ll.transform(*box_outline((x[0], x[-1], y[0], y[-1]), 64))
    w, e, s, n = float(np.min(flon)), float(np.max(flon)), float(np.min(flat)), float(np.max(flat))
    if window is not None:
        w, e = max(w, window[0]), min(e, window[1])
        s, n = max(s, window[2]), min(n, window[3])
    near_equator = 0.0 if s <= 0.0 <= n else min(abs(s), abs(n))
    m_rad, n_rad = radii_of_curvature(np.array([near_equator]))
    dlat = math.degrees(step / float(m_rad[0]))
    dlon = math.degrees(step / (float(n_rad[0]) * math.cos(math.radians(near_equator))))
    lon = w + dlon * np.arange(max(int(math.floor((e - w) / dlon)) + 1, 2))
    lat = s + dlat * np.arange(max(int(math.floor((n - s) / dlat)) + 1, 2))
    return lon, lat


def _resample(elev: np.ndarray, xy, lonlat, to_xy) -> np.ndarray:
    """``elev`` (ny, nx) on the survey's axes ``xy`` (metres) bilinearly at the nodes of the
    lon/lat axes ``lonlat``: (nlat, nlon), NaN outside the survey."""
    from scipy.interpolate import RegularGridInterpolator  # only when a survey is read

    x, y = xy
    LON, LAT = np.meshgrid(*lonlat)
    px, py = to_xy.transform(LON, LAT)
    interp = RegularGridInterpolator((y, x), elev, bounds_error=False, fill_value=np.nan)
    return interp(np.stack([py.ravel(), px.ravel()], axis=-1)).reshape(LON.shape)


def write_projected(path, x: np.ndarray, y: np.ndarray, elevation: np.ndarray,
                    crs: pyproj.CRS | None) -> pathlib.Path:
    """Write a grid on a projected CRS as ``gdal_translate -of netCDF`` lays one out.

    x/y coordinates in metres (``projection_x/y_coordinate``), rows north-up (y decreasing),
    ``Band1`` in metres, positive down (depths), and a ``transverse_mercator`` grid-mapping
    variable with the CRS's WKT (``spatial_ref`` and ``crs_wkt``); ``crs`` None writes no grid
    mapping (a file :func:`load_projected` refuses). The file is written to a temporary name and
    renamed.

    Parameters
    ----------
    path : str or os.PathLike
    x : (nx,) float64
        Eastings, metres, increasing.
    y : (ny,) float64
        Northings, metres, increasing.
    elevation : (ny, nx) float64
        Elevation, metres, positive up (NaN = missing), rows along ``y``.
    crs : pyproj.CRS or None
    """
    from ..io.atomic import atomic_path

    path = pathlib.Path(path)
    with atomic_path(path) as tmp, netCDF4.Dataset(tmp, "w") as ds:
        ds.createDimension("x", x.size)
        ds.createDimension("y", y.size)
        vx = ds.createVariable("x", "f8", ("x",))
        vx[:], vx.units, vx.standard_name = x, "m", "projection_x_coordinate"
        vy = ds.createVariable("y", "f8", ("y",))
        vy[:], vy.units, vy.standard_name = y[::-1], "m", "projection_y_coordinate"
        band = ds.createVariable("Band1", "f4", ("y", "x"), fill_value=np.float32(-9999.0))
        band[:] = np.ma.masked_invalid(-np.asarray(elevation, float)[::-1]).astype(np.float32)
        band.units, band.positive = "m", "down"
        if crs is not None:
            gm = ds.createVariable("transverse_mercator", "i4")
            gm.spatial_ref = gm.crs_wkt = crs.to_wkt()
            band.grid_mapping = "transverse_mercator"
    return path
