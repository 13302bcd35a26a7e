"""netCDF discovery: a grid file's data variable, its lon/lat coordinates and which way it is
positive, found from names, units and CF attributes (and in HDF5 groups of netCDF-4 files).

Shared by the lon/lat reader (:mod:`meshviz.core.inputs.bathymetry`) and the projected-grid
reader (:mod:`meshviz.core.inputs.survey`). Every failure is a one-line
:class:`~meshviz.core.errors.ReadError` naming the file and what to do.
"""

from __future__ import annotations

import math
import pathlib
import re
import warnings

import netCDF4
import numpy as np

from meshviz.core.errors import BathymetryError, MeshvizWarning, ReadError

from .units import KNOWN, hint, metres_per

#: Data-variable names tried in order (case-insensitive) when no variable is named.
DATA_NAMES = (
    "elevation", "z", "rose", "topo", "topography", "bathymetry", "bathy", "depth",
    "height", "altitude", "elev", "band1",
)
#: CF standard names of a depth (positive down) and of a height (positive up).
DOWN_STANDARD_NAMES = frozenset({
    "sea_floor_depth_below_geoid", "sea_floor_depth_below_sea_surface",
    "sea_floor_depth_below_mean_sea_level", "sea_floor_depth_below_reference_ellipsoid",
    "sea_floor_depth", "depth",
})
UP_STANDARD_NAMES = frozenset({
    "height_above_reference_ellipsoid", "altitude", "height", "height_above_geoid",
    "height_above_mean_sea_level", "surface_altitude", "bedrock_altitude",
})
#: Data-variable names that say the values are depths (positive down) when no attribute does.
DEPTH_NAMES = frozenset({"depth", "depths", "water_depth", "bathy_depth", "sea_floor_depth",
                         "dep", "dpth", "h", "hraw"})
#: Data-variable names that say the values are heights (positive up) when no attribute does.
HEIGHT_NAMES = frozenset({"elevation", "elev", "z", "rose", "topo", "topography", "height",
                          "altitude", "relief", "orography", "band1"})
#: Units (lower case, blanks and underscores removed) that make a coordinate lon or lat.
_LON_UNITS = frozenset({"degreeseast", "degreeeast", "degreese", "degreee", "degeast", "dege"})
_LAT_UNITS = frozenset({"degreesnorth", "degreenorth", "degreesn", "degreen", "degnorth", "degn"})
#: Units of a coordinate in radians (converted to degrees).
_RADIAN_UNITS = frozenset({"radian", "radians", "rad", "radianeast", "radianseast",
                           "radiannorth", "radiansnorth"})
#: Coordinate names, also as a suffix after "_" (ferret's ``ETOPO05_X`` / ``ETOPO05_Y``).
_LON_NAME = re.compile(r"^(?:.*_)?(?:x|lons?|long|longitudes?)$", re.IGNORECASE)
_LAT_NAME = re.compile(r"^(?:.*_)?(?:y|lats?|latitudes?)$", re.IGNORECASE)


