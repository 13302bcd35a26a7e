"""Closed-form operations on fields of 2×2 symmetric positive-definite tensors.

A tensor is stored as its three components ``[m11, m12, m22]`` on the last axis (shape
``S + (3,)``), the layout mmgpy reads. Every function here is vectorised and uses no eigen
solver: a symmetric 2×2 matrix is ``m·I + B`` with ``B`` traceless, whose eigenvalues are
``m ± r`` with ``r = hypot((a − c)/2, b)``.
"""

from __future__ import annotations

import numpy as np


def split(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric 2×2 [a, b, c] (..., 3) as m·I + B with B traceless: m, r (B's eigenvalues ±r)."""
    a, b, c = t[..., 0], t[..., 1], t[..., 2]
    return 0.5 * (a + c), np.hypot(0.5 * (a - c), b)


def _apply(t: np.ndarray, f_mid: np.ndarray, f_b: np.ndarray, m: np.ndarray) -> np.ndarray:
    """f(T) = f_mid·I + f_b·(T − m·I), componentwise, for the closed forms below."""
    out = np.empty_like(t)
    out[..., 0] = f_mid + f_b * (t[..., 0] - m)
    out[..., 1] = f_b * t[..., 1]
    out[..., 2] = f_mid + f_b * (t[..., 2] - m)
    return out


def spd_log(t: np.ndarray) -> np.ndarray:
    """Matrix logarithm of SPD tensors [m11, m12, m22] (..., 3), in closed form (no trig).

    With eigenvalues λ = m ± r: log T = ½ log(λ1 λ2) I + (log λ1 − log λ2) / (2r) · (T − m I).
    """
    m, r = split(t)
    l1, l2 = np.log(m + r), np.log(np.maximum(m - r, 1e-300))
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(r > 1e-12 * m, (l1 - l2) / (2.0 * r), 1.0 / m)
    return _apply(t, 0.5 * (l1 + l2), k, m)


def spd_exp(t: np.ndarray) -> np.ndarray:
    """Matrix exponential of symmetric tensors [m11, m12, m22] (..., 3), in closed form.

    exp T = e^m (cosh r · I + sinh r / r · (T − m I)).
    """
    m, r = split(t)
    em = np.exp(m)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = np.where(r > 1e-12, np.sinh(r) / r, 1.0)
    return _apply(t, em * np.cosh(r), em * k, m)


def from_sizes(direction: np.ndarray, h_par: np.ndarray, h_perp: np.ndarray) -> np.ndarray:
    """Eq. (2): the tensor with size ``h_par`` along the unit ``direction`` (S + (2,)) and
    ``h_perp`` across it → S + (3,) [m11, m12, m22] (units: 1 / (unit of h)²)."""
    vx, vy = direction[..., 0], direction[..., 1]
    a = 1.0 / h_par**2
    b = 1.0 / h_perp**2
    return np.stack([vx * vx * a + vy * vy * b, vx * vy * (a - b), vy * vy * a + vx * vx * b], axis=-1)


def sizes(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse of :func:`from_sizes`: (h_long, h_short, unit direction of h_long (S + (2,))).

    ``h_long ≥ h_short``; the direction is (1, 0) where the tensor is isotropic.
    """
    m, r = split(t)
    lo, hi = np.maximum(m - r, 1e-300), m + r  # lo = 1/h_long², hi = 1/h_short²
    a, b, c = t[..., 0], t[..., 1], t[..., 2]
    # eigenvector of lo: (b, lo − a) or (lo − c, b), whichever is longer
    v1 = np.stack([b, lo - a], axis=-1)
    v2 = np.stack([lo - c, b], axis=-1)
    n1, n2 = np.hypot(v1[..., 0], v1[..., 1]), np.hypot(v2[..., 0], v2[..., 1])
    v = np.where((n1 >= n2)[..., None], v1, v2)
    n = np.maximum(n1, n2)
    iso = n <= 1e-12 * m
    direction = np.where(iso[..., None], np.array([1.0, 0.0]), v / np.where(iso, 1.0, n)[..., None])
    return 1.0 / np.sqrt(lo), 1.0 / np.sqrt(hi), direction


def quadratic_form(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """vᵀ t v for tensors t (..., 3) [m11, m12, m22] and vectors v (..., 2), broadcast → (...)."""
    return t[..., 0] * v[..., 0] ** 2 + 2 * t[..., 1] * v[..., 0] * v[..., 1] + t[..., 2] * v[..., 1] ** 2


def _relative(t1: np.ndarray, t2: np.ndarray):
    """N = t1⁻¹ t2 (a 2×2 with real positive eigenvalues; its eigenvectors are the basis that
    diagonalises both tensors) as (n11, n12, n21, n22), its trace and the half-gap of its
    eigenvalues (their mean ± that gap)."""
    a1, b1, c1 = t1[..., 0], t1[..., 1], t1[..., 2]
    det1 = a1 * c1 - b1 * b1
    a2, b2, c2 = t2[..., 0], t2[..., 1], t2[..., 2]
    n11 = (c1 * a2 - b1 * b2) / det1
    n12 = (c1 * b2 - b1 * c2) / det1
    n21 = (a1 * b2 - b1 * a2) / det1
    n22 = (a1 * c2 - b1 * b2) / det1
    tr, dt = n11 + n22, n11 * n22 - n12 * n21
    disc = np.sqrt(np.maximum(0.25 * tr * tr - dt, 0.0))
    return (n11, n12, n21, n22), tr, disc


def relative_eigenvalues(t1: np.ndarray, t2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (smaller, larger) of t1⁻¹ t2 for SPD tensors [m11, m12, m22] (S + (3,)): the
    squared factors by which lengths measured in ``t1`` grow in ``t2``, at least and at most."""
    _, tr, disc = _relative(t1, t2)
    return 0.5 * tr - disc, 0.5 * tr + disc


def intersect(t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """Metric intersection by simultaneous reduction (Frey & George 2000, §10.6).

    The result's unit ellipse is the largest one contained in both unit ellipses: in the basis
    P that diagonalises ``t1⁻¹ t2`` (both tensors are diagonal there), each eigenvalue is the
    larger of the two, i.e. along every shared eigenvector the smaller size wins. Exact when one
    ellipse contains the other (the result is that one); symmetric in its arguments.

    Parameters
    ----------
    t1, t2 : S + (3,) float64
        SPD tensors [m11, m12, m22].
    """
    (n11, n12, n21, n22), tr, disc = _relative(t1, t2)
    l1, l2 = 0.5 * tr + disc, 0.5 * tr - disc
    # eigenvectors of N: (n12, l − n11) or (l − n22, n21), whichever is longer
    def vec(lam):
        u = np.stack([n12, lam - n11], axis=-1)
        w = np.stack([lam - n22, n21], axis=-1)
        nu, nw = np.hypot(u[..., 0], u[..., 1]), np.hypot(w[..., 0], w[..., 1])
        return np.where((nu >= nw)[..., None], u, w), np.maximum(nu, nw)

    (e1, ne1), (e2, ne2) = vec(l1), vec(l2)
    # Where N ∝ I (proportional tensors) the eigenvectors are undefined: take the larger tensor.
    scale = np.maximum(np.abs(tr), 1e-300)
    degenerate = (disc <= 1e-9 * scale) | (ne1 <= 1e-12 * scale) | (ne2 <= 1e-12 * scale)

    # In basis P = [e1 e2], Pᵀ t P is diagonal for both tensors; take the larger entry per axis.
    d1 = np.maximum(quadratic_form(t1, e1), quadratic_form(t2, e1))
    d2 = np.maximum(quadratic_form(t1, e2), quadratic_form(t2, e2))
    # t = P⁻ᵀ diag(d1, d2) P⁻¹
    p11, p21, p12, p22 = e1[..., 0], e1[..., 1], e2[..., 0], e2[..., 1]
    detp = p11 * p22 - p12 * p21
    detp = np.where(degenerate, 1.0, detp)
    q11, q12, q21, q22 = p22 / detp, -p12 / detp, -p21 / detp, p11 / detp  # P⁻¹
    out = np.stack([
        d1 * q11 * q11 + d2 * q21 * q21,
        d1 * q11 * q12 + d2 * q21 * q22,
        d1 * q12 * q12 + d2 * q22 * q22,
    ], axis=-1)
    bigger = np.where((t1[..., 0] + t1[..., 2] >= t2[..., 0] + t2[..., 2])[..., None], t1, t2)
    return np.where(degenerate[..., None], bigger, out)
