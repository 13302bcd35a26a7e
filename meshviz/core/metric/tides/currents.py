"""Complex current amplitudes of one constituent on a lon/lat grid, as every reader returns them.

Helpers shared by the readers: the bbox window of a (possibly global, 0–360°) longitude axis,
C-grid faces averaged to cell centres, and the units that tidal files use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ReadError
from .ellipse import Ellipses, covariance, ellipse

#: Degrees of margin read around the requested bbox, so bilinear sampling at its edge has data.
MARGIN_DEG = 0.5

#: Unit strings found in tidal files → (factor to SI, kind). Transports are m²/s, currents m/s.
UNITS = {
    "m^2/s": (1.0, "transport"), "m**2/s": (1.0, "transport"), "m2/s": (1.0, "transport"),
    "m2 s-1": (1.0, "transport"), "m^2 s^-1": (1.0, "transport"),
    "cm^2/s": (1e-4, "transport"), "centimeter^2/sec": (1e-4, "transport"),
    "cm**2/s": (1e-4, "transport"), "cm2/s": (1e-4, "transport"), "cm2 s-1": (1e-4, "transport"),
    "m/s": (1.0, "velocity"), "m s-1": (1.0, "velocity"), "m.s-1": (1.0, "velocity"),
    "meter/sec": (1.0, "velocity"), "cm/s": (1e-2, "velocity"), "cm s-1": (1e-2, "velocity"),
    "cm.s-1": (1e-2, "velocity"), "centimeter/sec": (1e-2, "velocity"),
}


def unit_factor(units: str | None, where: str, default: str | None = None) -> tuple[float, str]:
    """(factor to SI, 'transport' | 'velocity') for a units attribute; ReadError if unknown."""
    key = (units or default or "").strip().lower()
    if key in UNITS:
        return UNITS[key]
    raise ReadError(f"{where}: unknown current units {units!r} "
                    f"(expected one of {', '.join(sorted(set(UNITS)))})")


@dataclass(frozen=True, eq=False)
class TidalCurrents:
    """One constituent's depth-averaged current on a regular lon/lat grid (cell centres).

    Attributes
    ----------
    lon : (nx,) float64
        Longitudes, degrees east, strictly increasing, continuous (may exceed 180).
    lat : (ny,) float64
        Latitudes, degrees north, strictly increasing.
    u, v : (ny, nx) complex128
        Eastward and northward velocity amplitudes, m/s, ``|U| e^{-i g}`` (0 where invalid).
    valid : (ny, nx) bool
        Where the model has water and a current.
    constituent : str
        Lower-case constituent name, e.g. "m2".
    format : str
        Name of the reader (see :data:`meshviz.core.metric.tides.formats.FORMATS`).
    source : str
        The file(s) read.
    read_as : str
        What the file holds and how it became a velocity, e.g. "transport (cm^2/s) / model depth".
    """

    lon: np.ndarray
    lat: np.ndarray
    u: np.ndarray
    v: np.ndarray
    valid: np.ndarray
    constituent: str
    format: str
    source: str
    read_as: str

    def __post_init__(self) -> None:
        shape = (len(self.lat), len(self.lon))
        for name in ("u", "v", "valid"):
            if getattr(self, name).shape != shape:
                raise ReadError(f"{self.source}: {name} has shape {getattr(self, name).shape}, "
                                f"expected {shape}")
        if not self.valid.any():
            raise ReadError(f"{self.source}: no valid {self.constituent.upper()} current inside the bbox")

    def ellipses(self) -> Ellipses:
        """Foreman's ellipse parameters at every node (NaN where invalid)."""
        e = ellipse(self.u, self.v)
        bad = ~self.valid
        return Ellipses(*(np.where(bad, np.nan, a) for a in (e.major, e.minor, e.inclination, e.phase)))

    def covariance(self) -> np.ndarray:
        """(ny, nx, 3) second-moment tensor [⟨uu⟩, ⟨uv⟩, ⟨vv⟩], m²/s², 0 where invalid."""
        return np.where(self.valid[..., None], covariance(self.u, self.v), 0.0)


def lon_window(lon: np.ndarray, bbox, margin: float = MARGIN_DEG) -> tuple[np.ndarray, np.ndarray]:
    """Indices into ``lon`` (source order, in runs) covering ``bbox``'s W..E, and those
    longitudes made continuous with the bbox (e.g. 350° → −10° for a bbox at −20..13).

    A global grid (0..360) is cut in two runs joined across its seam. ``bbox`` None takes all.
    """
    lon = np.asarray(lon, float)
    if bbox is None:
        return np.arange(len(lon)), lon
    w, e = bbox[0] - margin, bbox[1] + margin
    shifted = w + (lon - w) % 360.0
    idx = np.flatnonzero(shifted <= e)
    if idx.size == 0:
        raise ReadError(f"the tidal file has no longitude within {bbox[0]:g}..{bbox[1]:g}")
    order = np.argsort(shifted[idx], kind="stable")
    return idx[order], shifted[idx[order]]


def lat_window(lat: np.ndarray, bbox, margin: float = MARGIN_DEG) -> np.ndarray:
    """Indices of ``lat`` (increasing) within bbox's S..N plus a margin."""
    lat = np.asarray(lat, float)
    if bbox is None:
        return np.arange(len(lat))
    idx = np.flatnonzero((lat >= bbox[2] - margin) & (lat <= bbox[3] + margin))
    if idx.size == 0:
        raise ReadError(f"the tidal file has no latitude within {bbox[2]:g}..{bbox[3]:g}")
    return idx


def runs(idx: np.ndarray) -> list[slice]:
    """``idx`` as consecutive slices (so a netCDF variable is read in a few contiguous blocks)."""
    if idx.size == 0:
        return []
    cut = np.flatnonzero(np.diff(idx) != 1) + 1
    return [slice(int(p[0]), int(p[-1]) + 1) for p in np.split(idx, cut)]


def centre(a: np.ndarray, ok_a: np.ndarray, b: np.ndarray, ok_b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The mean of two face values where both are valid, the valid one where one is, and
    (0, False) where neither is: Arakawa-C faces brought to their cell's centre."""
    n = ok_a.astype(float) + ok_b.astype(float)
    total = np.where(ok_a, a, 0) + np.where(ok_b, b, 0)
    return np.where(n > 0, total / np.maximum(n, 1.0), 0), n > 0


def faces_to_centres(q: np.ndarray, ok: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`centre` of each cell's two faces along ``axis`` (1: u on west faces, 0: v on south
    faces): the last cell's far face lies outside the array, so it takes its near face alone."""
    nxt = [slice(None), slice(None)]
    nxt[axis] = slice(1, None)
    pad = [(0, 0), (0, 0)]
    pad[axis] = (0, 1)
    q2 = np.pad(q[tuple(nxt)], pad)
    ok2 = np.pad(ok[tuple(nxt)], pad)
    return centre(q, ok, q2, ok2)
