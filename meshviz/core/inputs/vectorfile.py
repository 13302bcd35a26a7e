"""Vector files (Shapefile, GeoPackage, GeoJSON, GMT, anything GDAL's OGR reads) as shapely
geometries in lon/lat degrees, for coastline and domain files.

Reading needs pyogrio (the ``coastline`` extra); it is imported only here, when a file is read,
and only after the file was found, so a missing file is reported as missing whatever is
installed. Coordinates are taken as WGS 84 lon/lat unless the file declares another CRS (then
they are transformed). Longitudes are brought next to the region asked for: a region across
the antimeridian (175..185) gets the file's features at −180..−175 shifted by +360°, so that
they line up with the bathymetry (see :mod:`meshviz.core.inputs.bathymetry`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
import shapely

from ..errors import ReadError, one_line

__all__ = ["VectorData", "read_vector", "check_vector_path"]


@dataclass(frozen=True, eq=False)
class VectorData:
    """What a vector file holds inside a region.

    Attributes
    ----------
    geoms : (g,) object array of shapely geometries
        In lon/lat degrees, none empty, longitudes next to the region.
    values : (g,) array or None
        The attribute ``field`` of each geometry, when a field was asked for.
    fields : tuple of str
        Every attribute field of the layer.
    """

    geoms: np.ndarray
    values: np.ndarray | None
    fields: tuple[str, ...]


def check_vector_path(path, what: str) -> Path:
    """``path`` as a Path if it exists; ReadError ("<what> file not found: ...") if not."""
    path = Path(path)
    if not path.exists():  # a directory may be fine: OGR reads a folder of shapefiles
        raise ReadError(f"{what} file not found: {path}")
    return path


def read_vector(path, region=None, *, field: str | None = None, what: str = "coastline"
                ) -> VectorData:
    """The geometries of the first layer of ``path`` inside ``region``.

    Parameters
    ----------
    path : str or os.PathLike
    region : (west, east, south, north), optional
        Degrees; ``east`` may exceed 180 (a region across the antimeridian). Features are
        filtered by it when the file is in lon/lat (a coarse filter: geometries are not
        clipped here).
    field : str, optional
        An attribute to return per geometry (e.g. a boundary tag); ReadError listing the
        fields if the layer has no such field.
    what : str
        "coastline" or "domain": how messages name the file.

    Raises
    ------
    ReadError
        Missing or unreadable file, pyogrio not installed, unknown ``field``.
    """
    path = check_vector_path(path, what)
    try:
        import pyogrio  # only needed here: keep it out of `import meshviz.core`
    except ImportError:
        raise ReadError(f"reading the {what} file {path} needs pyogrio: pip install "
                        "'meshviz[coastline]'") from None
    try:
        info = pyogrio.read_info(os.fspath(path))
        crs_text = info.get("crs")
        lonlat = not crs_text or pyproj.CRS.from_user_input(crs_text).is_geographic
        fields = tuple(str(f) for f in info.get("fields", ()))
    except Exception as exc:  # pyogrio / GDAL / pyproj raise their own error types
        raise ReadError(f"{path}: not a readable vector file ({one_line(exc)})") from None
    if field is not None and field not in fields:
        raise ReadError(f"{path}: no attribute field {field!r} (fields: "
                        f"{', '.join(fields) or 'none'})")
    # the bbox filter is in the layer's CRS and cannot wrap: lon/lat (or no CRS) within ±180° only
    bbox = None
    if region is not None and lonlat and -180.0 <= region[0] and region[1] <= 180.0:
        w, e, s, n = (float(v) for v in region)
        bbox = (w, s, e, n)
    try:
        meta, _, wkb, field_data = pyogrio.raw.read(
            os.fspath(path), read_geometry=True, bbox=bbox,
            columns=[field] if field is not None else [])
    except Exception as exc:
        raise ReadError(f"{path}: not a readable vector file ({one_line(exc)})") from None
    keep = np.array([g is not None for g in wkb], bool)
    geoms = shapely.from_wkb(np.asarray(wkb, dtype=object)[keep]) if keep.any() else \
        np.array([], dtype=object)
    values = None
    if field is not None:
        values = np.asarray(field_data[0], dtype=object)[keep]
    nonempty = ~shapely.is_empty(geoms)
    geoms = geoms[nonempty]
    values = None if values is None else values[nonempty]
    geoms = _to_lonlat(geoms, meta.get("crs"), path)
    if region is not None and len(geoms):
        geoms = _next_to(geoms, float(region[0]), float(region[1]))
    return VectorData(geoms, values, fields)


def _to_lonlat(geoms, crs_text, path):
    """Geometries in lon/lat degrees: transformed when the file declares another CRS."""
    if not crs_text or not len(geoms):
        return geoms
    try:
        crs = pyproj.CRS.from_user_input(crs_text)
    except pyproj.exceptions.CRSError:
        return geoms
    if crs.is_geographic and crs.equals(pyproj.CRS.from_epsg(4326), ignore_axis_order=True):
        return geoms
    t = pyproj.Transformer.from_crs(crs, 4326, always_xy=True)
    return shapely.transform(geoms, lambda xy: np.column_stack(t.transform(xy[:, 0], xy[:, 1])))


def _next_to(geoms, west: float, east: float):
    """Each geometry shifted by a multiple of 360° of longitude so that its middle is nearest
    to the middle of [west, east] (a file in −180..180 and a region of 175..185)."""
    bounds = shapely.bounds(geoms)
    middle = 0.5 * (bounds[:, 0] + bounds[:, 2])
    shift = 360.0 * np.round((0.5 * (west + east) - middle) / 360.0)
    if not shift.any():
        return geoms
    out = geoms.copy()
    for k in np.flatnonzero(shift):
        out[k] = shapely.transform(geoms[k], lambda xy, d=shift[k]: xy + [d, 0.0])
    return out
