"""FES2014 / FES2022 currents in netCDF: one eastward and one northward file per constituent.

Layout (AVISO, FES2014 ``eastward_velocity/m2.nc`` and ``northward_velocity/m2.nc``):
dimensions ``lat``, ``lon``; coordinates ``lat`` (degrees_north) and ``lon`` (degrees_east,
0..360); the eastward file holds ``Ua`` (amplitude, ``cm/s``) and ``Ug`` (phase lag, degrees),
the northward file ``Va`` and ``Vg``, all (lat, lon), with fill values on land. The complex
amplitude is ``Ua·e^{-i·Ug}``: these are **velocities**, on one grid (no staggering).

``--tides`` may name the folder holding ``eastward_velocity/`` and ``northward_velocity/``
(files ``<con>.nc`` or ``<con>_fes2022.nc``), one of the two files (the other is found by the
same name in the other folder), or a folder holding both files.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ...errors import ReadError
from .currents import TidalCurrents, lat_window, lon_window, unit_factor
from .ncutil import is_nc_with, open_nc, read_2d, values

EAST, NORTH = ("Ua", "Ug"), ("Va", "Vg")


def _con_of(p: Path) -> str:
    return re.split(r"[_.]", p.name.lower())[0]


def find_files(path: Path, constituent: str | None = None) -> tuple[Path, Path] | None:
    """(eastward file, northward file) for ``constituent`` (any one when None)."""
    path = Path(path)
    want = None if constituent is None else constituent.lower()

    def pick(d: Path, names) -> list[Path]:
        if not d.is_dir():
            return []
        return [p for p in sorted(d.glob("*.nc")) if (want is None or _con_of(p) == want)
                and is_nc_with(p, names)]

    if path.is_dir():
        for east_dir, north_dir in ((path / "eastward_velocity", path / "northward_velocity"), (path, path)):
            es, ns = pick(east_dir, EAST), pick(north_dir, NORTH)
            for e in es:
                match = [n for n in ns if _con_of(n) == _con_of(e)]
                if match:
                    return e, match[0]
        return None
    if is_nc_with(path, EAST) or is_nc_with(path, NORTH):
        east = is_nc_with(path, EAST)
        other_dir = path.parent.parent / ("northward_velocity" if east else "eastward_velocity")
        for d in (other_dir, path.parent):
            cands = [p for p in pick(d, NORTH if east else EAST) if _con_of(p) == _con_of(path)]
            if cands:
                return (path, cands[0]) if east else (cands[0], path)
    return None


def detect(path: Path) -> bool:
    return find_files(path) is not None


def _component(path: Path, names, bbox):
    with open_nc(path) as ds:
        if "lon" not in ds.variables or "lat" not in ds.variables:
            raise ReadError(f"{path}: no lon / lat coordinate variables")
        lon, lat = values(ds["lon"]), values(ds["lat"])
        flip = lat.size > 1 and lat[1] < lat[0]
        lat_inc = lat[::-1] if flip else lat
        ii, lon_w = lon_window(lon, bbox)
        jj_inc = lat_window(lat_inc, bbox)
        jj = (len(lat) - 1 - jj_inc) if flip else jj_inc
        amp_var, pha_var = ds[names[0]], ds[names[1]]
        lon_first = amp_var.dimensions[0] in ("lon", "longitude", "x")
        amp = read_2d(amp_var, ii, jj, lon_first)
        pha = read_2d(pha_var, ii, jj, lon_first)
        factor, kind = unit_factor(getattr(amp_var, "units", None), str(path), default="cm/s")
        if kind != "velocity":
            raise ReadError(f"{path}: {names[0]} has units {amp_var.units!r}; FES currents are velocities")
    ok = np.isfinite(amp) & np.isfinite(pha) & ~((amp == 0) & (pha == 0))
    q = np.where(ok, factor * np.where(ok, amp, 0) * np.exp(-1j * np.radians(np.where(ok, pha, 0))), 0)
    return lon_w, lat_inc[jj_inc], q, ok


def read(path: Path, constituent: str = "m2", bbox=None) -> TidalCurrents:
    """``constituent`` currents from FES eastward / northward velocity files inside ``bbox``."""
    con = constituent.lower()
    found = find_files(Path(path), con)
    if found is None:
        raise ReadError(f"{path}: no FES eastward (Ua, Ug) and northward (Va, Vg) files for {con!r}")
    east, north = found
    lon, lat, u, ok_u = _component(east, EAST, bbox)
    lon2, lat2, v, ok_v = _component(north, NORTH, bbox)
    if lon.shape != lon2.shape or lat.shape != lat2.shape or not (np.allclose(lon, lon2) and np.allclose(lat, lat2)):
        raise ReadError(f"{east} and {north} are not on the same grid")
    valid = ok_u & ok_v
    return TidalCurrents(lon, lat, np.where(valid, u, 0), np.where(valid, v, 0), valid, con, "fes",
                         f"{east}, {north}", "velocity (amplitude cm/s, phase degrees)")
