"""Depth resampled onto a regular projected grid, and its gradient in true metres.

∇D is needed in metres (eqs 5, 7). We resample the geographic grid bilinearly onto a regular grid
of the projected CRS, take central differences there (``numpy.gradient``), and convert the
gradient from per projected metre to per true metre by multiplying by the point scale factor k
(a conformal projection stretches all directions by k, so directions are unchanged).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.interpolate import RegularGridInterpolator

from .bathymetry import Bathymetry
from .errors import BathymetryError, ParameterError
from .projection import Projector, degrees_to_metres

#: Largest projected grid we build (nodes); about 100 MB of float64 fields.
MAX_GRID_NODES = 6_000_000


def _scale_on_grid(projector: Projector, lon: np.ndarray, lat: np.ndarray, step: int = 8) -> np.ndarray:
    """Point scale factor on the (ny, nx) node lon/lat, evaluated on every ``step``-th node and
    interpolated bilinearly: k varies on the scale of the whole projection (for UTM by 1e-4 over
    100 km): measured within 4e-6 of pyproj over the paper's box, at 1/64 of the cost."""
    ny, nx = lon.shape
    jj = np.unique(np.r_[np.arange(0, ny, step), ny - 1])
    ii = np.unique(np.r_[np.arange(0, nx, step), nx - 1])
    coarse = projector.scale_factor(lon[np.ix_(jj, ii)], lat[np.ix_(jj, ii)])
    rows = np.stack([np.interp(np.arange(ny), jj, coarse[:, c]) for c in range(len(ii))], axis=1)
    return np.stack([np.interp(np.arange(nx), ii, rows[r]) for r in range(ny)])


