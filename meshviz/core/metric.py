"""The metric tensor of section 2: eqs (2), (3), (5), (6), (7), with named safeguards.

Sizes (h_par, h_perp, length scale) are **true** lengths on the ellipsoid, metres. The tensor
handed to the mesher is expressed in projected coordinates: a true size h is ``k * h`` projected
metres (k = point scale factor), so ``M_proj = M_true / k**2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from .grid import ProjectedGrid
from .params import MetricParams
from .spd import sizes, spd_exp, spd_log  # noqa: F401 (spd_exp / spd_log re-exported)


@dataclass(frozen=True, eq=False)
class MetricSample:
    """The metric and the quantities behind it at a set of points (any leading shape ``S``).

    Attributes
    ----------
    depth : S float64
        Water depth D, metres (0 on land).
    lengthscale : S float64
        ‖∇D / D‖⁻¹ with D floored at ``depth_min``, true metres (inf where ∇D = 0). Fig. 3.
    h_par, h_perp : S float64
        Target sizes along and across isobaths, true metres (eqs 6, 7 + safeguards).
    direction : S + (2,) float64
        Unit privileged direction (v_x, v_y) along the isobaths, normal to ∇D (section 2.3);
        (1, 0) where ∇D = 0 (the metric is isotropic there).
    tensor : S + (3,) float64
        [m11, m12, m22] of eq. (2) in projected coordinates, m⁻².
    """

    depth: np.ndarray
    lengthscale: np.ndarray
    h_par: np.ndarray
    h_perp: np.ndarray
    direction: np.ndarray
    tensor: np.ndarray

    @property
    def anisotropy(self) -> np.ndarray:
        """r = h_par / h_perp ≥ 1."""
        return self.h_par / self.h_perp


@runtime_checkable
class Metric(Protocol):
    """What the mesher, the gauges, tiling and the GUI need of a metric field.

    The bathymetric metric (:class:`MetricField`), a tidal metric and their intersection all
    provide this; no caller reads their private state. Coordinates are projected metres of
    ``grid.crs``; sizes are true metres on the ellipsoid.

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

    3-point Gauss–Legendre quadrature in the segment parameter, the metric evaluated from the
    bathymetry at the quadrature points (exact when √(eᵀ g e) is a polynomial of degree ≤ 5
    along the edge).
    """
    e = b - a
    q = a[:, None, :] + GL_T[None, :, None] * e[:, None, :]
    t = metric.tensor_at(q.reshape(-1, 2)).reshape(len(e), 3, 3)
    ex, ey = e[:, None, 0], e[:, None, 1]
    quad = t[..., 0] * ex * ex + 2 * t[..., 1] * ex * ey + t[..., 2] * ey * ey
    return np.sqrt(np.maximum(quad, 0.0)) @ GL_W


def evaluate(depth: np.ndarray, grad: np.ndarray, scale: np.ndarray, p: MetricParams) -> MetricSample:
    """Apply eqs (2)–(7) pointwise.

    Parameters
    ----------
    depth : S float64
        D, metres, ≥ 0.
    grad : S + (2,) float64
        ∇D per true metre.
    scale : S float64
        Projection point scale factor k.
    p : MetricParams
    """
    # eq. (6) (eq. 3 bounded by h_min, h_max), on the true depth
    h_par = np.clip(p.h_star * np.sqrt(np.maximum(depth, 0.0) / p.D_star), p.h_min, p.h_max)
    # The depth floor enters eq. (5) only: it bounds ‖∇D/D‖ where D → 0 at the coast.
    d_eff = np.maximum(depth, p.depth_min)
    gnorm = np.hypot(grad[..., 0], grad[..., 1])
    with np.errstate(divide="ignore"):
        lengthscale = np.where(gnorm > 0, d_eff / np.where(gnorm > 0, gnorm, 1.0), np.inf)
    # eq. (7) with eq. (5), then the anisotropy cap
    h_perp = np.minimum(h_par, p.s * lengthscale)
    h_perp = np.maximum(h_perp, h_par / p.max_anisotropy)
    safe = np.where(gnorm > 0, gnorm, 1.0)
    nx = np.where(gnorm > 0, grad[..., 0] / safe, 0.0)
    ny = np.where(gnorm > 0, grad[..., 1] / safe, 1.0)
    vx, vy = -ny, nx  # along the isobaths, normal to ∇D
    a = 1.0 / (scale * h_par) ** 2
    b = 1.0 / (scale * h_perp) ** 2
    tensor = np.stack([vx * vx * a + nx * nx * b, vx * vy * a + nx * ny * b, vy * vy * a + ny * ny * b], axis=-1)
    return MetricSample(
        depth=np.asarray(depth, float),
        lengthscale=lengthscale,
        h_par=h_par,
        h_perp=h_perp,
        direction=np.stack([vx, vy], axis=-1),
        tensor=tensor,
    )


def _from_tensor(true_tensor: np.ndarray, scale: np.ndarray, depth: np.ndarray, lengthscale: np.ndarray) -> MetricSample:
    """A MetricSample from a tensor in true metres (sizes and direction from its eigenvectors)."""
    h_par, h_perp, direction = sizes(true_tensor)
    return MetricSample(depth, lengthscale, h_par, h_perp, direction, true_tensor / scale[..., None] ** 2)


def _box_widths(sigma: float, n: int = 3) -> list[int]:
    """Odd widths of ``n`` box filters whose cascade has variance σ² (Kovesi's two-width rule)."""
    wl = int(np.floor(np.sqrt(12 * sigma**2 / n + 1)))
    wl -= 1 - wl % 2
    m = int(round((12 * sigma**2 - n * wl**2 - 4 * n * wl - 3 * n) / (-4 * wl - 4)))
    return [wl if i < m else wl + 2 for i in range(n)]


def _upsample_index(n: int, f: int, nc: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower coarse index k (n,) and weight t (n,) of each of ``n`` fine nodes, for linear
    interpolation from ``nc`` ≥ 2 coarse cells, cell k being centred at fine k·f + (f − 1)/2."""
    u = np.clip((np.arange(n) - (f - 1) / 2) / f, 0.0, nc - 1.0)
    k = np.minimum(u.astype(np.int64), nc - 2)
    return k, u - k


def _blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur of a (c, ny, nx) C-contiguous array over its last two axes, σ in cells.

    σ < 2: a true Gaussian. Larger σ: the array is box-averaged and decimated by f = 2^k ≤ σ/2,
    blurred there by three box filters (a 3-box cascade matches a Gaussian's variance with
    w² = 4σ² + 1) and interpolated back bilinearly, so the cost stays O(N) whatever σ.
    """
    from scipy.ndimage import gaussian_filter, uniform_filter1d

    out = np.empty_like(a)
    if sigma < 2.0:
        for c in range(a.shape[0]):
            gaussian_filter(a[c], sigma, output=out[c], mode="nearest", truncate=3.0)
        return out
    ny, nx = a.shape[1:]
    f = 2 ** int(np.floor(np.log2(sigma / 2.0)))
    while f > 1 and min(ny, nx) < 2 * f:  # keep at least two coarse cells per axis
        f //= 2
    s = np.sqrt(max(sigma**2 - (f**2 - 1) / 12.0, 0.25)) / f  # σ left after the f-box, coarse cells
    widths = _box_widths(s)
    (j0, tj), (i0, ti) = _upsample_index(ny, f, -(-ny // f)), _upsample_index(nx, f, -(-nx // f))
    for c in range(a.shape[0]):
        x = a[c]
        if f > 1:
            x = np.pad(x, ((0, (-ny) % f), (0, (-nx) % f)), mode="edge")
            x = x.reshape(x.shape[0] // f, f, x.shape[1] // f, f).mean(axis=(1, 3))  # block means
        for w in widths:
            x = uniform_filter1d(uniform_filter1d(x, w, axis=0, mode="nearest"), w, axis=1, mode="nearest")
        if f == 1:
            out[c] = x
            continue
        rows = x[j0] * (1 - tj[:, None]) + x[j0 + 1] * tj[:, None]  # separable bilinear back
        out[c] = rows[:, i0] * (1 - ti) + rows[:, i0 + 1] * ti
    return out


@dataclass(frozen=True, eq=False)
class MetricField:
    """The metric as a field: evaluable on the projected grid and at arbitrary points.

    Point values are computed from D and ∇D sampled bilinearly from ``grid`` (the bathymetry),
    never from a previous mesh, so remeshing passes see the same field.
    """

    grid: ProjectedGrid
    params: MetricParams

    def at(self, xy: np.ndarray) -> MetricSample:
        """The metric at points ``xy`` (n, 2), projected metres."""
        depth, grad, k = self.grid.sample(xy)
        raw = evaluate(depth, grad, k, self.params)
        if not self.params.smoothing:
            return raw
        logt = self.grid.sample_field(self._smoothed_log, xy)
        return _from_tensor(spd_exp(logt), k, depth, raw.lengthscale)

    @cached_property
    def _smoothed_log(self) -> np.ndarray:
        """log of the true-metre tensor on the grid, Gaussian-averaged at the element scale.

        **Safeguard** ``smoothing`` (not in the paper): ∇D differenced at the source grid scale
        (5′ ≈ 4–9 km) rotates and jumps from node to node, while elements are 6–38 km; no mesh can
        be equilateral in a metric that varies inside its elements. We average log M
        (log-Euclidean mean, which keeps it positive definite) over a Gaussian of standard
        deviation ``smoothing · h_par`` (sea nodes only), interpolating between a few scales.
        """
        g = self.grid
        raw = self._raw_on_grid
        logt = spd_log(raw.tensor * g.scale[..., None] ** 2)  # back to true metres
        w = (g.depth > 0).astype(float)
        target = self.params.smoothing * raw.h_par / g.dx  # sigma in cells, per node
        sigmas = [0.0]
        while sigmas[-1] < target.max():
            sigmas.append(max(0.5, 2 * sigmas[-1]))
        # float32 halves the memory traffic of the filters; log M is ~ −20 ± 5, so 7 digits are ample
        lt = np.ascontiguousarray(np.moveaxis(logt, -1, 0), dtype=np.float32)  # (3, ny, nx)
        w = w.astype(np.float32)
        stack = np.concatenate([lt * w, w[None]])  # (4, ny, nx)
        # Per node, blend the two pyramid levels whose σ brackets the node's target σ.
        pos = np.interp(target, sigmas, np.arange(len(sigmas))).astype(np.float32)
        out = np.zeros_like(lt)
        for k, sg in enumerate(sigmas):
            wt = np.clip(1.0 - np.abs(pos - k), 0.0, 1.0)
            if not wt.any():
                continue
            if sg == 0:
                level = lt
            else:
                sm = _blur(stack, sg)
                # normalised convolution over sea nodes; the unsmoothed value where no sea is near
                level = np.where(sm[3] > 1e-6, sm[:3] / np.maximum(sm[3], 1e-6), lt)
            out += wt * level
        return np.ascontiguousarray(np.moveaxis(self._bounded(out), 0, -1), dtype=np.float64)

    def _bounded(self, log_t: np.ndarray) -> np.ndarray:
        """Re-impose eq. (6)'s h_min ≤ h_par ≤ h_max and the anisotropy cap on log tensors.

        Averaging tensors of different orientations shortens their long axis (a mean of crossed
        ellipses is rounder and smaller), so a smoothed h_par could fall below h_min. With
        log T = μ I + C, C traceless with eigenvalues ±ρ: log(1/h_par²) = μ − ρ is clamped to
        [−2 ln h_max, −2 ln h_min], ρ = ln r to [0, ln max_anisotropy]. ``log_t`` is
        (3, ny, nx) [l11, l12, l22] of true-metre tensors.
        """
        p = self.params
        l11, l12, l22 = log_t
        mu = 0.5 * (l11 + l22)
        rho = np.hypot(0.5 * (l11 - l22), l12)
        lam_par = np.clip(mu - rho, -2.0 * np.log(p.h_max), -2.0 * np.log(p.h_min))
        rho_b = np.minimum(rho, np.log(p.max_anisotropy))
        mu_b = lam_par + rho_b
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(rho > 0, rho_b / rho, 0.0)
        return np.stack([mu_b + f * (l11 - mu), f * l12, mu_b + f * (l22 - mu)])

    def tensor_at(self, xy: np.ndarray) -> np.ndarray:
        """(n, 3) C-contiguous [m11, m12, m22], m⁻² — the layout mmgpy reads correctly.

        The same values as ``at(xy).tensor``, without the sizes and directions (the mesher
        and the gauges call this on millions of points).
        """
        if not self.params.smoothing:
            return np.ascontiguousarray(self.at(xy).tensor, dtype=np.float64)
        v = self.grid.sample_field(self._log_and_scale, xy)
        return np.ascontiguousarray(spd_exp(v[:, :3]) / v[:, 3:] ** 2, dtype=np.float64)

    @cached_property
    def _log_and_scale(self) -> np.ndarray:
        """(ny, nx, 4): smoothed log tensor (true metres) and k, gathered in one pass."""
        return np.ascontiguousarray(np.concatenate([self._smoothed_log, self.grid.scale[..., None]], -1))

    @cached_property
    def _raw_on_grid(self) -> MetricSample:
        g = self.grid
        return evaluate(g.depth, g.grad, g.scale, self.params)

    @cached_property
    def on_grid(self) -> MetricSample:
        """The metric at every node of ``grid``, arrays of shape (ny, nx[, c])."""
        g = self.grid
        raw = self._raw_on_grid
        if not self.params.smoothing:
            return raw
        return _from_tensor(spd_exp(self._smoothed_log), g.scale, g.depth, raw.lengthscale)

    def restricted(self, bbox: tuple[float, float, float, float], margin: int = 3) -> "MetricField":
        """The same field on the sub-grid covering ``bbox`` (x0, x1, y0, y1 projected metres)
        plus ``margin`` nodes, for a tile task (tiling sends only this to a worker).

        Values inside ``bbox`` equal the full field's: the smoothed log tensor is computed on
        the whole grid first and cropped (smoothing a crop would differ near its edges).
        """
        g = self.grid
        x0, x1, y0, y1 = bbox
        i0 = max(int(np.floor((x0 - g.x[0]) / g.dx)) - margin, 0)
        i1 = min(int(np.ceil((x1 - g.x[0]) / g.dx)) + margin + 1, len(g.x))
        j0 = max(int(np.floor((y0 - g.y[0]) / g.dy)) - margin, 0)
        j1 = min(int(np.ceil((y1 - g.y[0]) / g.dy)) + margin + 1, len(g.y))
        if i1 - i0 < 2 or j1 - j0 < 2:
            i0, i1, j0, j1 = 0, len(g.x), 0, len(g.y)
        cut = (slice(j0, j1), slice(i0, i1))
        sub = ProjectedGrid(x=g.x[i0:i1].copy(), y=g.y[j0:j1].copy(), elevation=g.elevation[cut].copy(),
                            depth=g.depth[cut].copy(), grad=g.grad[cut].copy(), scale=g.scale[cut].copy(),
                            projector=g.projector)
        out = MetricField(sub, self.params)
        if self.params.smoothing:
            out.__dict__["_smoothed_log"] = np.ascontiguousarray(self._smoothed_log[cut])
        return out

    def with_params(self, params: MetricParams) -> "MetricField":
        """The same bathymetry with other design parameters (cheap: the grid is shared)."""
        return MetricField(self.grid, params)

    @property
    def size_bounds(self) -> tuple[float, float]:
        return self.params.h_min, self.params.h_max

    def density_on_grid(self) -> np.ndarray:
        """(ny, nx) predicted triangles per grid cell, (4/√3) · A_cell / (h_par h_perp).

        A triangle equilateral with unit edges in the metric has area √3/4 there; the cell area
        is true area (projected cell area / k²).
        """
        cell = self.grid.dx * self.grid.dy / self.grid.scale**2
        if self.params.smoothing:
            # 1/(h_par h_perp) = √det M = exp(tr(log M) / 2): no eigen-decomposition needed
            inv_area = np.exp(0.5 * (self._smoothed_log[..., 0] + self._smoothed_log[..., 2]))
        else:
            m = self.on_grid
            inv_area = 1.0 / (m.h_par * m.h_perp)
        return (4.0 / np.sqrt(3.0)) * cell * inv_area

    def density(self, mask: np.ndarray | None = None) -> float:
        """Predicted number of triangles, N ≈ (4/√3) ∫ dA / (h_par h_perp) over ``mask``."""
        dens = self.density_on_grid()
        return float(dens[mask].sum() if mask is not None else dens.sum())
