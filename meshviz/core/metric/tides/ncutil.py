"""Small netCDF helpers shared by the tidal readers (netCDF4 is imported when a file is read)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ReadError, one_line
from .currents import runs


def open_nc(path: Path):
    """A netCDF4.Dataset, or ReadError naming the file."""
    import netCDF4

    try:
        return netCDF4.Dataset(path)
    except (OSError, RuntimeError) as exc:
        raise ReadError(f"cannot read {path} as netCDF ({one_line(exc)})") from None


def is_nc_with(path: Path, names: tuple[str, ...]) -> bool:
    """Whether ``path`` is a netCDF file holding all variables ``names``."""
    if not Path(path).is_file():
        return False
    try:
        with Path(path).open("rb") as fh:
            magic = fh.read(4)
        if magic[:3] != b"CDF" and magic != b"\x89HDF":
            return False
        with open_nc(path) as ds:
            return all(n in ds.variables for n in names)
    except (OSError, ReadError):
        return False


def values(var, *index) -> np.ndarray:
    """float64 values of ``var[index]`` with fill / missing values as NaN."""
    a = var[index] if index else var[:]
    return np.ma.filled(np.ma.asarray(a).astype(float), np.nan)


def read_2d(var, ii: np.ndarray, jj: np.ndarray, lon_first: bool) -> np.ndarray:
    """(len(jj), len(ii)) float64 of a 2-D variable at longitude indices ``ii`` (any order, read
    in contiguous runs) and latitude indices ``jj``; ``lon_first`` when stored (lon, lat)."""
    lo, hi = int(jj.min()), int(jj.max()) + 1
    blocks = []
    for s in runs(np.sort(ii)):
        blocks.append(values(var, s, slice(lo, hi)).T if lon_first else values(var, slice(lo, hi), s))
    block = np.concatenate(blocks, axis=1)
    cols = np.searchsorted(np.sort(ii), ii)
    return block[jj - lo][:, cols]


def text(var) -> str:
    """A char / string variable (e.g. TPXO's ``con``) as a stripped lower-case str."""
    raw = np.asarray(var[:])
    if raw.dtype.kind in ("S", "U"):
        parts = [x.decode("ascii", "replace") if isinstance(x, bytes) else str(x) for x in raw.ravel()]
        return "".join(parts).strip().lower()
    return str(raw).strip().lower()