@dataclass(frozen=True, eq=False)
class ProjectedGrid:
    """Depth and its gradient on a regular grid of the projected CRS.

    Attributes
    ----------
    x : (nx,) float64
        Node abscissae, metres of ``projector.crs``, regular spacing ``dx``.
    y : (ny,) float64
        Node ordinates, metres, regular spacing ``dy``.
    elevation : (ny, nx) float64
        Bilinearly resampled elevation, metres, positive up; NaN where the source had no data.
    depth : (ny, nx) float64
        D = max(−elevation, 0), metres (0 on land and where data is missing).
    grad : (ny, nx, 2) float64
        ∇D per **true** metre (dimensionless slope), components along +x and +y.
    scale : (ny, nx) float64
        Point scale factor k of the projection at each node.
    projector : Projector
    """

    x: np.ndarray
    y: np.ndarray
    elevation: np.ndarray
    depth: np.ndarray
    grad: np.ndarray
    scale: np.ndarray
    projector: Projector

    @property
    def crs(self):
        return self.projector.crs

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def dy(self) -> float:
        return float(self.y[1] - self.y[0])

    @property
    def shape(self) -> tuple[int, int]:
        return self.depth.shape

    @cached_property
    def _stack(self) -> np.ndarray:
        # One contiguous (ny, nx, 4) array so point sampling gathers all fields in one pass.
        return np.ascontiguousarray(
            np.stack([self.depth, self.grad[..., 0], self.grad[..., 1], self.scale], axis=-1)
        )

    def sample(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bilinear D (m), ∇D (n, 2) per true metre and k at points ``xy`` (n, 2) metres.

        Points outside the grid take the value of the nearest edge node.
        """
        v = self.sample_field(self._stack, xy)
        return v[:, 0], v[:, 1:3], v[:, 3]

    def sample_field(self, field: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Bilinear sample of any (ny, nx, c) node field at points (n, 2) → (n, c).

        Points outside the grid take the value of the nearest edge node.
        """
        xy = np.asarray(xy, float).reshape(-1, 2)
        ny, nx = field.shape[:2]
        fx = np.clip((xy[:, 0] - self.x[0]) / self.dx, 0.0, nx - 1.000001)
        fy = np.clip((xy[:, 1] - self.y[0]) / self.dy, 0.0, ny - 1.000001)
        i = fx.astype(np.int64)
        j = fy.astype(np.int64)
        tx = (fx - i)[:, None]
        ty = (fy - j)[:, None]
        flat = field.reshape(ny * nx, -1)
        k = j * nx + i
        # np.take on a 2-D (nodes, c) array is several times faster than 3-D fancy indexing.
        v00, v01 = np.take(flat, k, axis=0), np.take(flat, k + 1, axis=0)
        v10, v11 = np.take(flat, k + nx, axis=0), np.take(flat, k + nx + 1, axis=0)
        return (v00 + (v01 - v00) * tx) * (1 - ty) + (v10 + (v11 - v10) * tx) * ty

    @classmethod
    def from_bathymetry(
        cls, bathy: Bathymetry, projector: Projector, spacing: float | None = None
    ) -> "ProjectedGrid":
        """Resample ``bathy`` onto a regular grid covering its bbox in ``projector.crs``.

        ``spacing`` (m) defaults to the finest source spacing over the bbox (the east–west
        spacing at the latitude farthest from the equator), so no source detail is lost.
        """
        w, e, s, n = bathy.bbox
        if spacing is None:
            dlon = float(np.median(np.diff(bathy.lon)))
            dlat = float(np.median(np.diff(bathy.lat)))
            far = max(abs(s), abs(n))
            sx, sy = degrees_to_metres(dlon, dlat, min(far, 85.0))
            spacing = min(sx, sy)
        # Outline of the bbox, densified, to find its projected extent.
        t = np.linspace(0.0, 1.0, 201)
        blon = np.concatenate([w + (e - w) * t, np.full_like(t, e), e - (e - w) * t, np.full_like(t, w)])
        blat = np.concatenate([np.full_like(t, s), s + (n - s) * t, np.full_like(t, n), n - (n - s) * t])
        bx, by = projector.forward(blon, blat)
        if not (np.all(np.isfinite(bx)) and np.all(np.isfinite(by))):
            raise ParameterError(f"the bbox cannot be projected to {projector.crs.name}")
        nx = int(math.ceil((bx.max() - bx.min()) / spacing)) + 1
        ny = int(math.ceil((by.max() - by.min()) / spacing)) + 1
        if nx * ny > MAX_GRID_NODES:
            raise ParameterError(
                f"projected grid of {nx}×{ny} nodes at {spacing / 1e3:g} km spacing is too large "
                f"(max {MAX_GRID_NODES}); give a coarser grid_spacing or a smaller bbox"
            )
        x = bx.min() + spacing * np.arange(nx)
        y = by.min() + spacing * np.arange(ny)
        X, Y = np.meshgrid(x, y)
        lon, lat = projector.inverse(X, Y)
        # pyproj answers in [-180, 180); bring longitudes next to the grid's (which may run
        # continuously across the antimeridian, e.g. 170..190).
        c = 0.5 * (w + e)
        lon = c + ((lon - c + 180.0) % 360.0 - 180.0)
        k = _scale_on_grid(projector, lon, lat)  # at the nodes' true positions
        # Outside the bbox, clamp to its edge: constant extension keeps gradients at the open
        # boundary one-sided instead of polluted by missing values.
        lon = np.clip(lon, w, e)
        lat = np.clip(lat, s, n)
        interp = RegularGridInterpolator((bathy.lat, bathy.lon), bathy.elevation, method="linear")
        elev = interp(np.stack([lat.ravel(), lon.ravel()], axis=-1)).reshape(ny, nx)
        if not np.isfinite(elev).any():
            raise BathymetryError(f"{bathy.source}: no finite elevation inside the bbox")
        depth = np.where(np.isfinite(elev), np.maximum(-elev, 0.0), 0.0)
        gy, gx = np.gradient(depth, spacing, spacing)
        grad = np.stack([gx * k, gy * k], axis=-1)
        return cls(x=x, y=y, elevation=elev, depth=depth, grad=grad, scale=k, projector=projector)
