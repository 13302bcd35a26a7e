"""netCDF pieces the UGRID writers and readers share (mesh.nc, the D-Flow FM net file):
compressed variables, width dimensions, CF grid-mapping attributes, where each boundary edge
sits in the mesh's edge list, and opening a file for its summary."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

import netCDF4
import numpy as np
import pyproj

from meshviz.core.errors import ReadError, one_line

#: zlib level with the shuffle filter: higher levels shrink the file little for much more CPU
#: (docs/performance.md, "Constants and the measurements behind them").
LEVEL = 1
_WIDTH_NAMES = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


def crs_attrs(crs: pyproj.CRS) -> dict[str, Any]:
    """CF grid-mapping attributes plus the WKT under both names GDAL and CF tools read, and
    ``epsg_code`` ("EPSG:32630") where the CRS has one."""
    try:
        cf = crs.to_cf()
    except Exception:  # pyproj raises assorted errors for CRSs CF cannot describe
        cf = {}
    wkt = crs.to_wkt()
    out: dict[str, Any] = {}
    for key, value in cf.items():
        if isinstance(value, (str, int, float, np.number)):
            out[key] = value
        elif isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
            out[key] = np.asarray(value, dtype=float)  # e.g. LCC standard_parallel (35, 65)
    out["crs_wkt"] = wkt
    out["spatial_ref"] = wkt
    epsg = crs.to_epsg()
    if epsg:
        out["epsg_code"] = f"EPSG:{epsg}"
    out.setdefault("long_name", crs.name)
    return out


def width_dim(ds: netCDF4.Dataset, w: int, names: dict[int, str] | None = None) -> str:
    """The dimension of size ``w`` ("two", "three", ... or ``names[w]``), made when missing."""
    name = (names or {}).get(w) or _WIDTH_NAMES.get(w, f"n{w}")
    if name not in ds.dimensions:
        ds.createDimension(name, w)
    return name


def create_var(ds: netCDF4.Dataset, name: str, a: np.ndarray, dims: tuple[str, ...], attrs: dict,
               fill_value: Any = False) -> netCDF4.Variable:
    """A zlib-compressed variable holding ``a``; ``fill_value=False``: no _FillValue (every value
    written is real data; NaN stays NaN)."""
    # chunks of ≤ 2**20 rows: with one chunk a partial read (meshviz info) would decompress everything
    chunks = [min(len(ds.dimensions[d]), 1 << 20) or 1 for d in dims[:1]]
    chunks += [len(ds.dimensions[d]) for d in dims[1:]]
    v = ds.createVariable(name, a.dtype, dims, fill_value=fill_value, zlib=True,
                          complevel=LEVEL, shuffle=True, chunksizes=chunks)
    v.setncatts(attrs)
    v[...] = a
    return v


def boundary_edge_index(edges: np.ndarray, boundary: np.ndarray, n: int) -> np.ndarray:
    """(k,) index into ``edges`` (e, 2), sorted with i < j as :meth:`Mesh.edges` gives them, of
    each boundary edge (k, 2) in any orientation; ``n`` vertices."""
    keys = edges[:, 0] * n + edges[:, 1]
    b = np.sort(boundary, axis=1)
    return np.searchsorted(keys, b[:, 0] * n + b[:, 1])


def summarize_file(path: Path, summarize: Callable[[Path, netCDF4.Dataset], dict[str, Any]]) -> dict[str, Any]:
    """``summarize(path, ds)`` of the netCDF file at ``path``, open for reading with masking
    off (raw values) and closed after; ReadError when it is not a netCDF file."""
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ReadError(f"cannot read {path}: not a netCDF file ({one_line(exc)})") from exc
    try:
        ds.set_auto_mask(False)
        return summarize(path, ds)
    finally:
        ds.close()
