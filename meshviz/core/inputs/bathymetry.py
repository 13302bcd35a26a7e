"""Gridded bathymetry: find, read a lon/lat window of, and summarise a netCDF elevation grid.

The reader accepts the common global and regional grids (ETOPO-5 as shipped by ferret, ETOPO 2022,
GEBCO, GDAL ``Band1`` exports, generic CF grids) and always returns the same normal form: a
:class:`Bathymetry` with strictly increasing longitude and latitude and elevation in metres,
positive up, NaN where missing.

Only the requested window is read from disk. A bbox that crosses the file's longitude seam (for
example a 0..360 file and a bbox from 20°W to 13°E) is read as two slices and joined so that the
longitudes stay continuous.
"""

from __future__ import annotations

import importlib.resources
import math
import pathlib
import warnings
from dataclasses import dataclass

import numpy as np

from meshviz.core.errors import BathymetryError, MeshvizWarning, ParameterError, ReadError
from meshviz.core.geo.projection import degrees_to_metres, format_bbox

from .fills import implausible_nodes
from .ncfind import (
    attr,
    coordinate_values,
    direction,
    find_coordinates,
    find_variable,
    open_dataset,
    read_grid,
    warn_if_radians,
)
from .units import metres_per

__all__ = ["Bathymetry", "load", "default_asset_path", "describe",
           "is_default_asset"]

#: Tolerance in degrees (about 1 cm) for float noise when testing nodes against bbox edges. It is
#: far below any real grid spacing, so a node just outside a bbox (ferret's ETOPO-5 has one at
#: 13.0001°E) is never pulled in.
_TOL = 1e-7

#: The bundled ETOPO-5 cut of the paper's domain: package data of ``meshviz.data`` (its
#: provenance and cut script are in assets/ of the source tree).
ASSET_PACKAGE, ASSET_NAME = "meshviz.data", "etopo5_nw_europe.nc"


@dataclass(frozen=True, eq=False)
class Bathymetry:
    """Elevation on a lon/lat grid, in the normal form :func:`load` always returns.

    Attributes
    ----------
    lon : (nx,) float64
        Node longitudes in degrees east, strictly increasing. Continuous across the antimeridian
        when the grid crosses it (e.g. 170..190), otherwise within [-180, 180].
    lat : (ny,) float64
        Node latitudes in degrees north, strictly increasing.
    elevation : (ny, nx) float64
        Elevation in metres, positive up (sea < 0), NaN where the file has no value.
    source : str
        The file path (or a description of where the grid came from).
    variable : str
        Name of the variable that was read.

    Raises
    ------
    ParameterError
        If the arrays have the wrong shape, fewer than 2 nodes along an axis, or coordinates
        that are not finite and strictly increasing.
    """

    lon: np.ndarray
    lat: np.ndarray
    elevation: np.ndarray
    source: str
    variable: str

    def __post_init__(self) -> None:
        # Normalise dtypes once so every consumer can rely on float64 C-contiguous arrays.
        lon = np.ascontiguousarray(self.lon, dtype=np.float64)
        lat = np.ascontiguousarray(self.lat, dtype=np.float64)
        elevation = np.ascontiguousarray(self.elevation, dtype=np.float64)
        for name, axis in (("lon", lon), ("lat", lat)):
            if axis.ndim != 1 or axis.size < 2:
                raise ParameterError(f"Bathymetry.{name} must be 1-D with >= 2 nodes, "
                                     f"got shape {axis.shape}")
            if not (np.all(np.isfinite(axis)) and np.all(np.diff(axis) > 0)):
                raise ParameterError(f"Bathymetry.{name} must be finite and strictly increasing")
        if elevation.shape != (lat.size, lon.size):
            raise ParameterError(f"Bathymetry.elevation has shape {elevation.shape}, "
                                 f"expected (ny, nx) = {(lat.size, lon.size)}")
        object.__setattr__(self, "lon", lon)
        object.__setattr__(self, "lat", lat)
        object.__setattr__(self, "elevation", elevation)
        object.__setattr__(self, "source", str(self.source))
        object.__setattr__(self, "variable", str(self.variable))

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """``(west, east, south, north)`` of the grid nodes, in degrees."""
        return (float(self.lon[0]), float(self.lon[-1]), float(self.lat[0]), float(self.lat[-1]))

    @property
    def shape(self) -> tuple[int, int]:
        """``(ny, nx)``, the shape of :attr:`elevation`."""
        return (int(self.lat.size), int(self.lon.size))

    def subset(self, bbox) -> Bathymetry:
        """The nodes inside ``bbox`` (edges inclusive, tolerant to float noise), as copies.

        Parameters
        ----------
        bbox : (west, east, south, north)
            Degrees; longitudes in -180..180 or 0..360 (``west < east``, ``south < north``).

        Returns
        -------
        Bathymetry
            With longitudes continuous over the bbox (see :func:`load`).

        Raises
        ------
        ParameterError
            If ``bbox`` is malformed.
        BathymetryError
            If fewer than 2 × 2 nodes of the grid fall inside ``bbox``.
        """
        west, east, south, north = _check_bbox(bbox)
        rows = _window(self.lat, south, north)
        runs = _lon_runs(self.lon, west, east)
        _check_window(self.source, self.lat[rows], runs, bbox, self.lon, self.lat)
        lon = np.concatenate([self.lon[lo:hi] + shift for lo, hi, shift in runs])
        elev = np.concatenate([self.elevation[rows, lo:hi] for lo, hi, _ in runs], axis=1)
        keep = _increasing_mask(lon)
        return Bathymetry(lon[keep], self.lat[rows].copy(), elev[:, keep].copy(),
                          self.source, self.variable)