def open_dataset(path: pathlib.Path) -> netCDF4.Dataset:
    """Open ``path`` read-only, turning every failure into a one-line :class:`ReadError`."""
    if not path.exists():
        raise ReadError(f"bathymetry file not found: {path}")
    if not path.is_file():
        raise ReadError(f"bathymetry path is not a file: {path}")
    try:
        ds = netCDF4.Dataset(path, "r")
    except (OSError, RuntimeError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ReadError(f"{path}: not a readable netCDF file ({reason})") from None
    # Masked arrays (and scale_factor / add_offset) are turned into NaN float64 by to_float.
    ds.set_auto_maskandscale(True)
    return ds


def attr(var, name: str) -> str:
    """String attribute ``name`` of ``var``, stripped; ``""`` if absent."""
    value = getattr(var, name, "")
    return value.strip() if isinstance(value, str) else ""


def _groups(ds):
    """``ds`` and every group below it, depth first, with their paths ("" for the root)."""
    stack = [("", ds)]
    while stack:
        prefix, g = stack.pop(0)
        yield prefix, g
        stack[:0] = [(f"{prefix}{name}/", sub) for name, sub in g.groups.items()]


def list_variables(ds) -> str:
    """Every variable with its dimensions, those of groups as ``group/name``."""
    items = [f"{prefix}{v.name}{v.dimensions}".replace("'", "").replace(",)", ")")
             for prefix, g in _groups(ds) for v in g.variables.values()]
    return ", ".join(items) if items else "none"


def unit_word(var) -> str:
    """First word of the variable's units, lower case ("" if none): "m", "km", "degc", ..."""
    words = re.split(r"[\s(),;]+", attr(var, "units").lower())
    return next((w for w in words if w), "")


def is_length(var) -> bool:
    """Units absent or a length (:mod:`meshviz.core.inputs.units`): what an elevation or depth
    may carry."""
    units = attr(var, "units")
    return units == "" or metres_per(units) is not None


def _not_length(var) -> str:
    return f"{var.name} is in {attr(var, 'units')!r}"


def find_variable(ds, path: pathlib.Path, name: str | None):
    """The data variable: ``name`` if given (``group/name`` inside a group, or a name found in
    exactly one group), else the one :func:`_pick` finds in the root, or in the one group that
    holds a grid; only variables whose units are a length (or absent) qualify."""
    if name is not None:
        var = _named(ds, path, name)
        if var.ndim < 2:
            raise ReadError(f"{path}: variable {name!r} is {var.ndim}-D, expected a 2-D grid")
        if not is_length(var):
            raise ReadError(f"{path}: variable {name!r} is in {attr(var, 'units')!r}, not a "
                            f"length ({KNOWN}){hint(attr(var, 'units'))}: it cannot be an elevation or a depth")
        return var
    found, refused = [], []
    for prefix, group in _groups(ds):
        var, no = _pick(group)
        refused += [f"{prefix}{t}" for t in no]
        if var is not None:
            found.append((prefix, var))
        if found and prefix == "":
            break  # the root's grid wins: groups are searched only when the root has none
    if len(found) == 1:
        return found[0][1]
    if len(found) > 1:
        raise ReadError(f"{path}: several groups hold a grid ("
                        + ", ".join(f"{p}{v.name}" for p, v in found)
                        + "); choose one with --variable GROUP/NAME")
    why = f"; not a length: {', '.join(refused)}" if refused else ""
    raise ReadError(f"{path}: no elevation/depth variable found (choose one with --variable "
                    f"NAME){why}; variables: {list_variables(ds)}")


def _named(ds, path, name: str):
    """The variable ``name`` (``a/b/name`` inside groups), or ReadError listing them."""
    parts = [p for p in name.strip("/").split("/") if p]
    group = ds
    for p in parts[:-1]:
        group = group.groups.get(p) if group is not None else None
    if group is not None and parts and parts[-1] in group.variables:
        return group.variables[parts[-1]]
    if len(parts) == 1:
        hits = [g.variables[name] for _, g in _groups(ds) if name in g.variables]
        if len(hits) == 1:
            return hits[0]
    raise ReadError(f"{path}: no variable {name!r}; variables: {list_variables(ds)}")


def _pick(group):
    """(the data variable of ``group`` or None, the grids refused as not lengths)."""
    coords = {d for v in group.variables.values() for d in v.dimensions}
    grids = [v for v in group.variables.values() if v.ndim >= 2 and v.name not in coords]
    lengths = [v for v in grids if is_length(v)]
    refused = [_not_length(v) for v in grids if not is_length(v)]
    known = DOWN_STANDARD_NAMES | UP_STANDARD_NAMES
    by_standard_name = [v for v in lengths if attr(v, "standard_name").lower() in known]
    if len(by_standard_name) == 1:
        return by_standard_name[0], refused
    by_name = {v.name.lower(): v for v in (by_standard_name or lengths)}
    for candidate in DATA_NAMES:
        if candidate in by_name:
            return by_name[candidate], refused
    if len(lengths) == 1 and not attr(lengths[0], "standard_name"):
        return lengths[0], refused
    return None, refused


def _squeezed_units(var) -> str:
    return re.sub(r"[\s_]", "", attr(var, "units").lower())


def coordinate_kind(var) -> str | None:
    """``"lon"``, ``"lat"`` or None for a 1-D variable, from standard_name, units, axis, name."""
    standard_name = attr(var, "standard_name").lower()
    if standard_name in ("longitude", "latitude"):
        return standard_name[:3]
    units = _squeezed_units(var)
    if units in _LON_UNITS:
        return "lon"
    if units in _LAT_UNITS:
        return "lat"
    # units other than degrees or radians (a projected grid's metres) rule out lon/lat, whatever the name
    if units and not units.startswith(("deg", "°")) and units not in _RADIAN_UNITS:
        return None
    axis = attr(var, "axis").upper()
    if axis == "X" or _LON_NAME.match(var.name):
        return "lon"
    if axis == "Y" or _LAT_NAME.match(var.name):
        return "lat"
    return None


def _dimension_coordinates(var, dim: str) -> list:
    """1-D variables on dimension ``dim`` in ``var``'s group and the groups above it, the one
    named like the dimension first, then the nearest group's."""
    found, group = [], var.group()
    while group is not None:
        found += [v for v in group.variables.values() if v.dimensions == (dim,)]
        group = group.parent
    return sorted(found, key=lambda v: v.name != dim)


def find_coordinates(var, path: pathlib.Path) -> dict[str, tuple[int, object]]:
    """``{"lon": (position, coordinate variable), "lat": (...)}`` for the dims of ``var``."""
    found = {}
    for position, dim in enumerate(var.dimensions):
        for coord in _dimension_coordinates(var, dim):
            kind = coordinate_kind(coord)
            if kind is not None and kind not in found:
                found[kind] = (position, coord)
                break
    if "lon" not in found or "lat" not in found:
        units = {c.name: attr(c, "units") for d in var.dimensions
                 for c in _dimension_coordinates(var, d)}
        shown = ", ".join(f"{k} in {v!r}" if v else f"{k} without units"
                          for k, v in units.items())
        raise ReadError(f"{path}: no 1-D lon/lat coordinates found for variable {var.name!r} "
                        f"on dimensions {var.dimensions}"
                        + (f" ({shown}; lon/lat need degrees_east / degrees_north, or "
                           "radians)" if shown else ""))
    used = {position for position, _ in found.values()}
    for position, dim in enumerate(var.dimensions):
        if position not in used and var.shape[position] != 1:
            raise ReadError(f"{path}: variable {var.name!r} has extra dimension {dim!r} of size "
                            f"{var.shape[position]}; only lon/lat (and size-1 dims) are supported")
    return found


def to_float(data) -> np.ndarray:
    """A plain float64 array with NaN where ``data`` is masked (fill / missing values)."""
    return np.ma.filled(np.ma.asanyarray(data).astype(np.float64), np.nan)


def read_grid(var, path, x: tuple[int, slice, bool], y: tuple[int, slice, bool]) -> np.ndarray:
    """Read a window of a 2-D grid variable from disk, in the normal order.

    Parameters
    ----------
    var : netCDF4.Variable
        The data variable; its dimensions other than x and y have size 1.
    path : path
        The file, for the error message.
    x, y : (position, file slice, flipped)
        Each axis: its dimension's position in ``var``, the slice of file indices to read, and
        whether the file stores it decreasing.

    Returns
    -------
    (ny, nx) float64
        Rows along increasing y, columns along increasing x; NaN where the file has no value.

    Raises
    ------
    ReadError
        The data cannot be read.
    """
    (xdim, xslice, xflip), (ydim, yslice, yflip) = x, y
    index: list = [0] * var.ndim  # the extra dimensions have size 1
    index[xdim], index[ydim] = xslice, yslice
    try:
        block = to_float(var[tuple(index)])
    except (OSError, RuntimeError, ValueError, IndexError) as exc:
        raise ReadError(f"{path}: cannot read variable {var.name!r} ({exc})") from None
    if xdim < ydim:
        block = block.T
    if yflip:
        block = block[::-1]
    if xflip:
        block = block[:, ::-1]
    return block


def coordinate_values(coord, path: pathlib.Path, kind: str) -> np.ndarray:
    """Values of a lon (``kind`` "lon") or lat coordinate variable, float64 degrees (radians
    converted); ReadError for missing values or latitudes beyond ±90°."""
    values = to_float(coord[:])
    if values.size < 2 or not np.all(np.isfinite(values)):
        raise ReadError(f"{path}: coordinate {coord.name!r} has missing values or < 2 nodes")
    if _squeezed_units(coord) in _RADIAN_UNITS:
        values = np.degrees(values)
    if kind == "lat":
        low, high = float(values.min()), float(values.max())
        if low < -90.0 - 1e-6 or high > 90.0 + 1e-6:
            raise ReadError(f"{path}: coordinate {coord.name!r} runs from {low:g} to {high:g}, "
                            "but latitudes lie within ±90°: are these the northings of "
                            "another CRS (then give its grid_mapping), or lon and lat swapped?")
        values = np.clip(values, -90.0, 90.0)
    return values


def _round(step: float) -> bool:
    """Whether a node spacing is a round number of degrees: 1/k° or k/2° (5′ = 1/12°, 15″ =
    1/240°, 0.25°, 2.5°)."""
    return step > 0 and any(abs(v - round(v)) <= 1e-4 * max(v, 1.0) and round(v) >= 1
                            for v in (1.0 / step, 2.0 * step))


def warn_if_radians(path, lon_coord, lat_coord, lon: np.ndarray, lat: np.ndarray) -> None:
    """Warn when coordinates said to be degrees look like radians: all within ±π and ±π/2,
    with node spacings that are not round in degrees but are once read as radians (a 5′ grid
    in radians is 0.0014544 "degrees" apart)."""
    if any(_squeezed_units(c) in _RADIAN_UNITS for c in (lon_coord, lat_coord)):
        return
    if not (np.abs(lon).max() <= math.pi and np.abs(lat).max() <= math.pi / 2):
        return
    steps = [float(np.median(np.diff(a))) for a in (lon, lat)]
    if any(_round(d) for d in steps) or not all(_round(math.degrees(d)) for d in steps):
        return
    warnings.warn(f"{path}: coordinates {lon_coord.name!r} {lon.min():.4g}..{lon.max():.4g} and "
                  f"{lat_coord.name!r} {lat.min():.4g}..{lat.max():.4g} are read as degrees, "
                  "but all lie within ±π and ±π/2: if they are radians, set their units "
                  'attribute to "radians" (meshviz converts them)', MeshvizWarning,
                  stacklevel=4)


def direction(var, path, positive: str | None) -> tuple[str, str]:
    """(``"down"`` if the values are depths else ``"up"``, how that was decided): ``positive``
    if given ("given"), else the variable's ``positive`` attribute or standard_name
    ("attribute"), else its name (:data:`DEPTH_NAMES` "depth name": down;
    :data:`HEIGHT_NAMES` "height name": up), else up ("assumed").

    Raises
    ------
    BathymetryError
        ``positive`` contradicts what the variable says of itself (meshing the land instead of
        the sea would follow).
    """
    said = attr(var, "positive").lower()
    standard_name = attr(var, "standard_name").lower()
    own = said if said in ("up", "down") else (
        "down" if standard_name in DOWN_STANDARD_NAMES else
        "up" if standard_name in UP_STANDARD_NAMES else None)
    if positive is None:
        if own is not None:
            return own, "attribute"
        name = var.name.lower()
        if name in DEPTH_NAMES:
            return "down", "depth name"
        return "up", ("height name" if name in HEIGHT_NAMES else "assumed")
    positive = str(positive).lower()
    if own is not None and positive != own:
        because = (f'positive = "{said}"' if said in ("up", "down")
                   else f'standard_name = "{standard_name}"')
        raise BathymetryError(
            f"{path}: --positive {positive} contradicts variable {var.name!r}, whose "
            f"{because} says its values are positive {own}; drop --positive (the file's "
            "attributes are used) or fix the file")
    return positive, "given"
