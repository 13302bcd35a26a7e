"""TPXO9 / TPXO10 atlas in netCDF: a grid file and one ``u_<constituent>_*.nc`` per constituent.

Layout (OSU, e.g. ``grid_tpxo9_atlas_30_v5.nc`` + ``u_m2_tpxo9_atlas_30_v5.nc``, or TPXO10's
``grid_tpxo10atlas_v2.nc`` + ``u_m2_tpxo10_atlas_30_v2.nc``), dimensions ``nx``, ``ny``:

- grid file: ``lon_z``, ``lon_u``, ``lon_v`` (nx) and ``lat_z``, ``lat_u``, ``lat_v`` (ny),
  degrees; depths ``hz``, ``hu``, ``hv`` (nx, ny) float32, m (0 on land); some versions add
  masks ``mz``, ``mu``, ``mv``.
- u file: ``con`` (the constituent name as characters), the u/v coordinates again, and
  ``uRe``, ``uIm``, ``vRe``, ``vIm`` (nx, ny) int32 with ``units = "centimeter^2/sec"``:
  **volume transports**, complex ``|U| e^{-ig}``, on the west (u) and south (v) faces of each
  z cell (``lon_u = lon_z − Δ/2``, ``lat_v = lat_z − Δ/2``).

Velocity = transport / ``hu`` (or ``hv``), the model's own depth at the face; a file whose
units are a velocity (cm/s, m/s) is taken as is. The two faces of each z cell are averaged to
its centre.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ReadError
from .currents import TidalCurrents, centre, lat_window, lon_window, unit_factor
from .ncutil import is_nc_with, open_nc, read_2d, text, values

U_VARS = ("uRe", "uIm", "vRe", "vIm")
GRID_VARS = ("lon_z", "lat_z", "hu", "hv")


def _is_u(p: Path) -> bool:
    return is_nc_with(p, U_VARS + ("lon_u", "lat_v"))


def _is_grid(p: Path) -> bool:
    return is_nc_with(p, GRID_VARS)


def find_files(path: Path, constituent: str | None = None) -> tuple[Path, Path] | None:
    """(grid file, u file of ``constituent``) from a directory or from the u file itself."""
    path = Path(path)
    if path.is_dir():
        ncs = sorted(p for p in path.iterdir() if p.is_file() and p.suffix == ".nc")
        grids = [p for p in ncs if p.name.lower().startswith("grid") and _is_grid(p)]
        con = (constituent or "m2").lower()
        us = [p for p in ncs if p.name.lower().startswith(f"u_{con}_") and _is_u(p)]
        if not us and constituent is None:  # detection: any u file will do
            us = [p for p in ncs if p.name.lower().startswith("u_") and _is_u(p)]
        return (grids[0], us[0]) if grids and us else None
    if _is_u(path):
        grids = [p for p in sorted(path.parent.glob("*.nc")) if p.name.lower().startswith("grid") and _is_grid(p)]
        return (grids[0], path) if grids else None
    return None


def detect(path: Path) -> bool:
    return find_files(path) is not None


def read(path: Path, constituent: str = "m2", bbox=None) -> TidalCurrents:
    """``constituent`` currents from a TPXO atlas netCDF directory (or u file) inside ``bbox``."""
    con = constituent.lower()
    found = find_files(Path(path), con)
    if found is None:
        raise ReadError(f"{path}: no TPXO atlas grid file and u_{con}_*.nc file found")
    grid_path, u_path = found
    with open_nc(grid_path) as g, open_nc(u_path) as uf:
        if "con" in uf.variables and text(uf["con"]) and text(uf["con"]) != con:
            raise ReadError(f"{u_path}: holds constituent {text(uf['con'])!r}, not {con!r}")
        lon_z, lat_z = values(g["lon_z"]), values(g["lat_z"])
        nx, ny = len(lon_z), len(lat_z)
        if uf["uRe"].shape != (nx, ny) or g["hu"].shape != (nx, ny):
            raise ReadError(f"{u_path}: uRe has shape {uf['uRe'].shape}, the grid {(nx, ny)} (nx, ny)")
        dlon = float(np.median(np.diff(lon_z)))
        periodic = abs(nx * dlon - 360.0) < 0.5 * dlon
        ii, lon_w = lon_window(lon_z, bbox)
        jj = lat_window(lat_z, bbox)
        east = (ii + 1) % nx  # the east face of z cell i is the u face of cell i + 1
        north = np.minimum(jj + 1, ny - 1)
        units = getattr(uf["uRe"], "units", None)
        factor, kind = unit_factor(units, str(u_path))

        def face(name, depth, mask, cols, rows):
            re = read_2d(uf[f"{name}Re"], cols, rows, True)
            im = read_2d(uf[f"{name}Im"], cols, rows, True)
            h = read_2d(g[depth], cols, rows, True)
            ok = np.isfinite(re) & np.isfinite(im) & (h > 0)
            if mask in g.variables:
                ok &= read_2d(g[mask], cols, rows, True) > 0
            q = factor * (np.where(ok, re, 0) + 1j * np.where(ok, im, 0))
            if kind == "transport":
                q = np.where(ok, q / np.where(ok, h, 1.0), 0)
            return q, ok

        u_w, ok_w = face("u", "hu", "mu", ii, jj)
        u_e, ok_e = face("u", "hu", "mu", east, jj)
        if not periodic:
            ok_e &= (ii + 1 < nx)[None, :]
        v_s, ok_s = face("v", "hv", "mv", ii, jj)
        v_n, ok_n = face("v", "hv", "mv", ii, north)
        ok_n &= (jj + 1 < ny)[:, None]
        hz = read_2d(g["hz"], ii, jj, True) if "hz" in g.variables else np.ones((len(jj), len(ii)))
        wet = hz > 0
    u, ok_u = centre(u_w, ok_w, u_e, ok_e)
    v, ok_v = centre(v_s, ok_s, v_n, ok_n)
    valid = ok_u & ok_v & wet
    read_as = f"transport ({units}) / model depth hu, hv" if kind == "transport" else f"velocity ({units})"
    return TidalCurrents(lon_w, lat_z[jj], np.where(valid, u, 0), np.where(valid, v, 0), valid,
                         con, "tpxo-atlas", f"{grid_path}, {u_path}", read_as)