def load(path, bbox=None, *, variable: str | None = None,
         positive: str | None = None) -> Bathymetry:
    """Read the elevation grid of a netCDF file, or only the part of it inside ``bbox``.

    Parameters
    ----------
    path : str or os.PathLike
        A netCDF-3 or netCDF-4 file with a 2-D elevation or depth variable on 1-D lon/lat
        coordinates (other dimensions, if any, must have size 1).
    bbox : (west, east, south, north), optional
        Degrees. Longitudes may be given in -180..180 or 0..360; ``west < east`` and
        ``south < north``. Nodes on the edges are included. Default: the whole grid.
    variable : str, optional
        Name of the data variable. Default: found by name (elevation, z, ROSE, topo, depth, ...),
        then by CF ``standard_name``, then as the only variable with 2 or more dimensions.
    positive : {"up", "down"}, optional
        Direction the file's values are positive in. ``"down"`` means depth (elevation = -value).
        Default: ``"down"`` if the variable's ``positive`` attribute says so or its
        ``standard_name`` is a depth, else ``"up"``. Given explicitly, it overrides the file.

    Returns
    -------
    Bathymetry
        Longitudes strictly increasing and continuous over the bbox: in [-180, 180] unless the
        bbox crosses the antimeridian (then e.g. 170..190). A whole global grid without bbox is
        returned as [-180, 180). Latitudes strictly increasing (a descending file is flipped).
        Elevation in metres (``km`` units are converted), positive up, NaN where missing.

    Raises
    ------
    ParameterError
        If ``bbox`` or ``positive`` is malformed.
    ReadError
        If the file is missing or not netCDF, has no elevation/depth variable, or no lon/lat
        coordinates.
    BathymetryError
        If ``bbox`` holds fewer than 2 × 2 nodes of the grid, or only missing values.
    """
    if positive is not None and str(positive).lower() not in ("up", "down"):
        raise ParameterError(f'positive must be "up" or "down", got "{positive}"')
    window = None if bbox is None else _check_bbox(bbox)
    path = pathlib.Path(path)
    with open_dataset(path) as ds:
        w = _open_window(ds, path, variable, window, bbox)
        check_source_size(w)
        sign, how = direction(w.var, path, positive)
        values = _read_runs(w, path)
        scale = metres_per(attr(w.var, "units")) or 1.0
        name = w.var.name
    lon_axis, lat_axis, rows, runs = w.lon_axis, w.lat_axis, w.rows, w.runs
    lon = np.concatenate([lon_axis.values[lo:hi] + shift for lo, hi, shift in runs])
    keep = _increasing_mask(lon)
    raw = values[:, keep]
    lat = lat_axis.values[rows]
    # "+ 0.0" turns the -0.0 of a negated zero depth into a plain 0.0.
    elevation = (-scale if sign == "down" else scale) * raw + 0.0
    implausible = _implausible(path, name, raw, elevation, (lon[keep], lat))
    where = "the whole grid" if bbox is None else f"bbox {format_bbox(bbox)}"
    if np.isnan(elevation).all():
        raise BathymetryError(f"{path}: variable {name!r} has only missing values inside "
                              f"{where}" + (f" ({implausible:,} of them implausible values taken "
                                            "as missing)" if implausible else ""))
    if how in ("depth name", "assumed"):
        _warn_direction(path, name, how, elevation)
    out = Bathymetry(lon[keep], lat, elevation, str(path), name)
    if window is not None:
        _warn_if_clipped(path, window, out, lon_axis, lat_axis, runs, rows)
    return out


