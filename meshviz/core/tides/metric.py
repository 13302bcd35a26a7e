"""The tidal metric of section 5 (Fig. 6), intersected with the bathymetric metric.

On the shelf (D < ``tidal_depth``) the privileged direction is the constituent's current-ellipse
major axis, h_par comes from eq. (6), and the anisotropy is "an adequate fraction of the ratio
between the semi-axis of these tidal ellipses":

    r = clip(tidal_fraction · major / minor, 1, max_anisotropy),   h_perp = h_par / r.

Choices (each a named parameter of :class:`~meshviz.core.params.TideParams`):

- r < ``isotropy_threshold`` (a nearly circular, rotary tide) or a major axis slower than
  ``min_speed`` gives r = 1: the metric stays as the bathymetry makes it.
- Over ``blend_width`` metres below ``tidal_depth``, log r fades to 0 with a smoothstep, so the
  metric has no jump at the shelf break; at and beyond ``tidal_depth`` r = 1.
- h_par is the **bathymetric metric's own** h_par at the point (eq. 6, after its safeguards):
  where r = 1 the tidal ellipse is the circle of radius h_par, which contains the bathymetric
  ellipse, so the intersection is the bathymetric metric unchanged.
- The two are combined by metric intersection (simultaneous reduction,
  :func:`meshviz.core.spd.intersect`): the largest ellipse inside both, so the
  hydrostatic-consistency h_perp (eq. 7) still holds at the shelf break and along the slope.

The tidal part is stored on the projected grid as the log of a unit shape tensor
``S = a aᵀ + r² b bᵀ`` (a the major axis, b ⊥ a; log S = 2 ln r · b bᵀ) and sampled bilinearly
(log-Euclidean, no angle wrap); at a point ``T_tide = S / h_par²``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from ..errors import ParameterError
from ..grid import ProjectedGrid
from ..metric import MetricSample
from ..params import MetricParams, TideParams
from ..spd import intersect, sizes, spd_exp, split
from .field import TidalField


def shelf_weight(depth: np.ndarray, p: TideParams) -> np.ndarray:
    """1 on the shelf, 0 at and beyond ``tidal_depth``, a smoothstep over ``blend_width`` (m)."""
    if p.blend_width <= 0:
        return (depth < p.tidal_depth).astype(float)
    t = np.clip((p.tidal_depth - depth) / p.blend_width, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def tidal_anisotropy(field: TidalField, depth: np.ndarray, p: TideParams, max_anisotropy: float) -> np.ndarray:
    """(ny, nx) r of the tidal metric on the grid (1 where the tide gives no direction)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.clip(p.tidal_fraction * field.ratio, 1.0, max_anisotropy)
    r = np.where(np.isfinite(r), r, max_anisotropy)
    r = np.where((r < p.isotropy_threshold) | (field.major < p.min_speed) | ~field.valid, 1.0, r)
    return np.exp(shelf_weight(depth, p) * np.log(r))


