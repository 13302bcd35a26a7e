"""The paper's metric tensor, section 2: eqs (2), (3), (5), (6), (7) with the two safeguards the
paper implies — the depth floor of eq. (5) (``depth_min``) and the anisotropy cap
(``max_anisotropy``). This is the reference every headline gauge is measured against.

Sizes (h_par, h_perp, length scale) are **true** lengths on the ellipsoid, metres. The tensor is
built in true local east/north metres and carried into the projected CRS by the projection's
Jacobian J (projected metres per true metre): ``M_proj = J⁻ᵀ M_true J⁻¹``, exact for any CRS.

MMG2D is handed this metric itself (intersected with the tidal one when the tides are on):
every conditioning tried lowered the gauges (:func:`meshviz.core.pipeline.iter_run`;
docs/parameters.md, "What the mesher is handed").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from ..geo.grid import ProjectedGrid
from ..params import MetricParams
from .tensors import from_sizes


@dataclass(frozen=True, eq=False)
class MetricSizes:
    """The sizes of the metric at a set of points (any leading shape ``S``), without its tensor:
    what the maps of h∥, h⊥, r and ‖∇D/D‖⁻¹ and the density integral need.

    Attributes
    ----------
    depth : S float64
        Water depth D, metres (0 on land).
    lengthscale : S float64
        ‖∇D / D‖⁻¹ with D floored at ``depth_min``, true metres (inf where ∇D = 0). Fig. 3.
    h_par, h_perp : S float64
        Target sizes along and across isobaths, true metres (eqs 6, 7 + the cap).
    """

    depth: np.ndarray
    lengthscale: np.ndarray
    h_par: np.ndarray
    h_perp: np.ndarray

    @property
    def anisotropy(self) -> np.ndarray:
        """r = h_par / h_perp ≥ 1."""
        return self.h_par / self.h_perp


@dataclass(frozen=True, eq=False)
class MetricSample(MetricSizes):
    """The metric and the quantities behind it at a set of points: the sizes of
    :class:`MetricSizes`, its direction and its tensor.

    Attributes
    ----------
    direction : S + (2,) float64
        Unit privileged direction along the isobaths (normal to ∇D, section 2.3), in projected
        coordinates; the image of (−1, 0), west, where ∇D = 0 (the metric is isotropic there).
    tensor : S + (3,) float64
        [m11, m12, m22] of eq. (2) in projected coordinates, m⁻².
    """

    direction: np.ndarray
    tensor: np.ndarray


@runtime_checkable
class Metric(Protocol):
    """What the mesher, the gauges, tiling and the GUI need of a metric field.

    The paper's metric (:class:`MetricField`) and its intersection with the tidal metric of
    section 5 (:class:`meshviz.core.metric.tides.tidalmetric.TidalMetric`) provide this; no caller reads
    their private state. Coordinates are projected metres of ``grid.crs``; sizes are true
    metres on the ellipsoid.

    Attributes
    ----------
    grid : ProjectedGrid
        The projected grid the field is defined on (its extent, CRS and node spacing).
    size_bounds : (float, float)
        Smallest and largest target size anywhere (true metres): h_min and h_max of eq. (6).
    """

    grid: ProjectedGrid

    @property
    def size_bounds(self) -> tuple[float, float]: ...

    @property
    def sizes_on_grid(self) -> MetricSizes:
        """h∥, h⊥, r, the depth and the length scale at every node of ``grid`` (ny, nx)."""

    def at(self, xy: np.ndarray) -> "MetricSample":
        """Sizes, direction and tensor at points ``xy`` (n, 2)."""

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous projected tensor [m11, m12, m22], m⁻², at points (n, 2)."""

    def density_on_grid(self) -> np.ndarray:
        """(ny, nx) predicted triangles per grid cell: (4/√3) · cell true area / (h_par h_perp)."""

    def density(self, mask: np.ndarray | None = None) -> float:
        """Predicted triangle count over the grid nodes where ``mask`` (ny, nx) is True."""

    # Optional: ``restricted(bbox) -> Metric``, the same field on a sub-grid covering bbox
    # (x0, x1, y0, y1); tiling sends that to each task, or the whole metric when it is missing.