#: Most nodes of one source grid meshviz reads: about 1.3 GB of float64 fields (the grid, D and
#: its gradient) for 40 M nodes; GEBCO's 15″ over the paper's whole box is 38 M.
MAX_SOURCE_NODES = 40_000_000


@dataclass(frozen=True, eq=False)
class GridWindow:
    """The part of a file's grid inside a bbox, as its coordinates give it, before any data
    is read (:func:`peek`): what the size checks need.

    Attributes
    ----------
    source : str
        The file.
    variable : str
        The data variable.
    lon, lat : (nx,), (ny,) float64
        The window's node longitudes (continuous, increasing) and latitudes, degrees.
    """

    source: str
    variable: str
    lon: np.ndarray
    lat: np.ndarray
    dtype_size: int = 4

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.lat.size), int(self.lon.size))

    @property
    def nodes(self) -> int:
        return int(self.lat.size) * int(self.lon.size)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        return (float(self.lon[0]), float(self.lon[-1]), float(self.lat[0]), float(self.lat[-1]))


@dataclass(frozen=True, eq=False)
class _OpenWindow:
    """A window of an open file: its variable, the coordinates' positions and the index runs."""

    var: object
    lon_dim: int
    lat_dim: int
    lon_axis: "_Axis"
    lat_axis: "_Axis"
    rows: slice
    runs: list

    def grid_window(self, path) -> GridWindow:
        lon = np.concatenate([self.lon_axis.values[lo:hi] + shift for lo, hi, shift in self.runs])
        lon = lon[_increasing_mask(lon)]
        return GridWindow(str(path), self.var.name, lon, self.lat_axis.values[self.rows],
                          int(getattr(self.var.dtype, "itemsize", 4) or 4))


def _open_window(ds, path, variable, window, bbox) -> _OpenWindow:
    """The variable, coordinates and window of an open file (nothing but coordinates read)."""
    var = find_variable(ds, path, variable)
    coords = find_coordinates(var, path)
    (lon_dim, lon_coord), (lat_dim, lat_coord) = coords["lon"], coords["lat"]
    lon_axis = _Axis.from_file(coordinate_values(lon_coord, path, "lon"), path, lon_coord.name,
                               wrap=True)
    lat_axis = _Axis.from_file(coordinate_values(lat_coord, path, "lat"), path, lat_coord.name,
                               wrap=False)
    warn_if_radians(path, lon_coord, lat_coord, lon_axis.values, lat_axis.values)
    west, east, south, north = window if window else (*lon_axis.whole(), -math.inf, math.inf)
    rows = _window(lat_axis.values, south, north)
    runs = _lon_runs(lon_axis.values, west, east)
    _check_window(path, lat_axis.values[rows], runs, bbox, lon_axis.values, lat_axis.values)
    return _OpenWindow(var, lon_dim, lat_dim, lon_axis, lat_axis, rows, runs)


