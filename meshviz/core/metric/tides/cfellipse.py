"""Current ellipses already computed, in a plain CF netCDF file.

Layout: 1-D coordinate variables ``lat`` (units degrees_north) and ``lon`` (degrees_east); on
(lat, lon):

- ``semi_major_axis``: the largest current speed, m s-1 (or cm s-1, as its ``units`` say);
- ``semi_minor_axis``: same units, signed, > 0 when the current turns counter-clockwise
  (|minor| is what the metric uses);
- ``inclination``: direction of the major axis, degrees counter-clockwise from east
  (``units = "radian"`` is also accepted);
- optionally ``phase`` (degrees) and a global attribute ``constituent`` (e.g. "m2").

Names used by other tools are accepted too: ``major``/``minor``, and Xu's ``SEMA``, ``SEMI``,
``INC``, ``PHA``. Fill values and NaN mark land. The ellipse is turned back into complex
amplitudes (phase 0 when absent), so it goes through the same path as the model files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ReadError
from .currents import TidalCurrents, lat_window, lon_window, unit_factor
from .ellipse import from_ellipse
from .ncutil import open_nc, read_2d, values

ALIASES = {
    "major": ("semi_major_axis", "major", "sema", "semimajor"),
    "minor": ("semi_minor_axis", "minor", "semi", "semiminor"),
    "inclination": ("inclination", "inc", "incl"),
    "phase": ("phase", "pha"),
}
LAT_NAMES, LON_NAMES = ("lat", "latitude", "y"), ("lon", "longitude", "x")


def _find(ds, key):
    names = {n.lower(): n for n in ds.variables}
    for alias in ALIASES[key]:
        if alias in names:
            return ds[names[alias]]
    return None


def _coord(ds, names, unit_prefix):
    for v in ds.variables.values():
        if v.ndim == 1 and (v.name.lower() in names or str(getattr(v, "units", "")).lower().startswith(unit_prefix)):
            return v
    return None


def detect(path: Path) -> bool:
    path = Path(path)
    if not path.is_file():
        return False
    from .ncutil import is_nc_with

    if not is_nc_with(path, ()):
        return False
    try:
        with open_nc(path) as ds:
            return all(_find(ds, k) is not None for k in ("major", "minor", "inclination"))
    except ReadError:
        return False


def read(path: Path, constituent: str = "m2", bbox=None) -> TidalCurrents:
    """Ellipses of ``constituent`` from a CF netCDF file inside ``bbox``."""
    path = Path(path)
    con = constituent.lower()
    with open_nc(path) as ds:
        have = str(getattr(ds, "constituent", "") or "").strip().lower()
        if have and have != con:
            raise ReadError(f"{path}: holds constituent {have!r}, not {con!r}")
        v = {k: _find(ds, k) for k in ALIASES}
        missing = [k for k in ("major", "minor", "inclination") if v[k] is None]
        if missing:
            raise ReadError(f"{path}: no {', '.join(missing)} variable "
                            f"(looked for {', '.join(a for k in missing for a in ALIASES[k])})")
        lat_v, lon_v = _coord(ds, LAT_NAMES, "degrees_n"), _coord(ds, LON_NAMES, "degrees_e")
        if lat_v is None or lon_v is None:
            raise ReadError(f"{path}: no 1-D lat / lon coordinate variables")
        lat, lon = values(lat_v), values(lon_v)
        flip = lat.size > 1 and lat[1] < lat[0]
        lat_inc = lat[::-1] if flip else lat
        ii, lon_w = lon_window(lon, bbox)
        jj_inc = lat_window(lat_inc, bbox)
        jj = (len(lat) - 1 - jj_inc) if flip else jj_inc
        lon_first = v["major"].dimensions[0] == lon_v.name
        arrays = {k: (None if var is None else read_2d(var, ii, jj, lon_first)) for k, var in v.items()}
        factor, kind = unit_factor(getattr(v["major"], "units", None), str(path), default="m/s")
        if kind != "velocity":
            raise ReadError(f"{path}: semi-major axis in {v['major'].units!r}; expected a speed")
        inc_units = str(getattr(v["inclination"], "units", "degrees")).lower()
        inc = arrays["inclination"]
        if inc_units.startswith("rad"):
            inc = np.degrees(inc)
    major, minor = factor * arrays["major"], factor * arrays["minor"]
    phase = arrays["phase"] if arrays["phase"] is not None else np.zeros_like(major)
    ok = np.isfinite(major) & np.isfinite(minor) & np.isfinite(inc) & np.isfinite(phase)
    if (np.abs(np.where(ok, minor, 0)) > np.where(ok, major, 0) * (1 + 1e-6) + 1e-9).any():
        raise ReadError(f"{path}: |semi-minor axis| exceeds the semi-major axis")
    u, v_ = from_ellipse(np.where(ok, major, 0), np.where(ok, minor, 0), np.where(ok, inc, 0),
                         np.where(ok, phase, 0))
    return TidalCurrents(lon_w, lat_inc[jj_inc], np.where(ok, u, 0), np.where(ok, v_, 0), ok, con,
                         "ellipse", str(path), "ellipse parameters (semi-axes, inclination)")
