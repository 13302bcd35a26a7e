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
- h_par is the **paper metric's own** h_par at the point (eq. 6 with its depth floor): where
  r = 1 the tidal ellipse is the circle of radius h_par, which contains the bathymetric ellipse,
  so the intersection is the bathymetric metric unchanged.
- The two are combined by metric intersection (simultaneous reduction,
  :func:`meshviz.core.metric.tensors.intersect`): the largest ellipse inside both, so the
  hydrostatic-consistency h_perp (eq. 7) still holds at the shelf break and along the slope.

Frames: the tidal metric is built, like the paper's, in **true east/north metres**
(the ellipses' major axis is in the models' east/north components) and carried into the
projection by the grid's Jacobian, ``M_proj = J⁻ᵀ M_true J⁻¹``
(:func:`meshviz.core.metric.paper.project`); this alone turns true north into grid north by the
meridian convergence. Intersection commutes with that congruence, so intersecting the two
projected tensors is intersecting the true ones. The tidal part is stored on the grid as the log
of a unit shape tensor in true east/north, ``S = a aᵀ + r² b bᵀ`` (a the major axis, b ⊥ a;
log S = 2 ln r · b bᵀ), sampled bilinearly (log-Euclidean, no angle wrap); at a point the true
tidal tensor is ``S / h_par²``.

With the tides on, this intersection is the reference metric of the gauges (section 5 is part of
the paper's strategy) and it is what MMG2D is handed.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ...errors import ParameterError
from ...geo.grid import ProjectedGrid
from ...params import MetricParams, TideParams
from ..paper import MetricField, MetricSample, evaluate, project, unproject
from ..tensors import intersect, sizes, spd_exp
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
    """The paper's metric intersected with the tidal one; implements the Metric protocol.

    Attributes
    ----------
    bathymetric : MetricField
        The paper's metric, eqs (2)–(7): its ``grid`` (D, ∇D, J) and ``params`` are evaluated
        with :func:`meshviz.core.metric.paper.evaluate` at the same points as the tidal part.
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
        """(ny, nx, 3) log S = 2 ln r · b bᵀ, b the unit minor axis (true east/north)."""
        a = self.tides.direction
        bx, by = -a[..., 1], a[..., 0]
        lr2 = 2.0 * np.log(self.anisotropy_on_grid)
        return np.ascontiguousarray(np.stack([lr2 * bx * bx, lr2 * bx * by, lr2 * by * by], -1))

    def anisotropy_at(self, xy: np.ndarray) -> np.ndarray:
        """(n,) r of the tidal metric at points (n, 2) (from the sampled shape tensor)."""
        ls = self.grid.sample_field(self._log_shape, xy)
        return np.exp(0.5 * np.hypot(ls[:, 0] - ls[:, 2], 2.0 * ls[:, 1]))

    def _combined(self, depth, grad, jac, log_shape) -> MetricSample:
        """The paper's metric from D, ∇D, J (arrays S, S + (2,), S + (2, 2)) intersected with the
        tidal one of ``log_shape`` (S + (3,)); sizes in true metres, tensor projected."""
        b = evaluate(depth, grad, jac, self.metric_params)
        active = np.abs(log_shape).max(axis=-1) > 1e-9
        if not active.any():
            return b
        tensor = b.tensor.copy()
        tide = project(spd_exp(log_shape[active]) / b.h_par[active][:, None] ** 2, jac[active])
        tensor[active] = intersect(b.tensor[active], tide)
        true = unproject(tensor[active], jac[active])
        h_long, h_short, d_true = sizes(true)
        h_par, h_perp, direction = b.h_par.copy(), b.h_perp.copy(), b.direction.copy()
        h_par[active], h_perp[active] = h_long, h_short
        d = np.einsum("...ij,...j->...i", jac[active], d_true)
        direction[active] = d / np.hypot(d[..., 0], d[..., 1])[..., None]
        return MetricSample(depth=b.depth, lengthscale=b.lengthscale, h_par=h_par, h_perp=h_perp,
                            direction=direction, tensor=tensor)

    def at(self, xy: np.ndarray) -> MetricSample:
        """Sizes (true metres), long-axis direction (projected) and projected tensor of the
        combined metric at points ``xy`` (n, 2)."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        depth, grad, jac = self.grid.sample(xy)
        return self._combined(depth, grad, jac, self.grid.sample_field(self._log_shape, xy))

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous projected [m11, m12, m22], m⁻²: paper ∩ tidal."""
        return np.ascontiguousarray(self.at(xy).tensor, dtype=np.float64)

    @cached_property
    def on_grid(self) -> MetricSample:
        """The combined metric at every node of ``grid``, arrays of shape (ny, nx[, c])."""
        g = self.grid
        return self._combined(g.depth, g.grad, g.jac, self._log_shape)

    @property
    def sizes_on_grid(self) -> MetricSample:
        """The combined sizes at every node (the intersection's sizes need its tensor)."""
        return self.on_grid

    # (4/√3) · true cell area / (h_par h_perp) of ``sizes_on_grid``, and its sum over a mask: the
    # paper metric's own formulas, which read only ``sizes_on_grid`` and ``grid``.
    density_on_grid = MetricField.density_on_grid
    density = MetricField.density

    def with_params(self, params: MetricParams) -> "TidalMetric":
        """The same tides over the bathymetric metric with other design parameters."""
        return TidalMetric(self.bathymetric.with_params(params), self.tides, self.params)

    def summary(self, mask: np.ndarray | None = None) -> dict:
        """Figures for the report: what was read, and r of the tidal metric over the sea."""
        c = self.tides.currents
        r = self.anisotropy_on_grid
        sel = (self.grid.depth > 0) if mask is None else mask
        active = sel & (r > 1.0)
        return {
            "mesher_metric": ("paper ∩ tidal (section 5): what MMG2D got, the reference of gauges.mesher; "
                              "gauges.paper are against eqs 2–7 alone"),
            "format": c.format, "source": c.source, "constituent": c.constituent, "read_as": c.read_as,
            "grid_nodes_with_tides": int((sel & self.tides.valid).sum()),
            "grid_nodes_anisotropic": int(active.sum()),
            "anisotropy_median": float(np.median(r[active])) if active.any() else 1.0,
            "anisotropy_max": float(r[sel].max()) if sel.any() else 1.0,
            "major_axis_max_m_s": float(self.tides.major[sel].max()) if sel.any() else 0.0,
        }