#: 3-point Gauss–Legendre nodes and weights on [0, 1].
GL_T = np.array([0.5 - np.sqrt(15) / 10, 0.5, 0.5 + np.sqrt(15) / 10])
GL_W = np.array([5.0, 8.0, 5.0]) / 18.0


def segment_lengths(a: np.ndarray, b: np.ndarray, metric: Metric) -> np.ndarray:
    """Metric length ∫ √(dx·g·dx) of straight segments a → b, (s, 2) each → (s,), eq. (9).

    The metric is bilinear inside each cell of ``metric.grid`` and kinks across cell lines, so
    one Gauss rule over a long edge misses what it crosses. The rule here is composite: each
    segment is cut into pieces no longer than one grid spacing and 3-point Gauss–Legendre is
    applied on each, the metric evaluated from the bathymetry at every point; shorter pieces
    do not change the gauges (both errors: docs/performance.md, "Constants and the measurements
    behind them"). Cost: 3 metric samples per piece (one piece for edges shorter than a cell,
    as almost all of the fine preset's are).
    """
    e = b - a
    # one grid spacing where the segment's midpoint is (finer inside a bathymetry patch of a
    # NestedGrid); a grid that only has dx, dy is sampled at those
    spacing = getattr(metric.grid, "spacing", None)
    step = spacing(0.5 * (a + b)) if spacing is not None else min(metric.grid.dx, metric.grid.dy)
    pieces = np.maximum(1, np.ceil(np.hypot(e[:, 0], e[:, 1]) / step)).astype(np.int64)
    out = np.empty(len(e))
    for k in np.unique(pieces):  # one group per piece count: 3k points per segment
        sel = np.flatnonzero(pieces == k)
        t = ((np.arange(k)[:, None] + GL_T[None, :]) / k).ravel()
        w = np.tile(GL_W, k) / k
        es = e[sel]
        q = a[sel][:, None, :] + t[None, :, None] * es[:, None, :]
        m = metric.tensor_at(q.reshape(-1, 2)).reshape(len(sel), len(t), 3)
        ex, ey = es[:, None, 0], es[:, None, 1]
        quad = m[..., 0] * ex * ex + 2 * m[..., 1] * ex * ey + m[..., 2] * ey * ey
        out[sel] = np.sqrt(np.maximum(quad, 0.0)) @ w
    return out


def sizes_from_depth(depth: np.ndarray, grad: np.ndarray, p: MetricParams):
    """Eqs (6), (5), (7) and the cap: (h_par, h_perp, lengthscale, unit ∇D direction, flat).

    ``depth`` S metres, ``grad`` S + (2,) per true metre (east, north). ``flat`` (S bool) marks
    ∇D = 0, where the direction is undefined and the metric isotropic.
    """
    # eq. (6) (eq. 3 bounded by h_min, h_max), on the true depth
    h_par = np.clip(p.h_star * np.sqrt(np.maximum(depth, 0.0) / p.D_star), p.h_min, p.h_max)
    # The depth floor enters eq. (5) only: it bounds ‖∇D/D‖ where D → 0 at the coast.
    d_eff = np.maximum(depth, p.depth_min)
    gnorm = np.hypot(grad[..., 0], grad[..., 1])
    flat = gnorm <= 0
    safe = np.where(flat, 1.0, gnorm)
    lengthscale = np.where(flat, np.inf, d_eff / safe)
    # eq. (7) with eq. (5), then the anisotropy cap
    h_perp = np.maximum(np.minimum(h_par, p.s * lengthscale), h_par / p.max_anisotropy)
    normal = np.where(flat[..., None], np.array([0.0, 1.0]), grad / safe[..., None])
    return h_par, h_perp, lengthscale, normal, flat