def peek(path, bbox=None, *, variable: str | None = None) -> GridWindow:
    """The window of ``path``'s grid inside ``bbox`` from its coordinates only (the data are
    not read): for the size checks made before loading. Raises as :func:`load` does for a
    missing file, variable or coordinates, or a bbox outside the grid."""
    window = None if bbox is None else _check_bbox(bbox)
    path = pathlib.Path(path)
    with open_dataset(path) as ds:
        return _open_window(ds, path, variable, window, bbox).grid_window(path)


def check_source_size(w) -> None:
    """BathymetryError, before anything is read, when the window ``w`` (:class:`GridWindow` or
    :class:`_OpenWindow`) holds more than :data:`MAX_SOURCE_NODES` nodes."""
    if isinstance(w, _OpenWindow):
        ny = w.rows.stop - w.rows.start
        nx = sum(hi - lo for lo, hi, _ in w.runs)
        source, name = "", w.var.name
    else:
        (ny, nx), source, name = w.shape, w.source, w.variable
    if ny * nx <= MAX_SOURCE_NODES:
        return
    factor = math.ceil(math.sqrt(ny * nx / MAX_SOURCE_NODES))
    raise BathymetryError(
        f"{source + ': ' if source else ''}the grid of {name!r} holds {ny:,} × {nx:,} = "
        f"{ny * nx:,} nodes inside the bbox, more than the {MAX_SOURCE_NODES:,} meshviz reads "
        f"at once (about {ny * nx * 32 / 1e9:.0f} GB of fields); give a --bbox about {factor} "
        f"times narrower each way, or a copy of the grid {factor} times coarser (e.g. gdal_"
        f"translate -r average -outsize {100 / factor:.0f}% {100 / factor:.0f}%)")


def _warn_direction(path, name: str, how: str, elevation: np.ndarray) -> None:
    """Say which way the values were taken when no attribute of the file says it."""
    valid = elevation[np.isfinite(elevation)]
    sea = float(np.mean(valid < 0)) if valid.size else math.nan
    if how == "depth name":
        why = "its name says depth: its values are taken as depths (positive down)"
        other = "up"
    else:
        why = "its values are taken as elevations (positive up)"
        other = "down"
    warnings.warn(f"{path}: variable {name!r} has no positive or standard_name attribute; {why}, "
                  f"which makes {100 * sea:.0f} % of the nodes with data sea; if that is "
                  f"wrong, give --positive {other}", MeshvizWarning, stacklevel=3)


def _implausible(path, name: str, raw: np.ndarray, elevation: np.ndarray, axes,
                 cell_m: float | None = None) -> int:
    """Set implausible nodes of ``elevation`` (in place) to NaN; warn once, naming what was
    found, how many and where; return their number.

    ``raw`` (ny, nx) holds the file's values, ``elevation`` (ny, nx) the same in metres,
    positive up, on ``axes`` = (x (nx,), y (ny,)[, unit]): lon/lat degrees, or metres of a
    projected grid with unit "m"; ``cell_m`` the node spacing, m (default: from lon/lat). What is
    implausible is :func:`meshviz.core.inputs.fills.implausible_nodes`'s.
    """
    lon, lat, unit = (*axes, "°")[:3]
    if cell_m is None:
        cell_m = _cell_m(lon, lat)
    found = implausible_nodes(raw, elevation, cell_m)
    if not found:
        return 0
    bad = np.logical_or.reduce([f.mask for f in found])
    count = int(bad.sum())
    jj, ii = np.nonzero(bad)
    box = (lon[ii].min(), lon[ii].max(), lat[jj].min(), lat[jj].max())
    elevation[bad] = np.nan
    warnings.warn(f"{path}: {count:,} nodes of {name!r} hold implausible values, taken as "
                  f"missing data (land to the mesher, never a depth): "
                  f"{'; '.join(f.what for f in found)}; within {format_bbox(box, unit)}",
                  MeshvizWarning, stacklevel=3)
    return count


