"""A synthetic tidal model for the readers' tests: a uniform current (u = 0.8, v = 0.3i m/s:
an ellipse of semi-axes 0.8 and 0.3, clockwise (v = −0.3 sin ωt), along the east) over a depth that
varies across every cell (so a transport divided by the wrong face depth shows), land in the
north-east corner. Written in each layout by tests/synthetic_tides.py."""

from __future__ import annotations

import numpy as np

from tests import synthetic_tides as syn

U, V = 0.8 + 0j, 0.3j


def current(con, lon, lat):
    s = 1.0 if con == "m2" else 0.5
    return np.full(np.shape(lon), s * U), np.full(np.shape(lon), s * V)


def model(step: float = 0.1) -> syn.SyntheticModel:
    lon = np.arange(-9.0 + step / 2, -3.0, step)
    lat = np.arange(53.0 + step / 2, 56.0, step)
    LON, LAT = np.meshgrid(lon, lat)
    depth = 20.0 + 30.0 * (LON + 9.0) ** 2 + 10.0 * (LAT - 53.0)
    depth = np.where((LON > -4.0) & (LAT > 55.0), -5.0, depth)
    return syn.SyntheticModel(lon, lat, depth, current)


def check(currents, scale: float = 1.0, land_lonlat=(-3.5, 55.5)) -> None:
    """Every valid node holds the model's current; the land corner holds none."""
    e = currents.ellipses()
    ok = currents.valid
    assert ok.sum() > 0.8 * ok.size
    np.testing.assert_allclose(e.major[ok], 0.8 * scale, rtol=2e-3)
    np.testing.assert_allclose(e.minor[ok], -0.3 * scale, rtol=5e-3)
    incl = e.inclination[ok]
    np.testing.assert_allclose(np.minimum(incl, 180.0 - incl), 0.0, atol=0.2)
    i = int(np.argmin(np.abs((currents.lon - land_lonlat[0] + 180.0) % 360.0 - 180.0)))  # 0–360 files
    j = int(np.argmin(np.abs(currents.lat - land_lonlat[1])))
    assert not ok[j, i]