def project(true_tensor: np.ndarray, jac: np.ndarray) -> np.ndarray:
    """M_proj = J⁻ᵀ M_true J⁻¹: tensors S + (3,) in true east/north metres → projected, with
    J (S + (2, 2)) projected metres per true metre."""
    j11, j12, j21, j22 = jac[..., 0, 0], jac[..., 0, 1], jac[..., 1, 0], jac[..., 1, 1]
    det = j11 * j22 - j12 * j21
    # A = J⁻¹
    a11, a12, a21, a22 = j22 / det, -j12 / det, -j21 / det, j11 / det
    m11, m12, m22 = true_tensor[..., 0], true_tensor[..., 1], true_tensor[..., 2]
    # (Aᵀ M A)_ij = Σ_kl A_ki M_kl A_lj
    r11 = a11 * (m11 * a11 + m12 * a21) + a21 * (m12 * a11 + m22 * a21)
    r12 = a11 * (m11 * a12 + m12 * a22) + a21 * (m12 * a12 + m22 * a22)
    r22 = a12 * (m11 * a12 + m12 * a22) + a22 * (m12 * a12 + m22 * a22)
    return np.stack([r11, r12, r22], axis=-1)


def unproject(tensor: np.ndarray, jac: np.ndarray) -> np.ndarray:
    """Inverse of :func:`project`: M_true = Jᵀ M_proj J, tensors S + (3,), J S + (2, 2)."""
    j11, j12, j21, j22 = jac[..., 0, 0], jac[..., 0, 1], jac[..., 1, 0], jac[..., 1, 1]
    m11, m12, m22 = tensor[..., 0], tensor[..., 1], tensor[..., 2]
    # (Jᵀ M J)_ab = Σ_kl J_ka M_kl J_lb
    r11 = j11 * (m11 * j11 + m12 * j21) + j21 * (m12 * j11 + m22 * j21)
    r12 = j11 * (m11 * j12 + m12 * j22) + j21 * (m12 * j12 + m22 * j22)
    r22 = j12 * (m11 * j12 + m12 * j22) + j22 * (m12 * j12 + m22 * j22)
    return np.stack([r11, r12, r22], axis=-1)