def _cell_m(lon: np.ndarray, lat: np.ndarray) -> float:
    """The larger node spacing of a lon/lat grid, m (east–west at the latitude nearest the
    equator, north–south)."""
    if lon.size < 2 or lat.size < 2:
        return 0.0
    dlon = float(np.median(np.diff(lon)))
    dlat = float(np.median(np.diff(lat)))
    near = 0.0 if lat[0] <= 0.0 <= lat[-1] else float(min(abs(lat[0]), abs(lat[-1])))
    return max(degrees_to_metres(dlon, dlat, near))


def _warn_if_clipped(path, window, b: Bathymetry, lon_axis, lat_axis, runs, rows) -> None:
    """Warn (:class:`MeshvizWarning`) when the bbox reaches beyond the file's grid by more
    than one node spacing on any side, giving the bbox actually used.

    A side is clipped only when the file has no node beyond it: the window starts at the
    file's first node (or ends at its last) and the bbox edge lies more than that end's own
    spacing beyond it. The spacing is the grid's at that end, not a median, so uneven grids
    are judged right.
    """
    w, e, s, n = window
    lon_f, lat_f = lon_axis.values, lat_axis.values
    periodic = lon_f[-1] - lon_f[0] + (lon_f[-1] - lon_f[-2]) >= 360.0 - _TOL
    first, last = runs[0], runs[-1]
    gaps = (not periodic and first[0] == 0
            and lon_f[0] + first[2] - w > (lon_f[1] - lon_f[0]) * 1.001,
            not periodic and last[1] == lon_f.size
            and e - (lon_f[-1] + last[2]) > (lon_f[-1] - lon_f[-2]) * 1.001,
            rows.start == 0 and lat_f[0] - s > (lat_f[1] - lat_f[0]) * 1.001,
            rows.stop == lat_f.size and n - lat_f[-1] > (lat_f[-1] - lat_f[-2]) * 1.001)
    if any(gaps):
        sides = ", ".join(name for name, gap in zip(("west", "east", "south", "north"), gaps)
                          if gap)
        warnings.warn(f"{path}: the bbox {format_bbox(window)} reaches beyond the grid "
                      f"({sides}); using the grid inside it: {format_bbox(b.bbox)}",
                      MeshvizWarning, stacklevel=3)


def default_asset_path() -> pathlib.Path:
    """Path of the bundled ETOPO-5 cut of the paper's domain (package data of meshviz).

    Raises
    ------
    ReadError
        If the file is not there (a broken installation).
    """
    res = importlib.resources.files(ASSET_PACKAGE).joinpath(ASSET_NAME)
    if not res.is_file():
        raise ReadError(f"the bundled bathymetry {ASSET_NAME} is missing from the meshviz "
                        f"installation ({res}); reinstall meshviz, or pass --bathymetry FILE")
    return pathlib.Path(str(res))  # setuptools installs package data as plain files


def is_default_asset(path) -> bool:
    """Whether ``path`` is the bundled ETOPO-5 cut (the input of Table 1)."""
    try:
        return pathlib.Path(path).resolve() == default_asset_path().resolve()
    except (ReadError, OSError):
        return False


def describe(b: Bathymetry) -> dict:
    """Summary of a grid for ``meshviz info``, as plain Python values.

    Returns
    -------
    dict
        ``source``, ``variable``; ``shape`` (ny, nx); ``bbox`` (west, east, south, north) in
        degrees; ``resolution_deg`` (dlon, dlat), the mean node spacing in degrees;
        ``elevation_min`` / ``elevation_max`` in metres (NaN if every node is missing);
        ``nan_count``; ``sea_fraction``, the fraction of non-missing nodes with elevation < 0
        (NaN if every node is missing).
    """
    ny, nx = b.shape
    valid = b.elevation[~np.isnan(b.elevation)]
    has_data = valid.size > 0
    return {
        "source": b.source,
        "variable": b.variable,
        "shape": (ny, nx),
        "bbox": b.bbox,
        "resolution_deg": (float((b.lon[-1] - b.lon[0]) / (nx - 1)),
                           float((b.lat[-1] - b.lat[0]) / (ny - 1))),
        "elevation_min": float(valid.min()) if has_data else math.nan,
        "elevation_max": float(valid.max()) if has_data else math.nan,
        "nan_count": int(b.elevation.size - valid.size),
        "sea_fraction": float(np.mean(valid < 0)) if has_data else math.nan,
    }


