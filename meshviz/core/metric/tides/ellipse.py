"""Tidal current ellipses from complex velocity amplitudes (Foreman & Henry 1989).

A constituent's current is ``u(t) = Re(U e^{iωt})``, ``v(t) = Re(V e^{iωt})`` with complex
amplitudes ``U = |U| e^{-i g_u}`` (phase lag g). The velocity vector ``w = u + i v`` is the sum of
a counter-clockwise vector ``W+ e^{iωt}`` and a clockwise one ``W- e^{-iωt}``, with
``W+ = (U + iV)/2`` and ``W- = conj(U − iV)/2``; the ellipse's semi-axes are ``|W+| ± |W-|`` and
its major axis points at ``(arg W+ + arg W-)/2``.

Only the major axis, the two semi-axes and the inclination enter the metric. They do not
depend on the phase sign convention: the other convention (``e^{+ig}``) swaps W+ and W-, which
flips the sign of the minor axis (the sense of rotation) and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Ellipses:
    """Ellipse parameters of one constituent (arrays of any common shape ``S``).

    Attributes
    ----------
    major : S float64
        Semi-major axis, the largest current speed over a cycle, m/s (≥ 0).
    minor : S float64
        Semi-minor axis, m/s, signed: > 0 when the current vector turns counter-clockwise.
    inclination : S float64
        Angle of the major axis, degrees counter-clockwise from east, in [0, 180).
    phase : S float64
        Phase lag of the largest current behind the equilibrium argument, degrees in [0, 360).
    """

    major: np.ndarray
    minor: np.ndarray
    inclination: np.ndarray
    phase: np.ndarray

    @property
    def ratio(self) -> np.ndarray:
        """major / |minor| ≥ 1 (inf for a rectilinear current)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.major > 0, self.major / np.abs(self.minor), 1.0)


def ellipse(u: np.ndarray, v: np.ndarray) -> Ellipses:
    """Foreman's ellipse parameters from complex amplitudes ``u`` (eastward) and ``v``
    (northward), m/s, any common shape."""
    u = np.asarray(u, complex)
    v = np.asarray(v, complex)
    wp = 0.5 * (u + 1j * v)
    wm = 0.5 * np.conj(u - 1j * v)
    ap, am = np.abs(wp), np.abs(wm)
    ep, em = np.angle(wp), np.angle(wm)
    incl = 0.5 * (ep + em)
    phase = 0.5 * (em - ep)
    # Bring the inclination into [0, π): a half turn of the axis is a half period of phase.
    turns = np.floor(incl / np.pi)
    incl = incl - turns * np.pi
    phase = phase + turns * np.pi
    return Ellipses(ap + am, ap - am, np.degrees(incl), np.degrees(phase) % 360.0)


def from_ellipse(major, minor, inclination, phase=0.0) -> tuple[np.ndarray, np.ndarray]:
    """Complex amplitudes (u, v), m/s, of the ellipse (inverse of :func:`ellipse`).

    ``inclination`` and ``phase`` in degrees; ``minor`` signed (> 0 counter-clockwise).
    """
    major = np.asarray(major, float)
    minor = np.asarray(minor, float)
    th = np.radians(inclination)
    g = np.radians(phase)
    wp = 0.5 * (major + minor) * np.exp(1j * (th - g))
    wm = 0.5 * (major - minor) * np.exp(1j * (th + g))
    return wp + np.conj(wm), -1j * (wp - np.conj(wm))


def covariance(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The current's second-moment tensor over a cycle, S + (3,) [⟨u u⟩, ⟨u v⟩, ⟨v v⟩], m²/s².

    ½ [|U|², Re(U V̄), |V|²]: its eigenvalues are major²/2 and minor²/2 and its leading
    eigenvector is the major axis. Unlike the inclination it has no 180° wrap, and it does not
    depend on the phase, so it is what gets averaged and interpolated.
    """
    u = np.asarray(u, complex)
    v = np.asarray(v, complex)
    return 0.5 * np.stack([np.abs(u) ** 2, (u * np.conj(v)).real, np.abs(v) ** 2], axis=-1)


def axes_from_covariance(c: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(major, |minor| (m/s), unit major-axis direction S + (2,)) of covariance tensors S + (3,).

    The direction is (1, 0) where the ellipse is a circle (no major axis).
    """
    a, b, d = c[..., 0], c[..., 1], c[..., 2]
    m = 0.5 * (a + d)
    r = np.hypot(0.5 * (a - d), b)
    hi, lo = m + r, np.maximum(m - r, 0.0)
    # eigenvector of the larger eigenvalue: (b, hi − a) or (hi − d, b), whichever is longer
    v1 = np.stack([b, hi - a], axis=-1)
    v2 = np.stack([hi - d, b], axis=-1)
    n1, n2 = np.hypot(v1[..., 0], v1[..., 1]), np.hypot(v2[..., 0], v2[..., 1])
    v = np.where((n1 >= n2)[..., None], v1, v2)
    n = np.maximum(n1, n2)
    circle = n <= 1e-12 * np.maximum(m, 1e-300)
    direction = np.where(circle[..., None], np.array([1.0, 0.0]), v / np.where(circle, 1.0, n)[..., None])
    return np.sqrt(2.0 * np.maximum(hi, 0.0)), np.sqrt(2.0 * lo), direction
