"""What the mesher is handed on top of the paper's metric: an average along the isobaths.

MMG2D sees the metric only at the mesh vertices and interpolates it along each edge; the gauges
(eqs 8–10) integrate the paper's metric along the edge. Where an edge spans several cells of the
bathymetry grid the two differ: along the shelf break an element is up to h∥ = 38 km long, while
∇D is differenced on the 5′ grid (4–9 km) and its direction wanders from node to node. So the
mesher gets, at each point, the log-Euclidean mean of the paper's metric over a short segment
**along the local isobath**, of half-length ``along · h∥``, and over ``across · h⊥`` across it:
the average an edge of that element actually sees. Across the slope the window is only a few km,
so the shelf break's h⊥ is kept (unlike an isotropic Gaussian of σ = h∥, which erased it).

This is reported as the mesher's metric; every headline gauge stays measured against the paper's
(:class:`~meshviz.core.metric.MetricField`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .grid import ProjectedGrid
from .metric import MetricField, MetricSample, project, unproject
from .spd import sizes, spd_exp, spd_log

#: Sample offsets along the window, in units of its half-length (a uniform 9-point rule).
_T = np.linspace(-1.0, 1.0, 9)


@dataclass(frozen=True, eq=False)
class ConditionedMetric:
    """The paper's metric averaged along the isobaths (module docstring); a :class:`Metric`.

    Attributes
    ----------
    paper : MetricField
        The metric being conditioned.
    along : float
        Half-length of the window along the isobaths, as a fraction of h∥ (dimensionless).
    across : float
        Half-length of the window across the isobaths, as a fraction of h⊥ (dimensionless).
    """

    paper: MetricField
    along: float
    across: float = 0.0

    @property
    def grid(self) -> ProjectedGrid:
        return self.paper.grid

    @property
    def params(self):
        return self.paper.params

    @property
    def size_bounds(self) -> tuple[float, float]:
        return self.paper.size_bounds

    @cached_property
    def _log_true(self) -> np.ndarray:
        """(ny, nx, 3) log of the conditioned true-metre tensor at the grid nodes."""
        g = self.grid
        m = self.paper.on_grid
        jac = g.jac
        logt = spd_log(unproject(m.tensor, jac))  # true east/north frame
        field = np.concatenate([logt, np.ones(g.shape + (1,))], axis=-1) * (g.depth > 0)[..., None]
        field = np.ascontiguousarray(field)
        X, Y = np.meshgrid(g.x, g.y)
        xy = np.stack([X, Y], axis=-1).reshape(-1, 2)
        k = g.scale.reshape(-1, 1)
        along = (m.direction.reshape(-1, 2) * (self.along * m.h_par.reshape(-1, 1)) * k)
        normal = np.stack([-m.direction[..., 1], m.direction[..., 0]], axis=-1).reshape(-1, 2)
        across = normal * (self.across * m.h_perp.reshape(-1, 1)) * k
        acc = np.zeros((xy.shape[0], 4))
        offsets = [(t, 0.0) for t in _T] if not self.across else [(t, u) for t in _T for u in _T[::2]]
        for t, u in offsets:
            acc += g.sample_field(field, xy + t * along + u * across)
        w = acc[:, 3:]
        out = np.where(w > 1e-9, acc[:, :3] / np.maximum(w, 1e-9), logt.reshape(-1, 3))
        return np.ascontiguousarray(out.reshape(g.shape + (3,)))

    @cached_property
    def _stack(self) -> np.ndarray:
        g = self.grid
        return np.ascontiguousarray(np.concatenate([self._log_true, g.jac.reshape(g.shape + (4,))], -1))

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous projected [m11, m12, m22], m⁻², at points (n, 2)."""
        v = self.grid.sample_field(self._stack, xy)
        return np.ascontiguousarray(project(spd_exp(v[:, :3]), v[:, 3:].reshape(-1, 2, 2)))

    def at(self, xy: np.ndarray) -> MetricSample:
        base = self.paper.at(xy)
        v = self.grid.sample_field(self._stack, xy)
        true = spd_exp(v[:, :3])
        jac = v[:, 3:].reshape(-1, 2, 2)
        h_par, h_perp, d = sizes(true)
        d = np.einsum("...ij,...j->...i", jac, d)
        d /= np.hypot(d[:, 0], d[:, 1])[:, None]
        return MetricSample(base.depth, base.lengthscale, h_par, h_perp, d, project(true, jac))

    @cached_property
    def on_grid(self) -> MetricSample:
        g = self.grid
        base = self.paper.on_grid
        true = spd_exp(self._log_true)
        h_par, h_perp, d = sizes(true)
        d = np.einsum("...ij,...j->...i", g.jac, d)
        d /= np.hypot(d[..., 0], d[..., 1])[..., None]
        return MetricSample(base.depth, base.lengthscale, h_par, h_perp, d, project(true, g.jac))

    def density_on_grid(self) -> np.ndarray:
        m = self.on_grid
        cell = self.grid.dx * self.grid.dy / self.grid.scale**2
        return (4.0 / np.sqrt(3.0)) * cell / (m.h_par * m.h_perp)

    def density(self, mask: np.ndarray | None = None) -> float:
        dens = self.density_on_grid()
        return float(dens[mask].sum() if mask is not None else dens.sum())
