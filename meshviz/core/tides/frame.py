"""From true east/north to the projected grid's x/y: the projection's local Jacobian.

A current given as (eastward, northward) components must be turned into the grid's frame:
true north is rotated from grid north by the meridian convergence γ (in UTM ≈ Δλ·sin φ, about
15° at 20°W, 60°N in zone 30), and a non-conformal projection also shears. Both are in the
Jacobian J = ∂(x, y)/∂(east, north), built here from pyproj's ``Proj.get_factors``: its columns
are the images of a true metre east (direction (∂x/∂λ, ∂y/∂λ), length the parallel scale k) and
north (direction (∂x/∂φ, ∂y/∂φ), length the meridional scale h).
"""

from __future__ import annotations

import numpy as np
import pyproj


def _factors(crs, lon, lat):
    return pyproj.Proj(crs).get_factors(np.asarray(lon, float), np.asarray(lat, float), errcheck=False)


def jacobian(crs, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """S + (2, 2) J with ``J @ (de, dn)`` the projected displacement (m) of a true one (m)."""
    f = _factors(crs, lon, lat)
    ex, ey = np.asarray(f.dx_dlam, float), np.asarray(f.dy_dlam, float)
    nx, ny = np.asarray(f.dx_dphi, float), np.asarray(f.dy_dphi, float)
    k, h = np.asarray(f.parallel_scale, float), np.asarray(f.meridional_scale, float)
    ne, nn = np.hypot(ex, ey), np.hypot(nx, ny)
    col_e = np.stack([ex, ey], -1) * (k / ne)[..., None]
    col_n = np.stack([nx, ny], -1) * (h / nn)[..., None]
    return np.stack([col_e, col_n], axis=-1)


def meridian_convergence(crs, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """pyproj's meridian convergence γ, degrees: true north points γ counter-clockwise from grid
    north (in UTM γ < 0 west of the central meridian in the north), so a direction θ from east
    on the ellipsoid is θ + γ from the grid's x axis."""
    return np.asarray(_factors(crs, lon, lat).meridian_convergence, float)


def jacobian_on_grid(crs, lon: np.ndarray, lat: np.ndarray, step: int = 8) -> np.ndarray:
    """:func:`jacobian` at (ny, nx) nodes, evaluated on every ``step``-th node and interpolated
    bilinearly: it varies on the scale of the whole projection."""
    ny, nx = lon.shape
    jj = np.unique(np.r_[np.arange(0, ny, step), ny - 1])
    ii = np.unique(np.r_[np.arange(0, nx, step), nx - 1])
    from scipy.interpolate import RegularGridInterpolator

    coarse = jacobian(crs, lon[np.ix_(jj, ii)], lat[np.ix_(jj, ii)]).reshape(len(jj), len(ii), 4)
    J, I = np.meshgrid(np.arange(ny, dtype=float), np.arange(nx, dtype=float), indexing="ij")
    interp = RegularGridInterpolator((jj.astype(float), ii.astype(float)), coarse)
    return interp(np.stack([J.ravel(), I.ravel()], -1)).reshape(ny, nx, 2, 2)