@dataclass(frozen=True, eq=False)
class TidalMetric:
    """The bathymetric metric intersected with the tidal one; implements the Metric protocol.

    Attributes
    ----------
    bathymetric : MetricField
        Eqs (2)–(7) from the bathymetry (anything with ``at``, ``tensor_at``, ``grid``,
        ``size_bounds``, ``params`` and ``with_params``).
    tides : TidalField
        The constituent's ellipses on the same projected grid.
    params : TideParams
    """

    bathymetric: object
    tides: TidalField
    params: TideParams

    def __post_init__(self) -> None:
        if self.tides.cov.shape[:2] != self.bathymetric.grid.shape:
            raise ParameterError("the tidal field and the bathymetric metric are on different grids")

    @property
    def grid(self) -> ProjectedGrid:
        return self.bathymetric.grid

    @property
    def size_bounds(self) -> tuple[float, float]:
        return self.bathymetric.size_bounds

    @property
    def metric_params(self) -> MetricParams:
        return self.bathymetric.params

    @cached_property
    def anisotropy_on_grid(self) -> np.ndarray:
        """(ny, nx) r of the tidal metric at the grid nodes."""
        return tidal_anisotropy(self.tides, self.grid.depth, self.params, self.metric_params.max_anisotropy)

    @cached_property
    def _log_shape(self) -> np.ndarray:
        """(ny, nx, 3) log S = 2 ln r · b bᵀ, b the unit minor-axis direction (grid frame)."""
        a = self.tides.direction
        bx, by = -a[..., 1], a[..., 0]
        lr2 = 2.0 * np.log(self.anisotropy_on_grid)
        return np.ascontiguousarray(np.stack([lr2 * bx * bx, lr2 * bx * by, lr2 * by * by], -1))

    def anisotropy_at(self, xy: np.ndarray) -> np.ndarray:
        """(n,) r of the tidal metric at points (n, 2) (from the sampled shape tensor)."""
        ls = self.grid.sample_field(self._log_shape, xy)
        return np.exp(0.5 * np.hypot(ls[:, 0] - ls[:, 2], 2.0 * ls[:, 1]))

    def tidal_tensor_at(self, xy: np.ndarray, bathy_tensor: np.ndarray | None = None) -> np.ndarray:
        """(n, 3) projected tidal tensor: h_par along the major axis, h_par / r across (m⁻²)."""
        tb = self.bathymetric.tensor_at(xy) if bathy_tensor is None else bathy_tensor
        m, rr = split(tb)
        lam_long = m - rr  # 1 / h_par² (projected), the bathymetric ellipse's long axis
        return spd_exp(self.grid.sample_field(self._log_shape, xy)) * lam_long[:, None]

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous projected [m11, m12, m22], m⁻²: bathymetric ∩ tidal."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        tb = self.bathymetric.tensor_at(xy)
        ls = self.grid.sample_field(self._log_shape, xy)
        active = np.abs(ls).max(axis=1) > 1e-9
        out = tb.copy()
        if active.any():
            m, rr = split(tb[active])
            tt = spd_exp(ls[active]) * (m - rr)[:, None]
            out[active] = intersect(tb[active], tt)
        return np.ascontiguousarray(out, dtype=np.float64)

    def at(self, xy: np.ndarray) -> MetricSample:
        """Sizes (true metres), long-axis direction and tensor of the combined metric."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        b = self.bathymetric.at(xy)
        t = self.tensor_at(xy)
        h_long_b, _, _ = sizes(b.tensor)
        k = h_long_b / b.h_par  # projected metres per true metre, as the bathymetric metric has it
        h_long, h_short, direction = sizes(t)
        return replace(b, h_par=h_long / k, h_perp=h_short / k, direction=direction, tensor=t)

    @cached_property
    def on_grid(self) -> MetricSample:
        """The combined metric at every node of ``grid``, arrays of shape (ny, nx[, c])."""
        g = self.grid
        X, Y = np.meshgrid(g.x, g.y)
        s = self.at(np.column_stack([X.ravel(), Y.ravel()]))
        shape = g.shape
        return MetricSample(*(np.asarray(getattr(s, f)).reshape(shape + np.asarray(getattr(s, f)).shape[1:])
                              for f in ("depth", "lengthscale", "h_par", "h_perp", "direction", "tensor")))

    @cached_property
    def _density(self) -> np.ndarray:
        g = self.grid
        X, Y = np.meshgrid(g.x, g.y)
        t = self.tensor_at(np.column_stack([X.ravel(), Y.ravel()]))
        det = np.maximum(t[:, 0] * t[:, 2] - t[:, 1] ** 2, 0.0)
        # (4/√3) · true area / (h_par h_perp) = (4/√3) · projected area · √det(projected tensor)
        return ((4.0 / np.sqrt(3.0)) * g.dx * g.dy * np.sqrt(det)).reshape(g.shape)

    def density_on_grid(self) -> np.ndarray:
        """(ny, nx) predicted triangles per grid cell of the combined metric."""
        return self._density

    def density(self, mask: np.ndarray | None = None) -> float:
        d = self.density_on_grid()
        return float(d[mask].sum() if mask is not None else d.sum())

    def with_params(self, params: MetricParams) -> "TidalMetric":
        """The same tides over the bathymetric metric with other design parameters."""
        return TidalMetric(self.bathymetric.with_params(params), self.tides, self.params)

    def with_tide_params(self, params: TideParams) -> "TidalMetric":
        return TidalMetric(self.bathymetric, self.tides, params)

    def summary(self, mask: np.ndarray | None = None) -> dict:
        """Figures for the report: what was read, and r of the tidal metric over the sea."""
        c = self.tides.currents
        r = self.anisotropy_on_grid
        sel = (self.grid.depth > 0) if mask is None else mask
        active = sel & (r > 1.0)
        return {
            "format": c.format, "source": c.source, "constituent": c.constituent, "read_as": c.read_as,
            "grid_nodes_with_tides": int((sel & self.tides.valid).sum()),
            "grid_nodes_anisotropic": int(active.sum()),
            "anisotropy_median": float(np.median(r[active])) if active.any() else 1.0,
            "anisotropy_max": float(r[sel].max()) if sel.any() else 1.0,
            "major_axis_max_m_s": float(self.tides.major[sel].max()) if sel.any() else 0.0,
        }
