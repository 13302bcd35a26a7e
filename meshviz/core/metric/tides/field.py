"""Tidal ellipses at the projected grid's nodes, their axes in true east/north.

The current's second-moment tensor (:func:`~meshviz.core.metric.tides.ellipse.covariance`) is what is
averaged and interpolated: it has no 180° wrap, and its eigen-decomposition gives the ellipse's
semi-axes and major axis back. Where the model is finer than the projected grid, the tensor is
first box-averaged over about one grid cell (so the grid does not alias the model); then it is
sampled bilinearly at each grid node's lon/lat (only over the model's wet nodes, so the model's
coastline, which differs from the bathymetry's, does not pull speeds to zero).

The tensor stays in true east/north components, the frame of the models' u/v and of the
bathymetric metric (:mod:`meshviz.core.metric.paper`): the tidal metric is built there and carried into
the projection by the grid's Jacobian, with the paper's metric (M_proj = J⁻ᵀ M J⁻¹). That one
step turns true north into grid north by the meridian convergence (−2.4° at 6°W, 53.5°N and
−14.8° at 20°W, 60°N in UTM zone 30) and also handles a non-conformal CRS.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...geo.grid import ProjectedGrid
from .currents import TidalCurrents
from .ellipse import axes_from_covariance

#: Metres per degree of latitude (for the model's spacing in metres; only sets a filter width).
M_PER_DEG = 111_195.0


def _box_average(cov: np.ndarray, valid: np.ndarray, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Average (ny, nx, 3) ``cov`` over ``size`` (rows, cols) boxes of valid nodes."""
    if size == (1, 1):
        return cov, valid
    from scipy.ndimage import uniform_filter

    w = valid.astype(float)
    den = uniform_filter(w, size, mode="nearest")
    out = np.stack([uniform_filter(cov[..., c] * w, size, mode="nearest") for c in range(3)], -1)
    ok = den > 0
    return np.where(ok[..., None], out / np.where(ok, den, 1.0)[..., None], 0.0), ok & valid


@dataclass(frozen=True, eq=False)
class TidalField:
    """One constituent's ellipses at the nodes of a projected grid.

    Attributes
    ----------
    cov : (ny, nx, 3) float64
        Second-moment tensor [⟨uu⟩, ⟨uv⟩, ⟨vv⟩] of the current, u true east and v true north,
        m²/s².
    valid : (ny, nx) bool
        Nodes with model data near them.
    currents : TidalCurrents
        What was read (source, format, how velocities were obtained).
    """

    cov: np.ndarray
    valid: np.ndarray
    currents: TidalCurrents

    @classmethod
    def from_currents(cls, currents: TidalCurrents, grid: ProjectedGrid) -> "TidalField":
        from scipy.interpolate import RegularGridInterpolator

        lon, lat = grid.lonlat
        lon0 = float(currents.lon[0])
        lon_c = lon0 + (lon - lon0) % 360.0  # the currents' continuous longitude convention
        dlon = float(np.median(np.diff(currents.lon))) if len(currents.lon) > 1 else 1.0
        dlat = float(np.median(np.diff(currents.lat))) if len(currents.lat) > 1 else 1.0
        mid = np.radians(float(np.mean(currents.lat)))
        size = (max(1, int(round(grid.dy / (dlat * M_PER_DEG)))),
                max(1, int(round(grid.dx / (dlon * M_PER_DEG * np.cos(mid))))))
        cov, valid = _box_average(currents.covariance(), currents.valid, size)
        pts = np.stack([lat.ravel(), lon_c.ravel()], -1)
        axes = (currents.lat, currents.lon)
        w = valid.astype(float)
        num = RegularGridInterpolator(axes, cov * w[..., None], bounds_error=False, fill_value=0.0)(pts)
        den = RegularGridInterpolator(axes, w, bounds_error=False, fill_value=0.0)(pts)
        ok = den > 1e-9
        c = np.where(ok[:, None], num / np.where(ok, den, 1.0)[:, None], 0.0).reshape(grid.shape + (3,))
        return cls(np.ascontiguousarray(c), ok.reshape(grid.shape), currents)

    @cached_property
    def _axes(self):
        return axes_from_covariance(self.cov)

    @property
    def major(self) -> np.ndarray:
        """(ny, nx) semi-major axis, m/s (0 where invalid)."""
        return np.where(self.valid, self._axes[0], 0.0)

    @property
    def minor(self) -> np.ndarray:
        """(ny, nx) |semi-minor axis|, m/s."""
        return np.where(self.valid, self._axes[1], 0.0)

    @property
    def direction(self) -> np.ndarray:
        """(ny, nx, 2) unit major axis, true (east, north) components."""
        return self._axes[2]

    @property
    def ratio(self) -> np.ndarray:
        """(ny, nx) major / |minor| (inf for a rectilinear current, 1 where invalid)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.valid & (self.major > 0), self.major / self.minor, 1.0)

    def outlines(self, jac: np.ndarray, jj: np.ndarray, ii: np.ndarray, scale: float,
                 n: int = 32) -> np.ndarray:
        """(k, n, 2) the ellipses at nodes (jj, ii) (k,) as projected offsets from the node, m.

        ``scale`` is metres drawn per m/s of current; each true-metre offset is carried into the
        projection by ``jac`` (ny, nx, 2, 2), the grid's Jacobian, as the metric is.
        """
        th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
        a = self.direction[jj, ii]
        b = np.stack([-a[:, 1], a[:, 0]], -1)
        off = ((self.major[jj, ii] * scale)[:, None, None] * np.cos(th)[None, :, None] * a[:, None]
               + (self.minor[jj, ii] * scale)[:, None, None] * np.sin(th)[None, :, None] * b[:, None])
        return np.einsum("kij,knj->kni", jac[jj, ii], off)