# --------------------------------------------------------------------------------------------
# bbox and windows


def _check_bbox(bbox) -> tuple[float, float, float, float]:
    """Validate ``bbox`` and return it with ``west`` in [-180, 180) and ``east`` continuous."""
    try:
        west, east, south, north = (float(v) for v in bbox)
    except (TypeError, ValueError):
        raise ParameterError("bbox must be 4 numbers: west east south north, in degrees") \
            from None
    if not all(math.isfinite(v) for v in (west, east, south, north)):
        raise ParameterError(f"bbox must be finite numbers, got {format_bbox(bbox)}")
    if west > east and -180.0 <= east < west <= 180.0:
        # GIS boxes across the antimeridian ("175 -175" = 175..185) if under a hemisphere: "13 -20" stays refused
        if east + 360.0 - west > 180.0:
            raise ParameterError(
                f"bbox west ({west:g}°) is east of east ({east:g}°): a box across the "
                f"antimeridian from {west:g}° to {east:g}° would span {east + 360.0 - west:g}° of "
                "longitude; swap them, or write a box across 180° as 175 -175 or 175 185")
        east += 360.0
    if not west < east:
        raise ParameterError(f"bbox west ({west:g}°) must be < east ({east:g}°) (a box "
                             "across 180° is written 175 -175 or 175 185)")
    if east - west > 360.0:
        raise ParameterError(f"bbox spans {east - west:g}° of longitude (> 360)")
    if not south < north:
        raise ParameterError(f"bbox south ({south:g}) must be < north ({north:g})")
    if south < -90.0 or north > 90.0:
        raise ParameterError(f"bbox latitudes must be within [-90, 90], got {south:g}..{north:g}")
    shifted_west = (west + 180.0) % 360.0 - 180.0
    return shifted_west, shifted_west + (east - west), south, north


def _window(values: np.ndarray, low: float, high: float) -> slice:
    """Slice of the increasing ``values`` within [low, high], edges widened by :data:`_TOL`."""
    lo = int(np.searchsorted(values, low - _TOL, side="left"))
    hi = int(np.searchsorted(values, high + _TOL, side="right"))
    return slice(lo, max(lo, hi))


def _lon_runs(lon: np.ndarray, west: float, east: float) -> list[tuple[int, int, float]]:
    """Index runs of ``lon`` that, shifted by a multiple of 360°, fall within [west, east].

    Parameters
    ----------
    lon : (n,) float64
        Strictly increasing longitudes of the grid, in degrees.
    west, east : float
        Window in degrees, ``west < east <= west + 360``.

    Returns
    -------
    list of (start, stop, shift)
        ``lon[start:stop] + shift`` lies in the window; runs are sorted by shifted longitude,
        so concatenating them gives increasing longitudes (a grid that itself spans 360° or
        more can yield a repeated column, removed by :func:`_increasing_mask`).
    """
    runs = []
    k_min = math.floor((west - lon[-1]) / 360.0)
    k_max = math.ceil((east - lon[0]) / 360.0)
    for k in range(k_min, k_max + 1):
        part = _window(lon + 360.0 * k, west, east)
        if part.stop > part.start:
            runs.append((part.start, part.stop, 360.0 * k))
    runs.sort(key=lambda run: lon[run[0]] + run[2])
    return runs


def _increasing_mask(lon: np.ndarray) -> np.ndarray:
    """Columns to keep so that ``lon`` is strictly increasing and spans less than 360°.

    A grid that repeats its seam column (e.g. both -180 and 180) gives the same meridian twice
    when its runs are joined; the repeat is dropped so no meridian appears twice.
    """
    keep = np.ones(lon.size, dtype=bool)
    keep[1:] = lon[1:] > np.maximum.accumulate(lon)[:-1] + _TOL
    keep &= lon < lon[0] + 360.0 - _TOL
    return keep