def _true_tensor(h_par: np.ndarray, h_perp: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """Eq. (2) in true east/north metres: S + (3,) [m11, m12, m22] from the sizes (S) and the
    unit ∇D direction ``normal`` (S + (2,)); the privileged direction v is normal to it."""
    along = np.stack([-normal[..., 1], normal[..., 0]], axis=-1)  # along the isobaths
    return from_sizes(along, h_par, h_perp)


def tensor(depth: np.ndarray, grad: np.ndarray, jac: np.ndarray, p: MetricParams) -> np.ndarray:
    """Only the projected tensor of :func:`evaluate` (S + (3,), m⁻²): the mesher's and the
    gauges' hot path, without the sample's other fields."""
    h_par, h_perp, _, normal, _ = sizes_from_depth(depth, grad, p)
    return project(_true_tensor(h_par, h_perp, normal), jac)


def evaluate(depth: np.ndarray, grad: np.ndarray, jac: np.ndarray, p: MetricParams) -> MetricSample:
    """Apply eqs (2)–(7) pointwise.

    Parameters
    ----------
    depth : S float64
        D, metres, ≥ 0.
    grad : S + (2,) float64
        ∇D per true metre, east and north components.
    jac : S + (2, 2) float64
        The projection's Jacobian (:meth:`Projector.jacobian`).
    p : MetricParams
    """
    h_par, h_perp, lengthscale, normal, _ = sizes_from_depth(depth, grad, p)
    true = _true_tensor(h_par, h_perp, normal)
    vx, vy = -normal[..., 1], normal[..., 0]  # along the isobaths, normal to ∇D (true east/north)
    d = np.einsum("...ij,...j->...i", jac, np.stack([vx, vy], axis=-1))
    d = d / np.hypot(d[..., 0], d[..., 1])[..., None]
    return MetricSample(
        depth=np.asarray(depth, float),
        lengthscale=lengthscale,
        h_par=h_par,
        h_perp=h_perp,
        direction=d,
        tensor=project(true, jac),
    )


@dataclass(frozen=True, eq=False)
class MetricField:
    """The paper's metric as a field: evaluable on the projected grid and at arbitrary points.

    Point values are computed from D, ∇D and J sampled bilinearly from ``grid`` (the
    bathymetry), never from a previous mesh, so remeshing passes see the same field.
    """

    grid: ProjectedGrid
    params: MetricParams

    def at(self, xy: np.ndarray) -> MetricSample:
        """The metric at points ``xy`` (n, 2), projected metres."""
        depth, grad, jac = self.grid.sample(xy)
        return evaluate(depth, grad, jac, self.params)

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous [m11, m12, m22], m⁻² — the layout mmgpy reads correctly."""
        depth, grad, jac = self.grid.sample(xy)
        return np.ascontiguousarray(tensor(depth, grad, jac, self.params), dtype=np.float64)

    def sizes_at(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(h_par (n,), h_perp (n,) true metres, J (n, 2, 2)) at points (n, 2) from one sample of
        the grid: what :meth:`at` gives of them, without the tensor and the direction."""
        depth, grad, jac = self.grid.sample(xy)
        h_par, h_perp, _, _, _ = sizes_from_depth(depth, grad, self.params)
        return h_par, h_perp, jac

    @cached_property
    def on_grid(self) -> MetricSample:
        """The metric at every node of ``grid``, arrays of shape (ny, nx[, c])."""
        g = self.grid
        return evaluate(g.depth, g.grad, g.jac, self.params)

    @cached_property
    def sizes_on_grid(self) -> MetricSizes:
        """The sizes at every node of ``grid`` (ny, nx), without the tensor and its projection:
        the same values as :attr:`on_grid`'s, for a fraction of its cost."""
        g = self.grid
        h_par, h_perp, lengthscale, _, _ = sizes_from_depth(g.depth, g.grad, self.params)
        return MetricSizes(np.asarray(g.depth, float), lengthscale, h_par, h_perp)

    @property
    def size_bounds(self) -> tuple[float, float]:
        return self.params.h_min, self.params.h_max

    def restricted(self, bbox: tuple[float, float, float, float], margin: int = 3) -> "MetricField":
        """The same field on the sub-grid covering ``bbox`` (x0, x1, y0, y1 projected metres)
        plus ``margin`` nodes, for a tile task (tiling sends only this to a worker). Values
        inside ``bbox`` equal the full field's (bilinear samples of the same nodes)."""
        return MetricField(self.grid.window(bbox, margin), self.params)

    def with_params(self, params: MetricParams) -> "MetricField":
        """The same bathymetry with other design parameters (cheap: the grid is shared)."""
        return MetricField(self.grid, params)

    def density_on_grid(self) -> np.ndarray:
        """(ny, nx) predicted triangles per grid cell, (4/√3) · A_cell / (h_par h_perp).

        A triangle equilateral with unit edges in the metric has area √3/4 there; the cell area
        is true area (projected cell area / |det J|).
        """
        m = self.sizes_on_grid
        cell = self.grid.dx * self.grid.dy / self.grid.scale**2
        return (4.0 / np.sqrt(3.0)) * cell / (m.h_par * m.h_perp)

    def density(self, mask: np.ndarray | None = None) -> float:
        """Predicted number of triangles, N ≈ (4/√3) ∫ dA / (h_par h_perp) over ``mask``."""
        dens = self.density_on_grid()
        return float(dens[mask].sum() if mask is not None else dens.sum())
