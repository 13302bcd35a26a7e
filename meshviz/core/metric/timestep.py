"""A metric that allows a chosen time step: sizes floored at S·√(g D)/C (``--min-dt``).

An explicit model's external mode is stable while a surface gravity wave (speed √(g D)) crosses
less than C elements per step (the Courant number C; 1 by default). An element whose shortest
edge is L allows Δt ≤ C·L/√(g D) (:mod:`meshviz.core.gauges.cfl`). The paper's metric asks for
edges as short as its h⊥ (eqs 5–7), so it allows at most min over the sea of C·h⊥/√(g D): the
metric's own bound (:func:`bound`). A modeller who has chosen a time step S asks for sizes no
smaller than

    h_floor(x) = S · √(g · D(x)) / C,

and :class:`TimestepMetric` raises both sizes of any metric (the paper's, or the paper's ∩ the
tidal one) to it, keeping the directions: the tensor's eigenvalues are capped at 1/h_floor², in
true metres. MMG2D is handed :data:`MARGIN` times that, with D the deepest water within one grid
node: its edges may be 1/√2 of the size asked, and an element's Δt is set by its deepest
vertex; the optimiser then collapses the edges of the few elements still short of S
(:func:`~meshviz.core.meshing.refine.cfl_round`). This conditions the metric MMG2D is
handed; the headline gauges stay against the paper's metric, and those against this one are
reported second (``gauges.mesher``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .paper import Metric, MetricField, MetricSample, project, unproject
from .tensors import from_sizes, sizes

#: Gravitational acceleration, m s⁻² (the time step's; :mod:`meshviz.core.gauges.cfl` uses it too).
G = 9.81
#: The floor asked of MMG2D is this times S·√(g D̂)/C. MMG2D accepts edges down to about 1/√2
#: of the size it is handed, and an element's time step is set by its shortest edge and its
#: deepest vertex: without the margin the mesh allows only about two thirds of S.
MARGIN = float(np.sqrt(2.0))


def size_floor(depth: np.ndarray, min_dt: float, courant: float = 1.0, g: float = G) -> np.ndarray:
    """h_floor = S·√(g D)/C, true metres, at depths ``depth`` (any shape, m; ≤ 0 gives 0)."""
    return float(min_dt) * np.sqrt(g * np.maximum(depth, 0.0)) / float(courant)


def bound(h_perp: np.ndarray, depth: np.ndarray, courant: float = 1.0, g: float = G):
    """The time step a metric allows: C·h⊥/√(g D) (s) at each point (inf where D ≤ 0), for
    sizes ``h_perp`` (the smallest size it asks, true metres) and depths ``depth`` (m)."""
    with np.errstate(divide="ignore"):
        return np.where(depth > 0, courant * h_perp / np.sqrt(g * np.maximum(depth, 1e-300)), np.inf)


def _floored(sample: MetricSample, jac: np.ndarray, floor: np.ndarray) -> MetricSample:
    """``sample`` with both sizes raised to at least ``floor`` (true metres), its tensor rebuilt
    from the capped eigenvalues in true metres and carried back by J (S + (2, 2))."""
    true = unproject(sample.tensor, jac)
    h_long, h_short, d_true = sizes(true)
    h_long, h_short = np.maximum(h_long, floor), np.maximum(h_short, floor)
    tensor = project(from_sizes(d_true, h_long, h_short), jac)
    raised = (sample.h_perp < floor) | (sample.h_par < floor)
    tensor = np.where(raised[..., None], tensor, sample.tensor)
    return MetricSample(depth=sample.depth, lengthscale=sample.lengthscale,
                        h_par=np.maximum(sample.h_par, floor), h_perp=np.maximum(sample.h_perp, floor),
                        direction=sample.direction, tensor=tensor)


@dataclass(frozen=True, eq=False)
class TimestepMetric:
    """``base`` with its sizes floored at S·√(g D)/C; implements the Metric protocol.

    Attributes
    ----------
    base : Metric
        The paper's metric, or its intersection with the tidal one.
    min_dt : float
        S, the time step asked for, seconds.
    courant : float
        C, the Courant number the model runs at, dimensionless.
    """

    base: Metric
    min_dt: float
    courant: float = 1.0

    @property
    def grid(self):
        return self.base.grid

    @property
    def size_bounds(self) -> tuple[float, float]:
        return self.base.size_bounds

    @property
    def label(self) -> str:
        """What this metric is, for the report's second gauges."""
        base = getattr(self.base, "label", "paper ∩ tidal" if hasattr(self.base, "tides") else "paper")
        return f"{base}, sizes ≥ {self.min_dt:g} s · √(gD) / {self.courant:g}"

    @cached_property
    def _deepest(self) -> np.ndarray:
        """(ny, nx, 1) D̂: the deepest grid node within one node of each node, m."""
        from scipy.ndimage import maximum_filter

        return np.ascontiguousarray(maximum_filter(self.grid.depth, size=3, mode="nearest")[..., None])

    def floor(self, xy: np.ndarray) -> np.ndarray:
        """The floor handed to MMG2D at points (n, 2): :data:`MARGIN` · S·√(g D̂)/C, true metres,
        D̂ the deepest water within one grid node (an element spans its vertices' depths)."""
        deep = self.grid.sample_field(self._deepest, np.asarray(xy, float).reshape(-1, 2))[:, 0]
        return MARGIN * size_floor(deep, self.min_dt, self.courant)

    def at(self, xy: np.ndarray) -> MetricSample:
        xy = np.asarray(xy, float).reshape(-1, 2)
        jac = self.grid.sample(xy)[2]
        s = self.base.at(xy)
        return _floored(s, jac, self.floor(xy))

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.at(xy).tensor, dtype=np.float64)

    def sizes_at(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(h_par, h_perp, J) at points (n, 2), as :meth:`MetricField.sizes_at`."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        s = self.at(xy)
        return s.h_par, s.h_perp, self.grid.sample(xy)[2]

    @cached_property
    def on_grid(self) -> MetricSample:
        g = self.grid
        base = self.base.on_grid
        floor = MARGIN * size_floor(self._deepest[..., 0], self.min_dt, self.courant)
        return _floored(base, g.jac, floor)

    @property
    def sizes_on_grid(self) -> MetricSample:
        """The floored sizes at the grid nodes (:attr:`on_grid`: the floor needs the tensor)."""
        return self.on_grid

    density_on_grid = MetricField.density_on_grid
    density = MetricField.density

    def restricted(self, bbox, margin: int = 3) -> "TimestepMetric":
        """The same on the sub-grid covering ``bbox`` (for a tile task)."""
        base = self.base.restricted(bbox, margin) if hasattr(self.base, "restricted") else self.base
        return TimestepMetric(base, self.min_dt, self.courant)

    def raised(self, sea: np.ndarray, s: float, depth_min: float) -> dict:
        """Where and how much the floor raised the metric, over the grid nodes of the sea
        (``sea`` (ny, nx) bool): ``area_km2`` and ``area_share`` of the sea (true cell areas),
        ``h_perp_ratio_median`` / ``_max`` (floored over asked h⊥ there), and the share of
        the sea where the h⊥ asked meets eq. (5), h⊥·‖∇D‖/max(D, depth_min) ≤ s, before
        (``hc_le_s_before``) and after (``hc_le_s_after``)."""
        g = self.grid
        before, after = self.base.sizes_on_grid, self.on_grid
        cell = g.dx * g.dy / g.scale**2
        up = sea & (after.h_perp > before.h_perp)
        area = float(cell[sea].sum())
        slope = np.hypot(g.grad[..., 0], g.grad[..., 1]) / np.maximum(g.depth, depth_min)
        ok_before = (before.h_perp * slope <= s * (1 + 1e-9)) & sea
        ok_after = (after.h_perp * slope <= s * (1 + 1e-9)) & sea
        ratio = after.h_perp[up] / before.h_perp[up]
        return {
            "min_dt_s": float(self.min_dt), "courant": float(self.courant), "margin": MARGIN,
            "floor": "margin · min_dt · √(g D̂) / courant, D̂ the deepest grid node within one node",
            "area_km2": float(cell[up].sum()) / 1e6,
            "area_share": float(cell[up].sum()) / area if area else 0.0,
            "grid_nodes": int(up.sum()),
            "h_perp_ratio_median": float(np.median(ratio)) if ratio.size else 1.0,
            "h_perp_ratio_max": float(ratio.max()) if ratio.size else 1.0,
            "hc_le_s_before": float(cell[ok_before].sum()) / area if area else 0.0,
            "hc_le_s_after": float(cell[ok_after].sum()) / area if area else 0.0,
        }


def with_time_step(metric: Metric, mesher) -> Metric:
    """``metric`` floored for ``mesher.min_dt`` (:class:`~meshviz.core.params.MesherParams`),
    or ``metric`` itself when no time step is asked for."""
    min_dt = getattr(mesher, "min_dt", None)
    if min_dt is None:
        return metric
    return TimestepMetric(metric, float(min_dt), float(mesher.courant))