def _check_window(source, lat: np.ndarray, runs, bbox, lon_all: np.ndarray,
                  lat_all: np.ndarray) -> None:
    """Raise :class:`BathymetryError` unless the window has at least 2 × 2 nodes, saying
    whether the bbox misses the grid or falls between its nodes."""
    nx = sum(hi - lo for lo, hi, _ in runs)
    if lat.size >= 2 and nx >= 2:
        return
    grid_bbox = (float(lon_all[0]), float(lon_all[-1]), float(lat_all[0]), float(lat_all[-1]))
    w, e, s, n = _check_bbox(bbox)
    dlon, dlat = float(np.median(np.diff(lon_all))), float(np.median(np.diff(lat_all)))
    near_lat = _window(lat_all, s - dlat, n + dlat)
    near_lon = sum(hi - lo for lo, hi, _ in _lon_runs(lon_all, w - dlon, e + dlon))
    if near_lat.stop > near_lat.start and near_lon > 0:
        raise BathymetryError(
            f"{source}: bbox {format_bbox(bbox)} holds {lat.size} × {nx} nodes of the grid "
            f"(lat × lon; its nodes are {dlon:.4g}° apart in longitude and {dlat:.4g}° in "
            f"latitude): a bbox must hold at least 2 × 2 nodes; widen it")
    raise BathymetryError(f"{source}: bbox {format_bbox(bbox)} is outside the grid "
                          f"(grid bbox {format_bbox(grid_bbox)})")


# --------------------------------------------------------------------------------------------
# reading


@dataclass(frozen=True, eq=False)
class _Axis:
    """A file coordinate made strictly increasing, with the map back to file indices.

    ``values`` are increasing; ``values[i]`` is file index ``i`` or, if ``flipped``, index
    ``n - 1 - i``.
    """

    values: np.ndarray
    flipped: bool

    @classmethod
    def from_file(cls, raw: np.ndarray, path, name: str, *, wrap: bool) -> _Axis:
        # by the majority of steps, not the ends: a rolled axis (350, 355, 0, 5, ...) is ascending
        steps = np.diff(raw)
        flipped = bool(np.count_nonzero(steps < 0) > np.count_nonzero(steps > 0))
        values = raw[::-1].copy() if flipped else raw.copy()
        if wrap:
            # A longitude axis stored as e.g. 340..359, 0..13 jumps back by 360°: unwrap it.
            values += 360.0 * np.concatenate([[0], np.cumsum(np.diff(values) < -180.0)])
        if not np.all(np.diff(values) > 0):
            raise ReadError(f"{path}: coordinate {name!r} is not strictly monotonic")
        return cls(values, flipped)

    @property
    def bbox(self) -> tuple[float, float]:
        return (float(self.values[0]), float(self.values[-1]))

    def whole(self) -> tuple[float, float]:
        """Longitude window covering the whole axis: [-180, 180] if global, else its span."""
        span = self.values[-1] - self.values[0]
        spacing = span / (self.values.size - 1)
        if span + spacing > 360.0 - 0.5 * spacing:
            return -180.0, 180.0
        west = (self.values[0] + 180.0) % 360.0 - 180.0
        return west, west + span

    def file_slice(self, lo: int, hi: int) -> slice:
        """File-index slice holding increasing indices ``lo:hi`` (reversed if flipped)."""
        n = self.values.size
        return slice(n - hi, n - lo) if self.flipped else slice(lo, hi)


def _read_runs(w: _OpenWindow, path) -> np.ndarray:
    """Read the window's rows × each of its lon runs from disk; (ny, nx) float64 in increasing
    order."""
    y = (w.lat_dim, w.lat_axis.file_slice(w.rows.start, w.rows.stop), w.lat_axis.flipped)
    return np.concatenate([read_grid(w.var, path, (w.lon_dim, w.lon_axis.file_slice(lo, hi),
                                                   w.lon_axis.flipped), y)
                           for lo, hi, _ in w.runs], axis=1)
