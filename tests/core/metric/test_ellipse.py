"""Tidal current ellipses (meshviz.core.metric.tides.ellipse) against the current itself: the
velocity u(t) = Re(U e^{iωt}), v(t) = Re(V e^{iωt}) sampled over one cycle gives the largest
and smallest speeds (the semi-axes), the direction of the largest (the inclination), the sense
of rotation (the sign of the minor axis), when it peaks (the phase) and the mean products (the
covariance); the covariance's axes are checked against numpy's eigendecomposition."""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.metric.tides.ellipse import axes_from_covariance, covariance, ellipse, from_ellipse

WT = np.linspace(0.0, 2 * np.pi, 20_001)[:-1]  # ωt over one cycle


def _sampled(U, V):
    u = (U * np.exp(1j * WT)).real
    v = (V * np.exp(1j * WT)).real
    return u, v


def _cases(n=40, seed=5):
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.05, 2.0, n) * np.exp(1j * rng.uniform(-np.pi, np.pi, n)),
            rng.uniform(0.05, 2.0, n) * np.exp(1j * rng.uniform(-np.pi, np.pi, n)))


def test_axes_inclination_rotation_and_phase_from_the_sampled_current():
    for U, V in zip(*_cases()):
        e = ellipse(U, V)
        u, v = _sampled(U, V)
        speed = np.hypot(u, v)
        k = int(np.argmax(speed))
        assert float(e.major) == pytest.approx(speed.max(), rel=1e-6)
        assert abs(float(e.minor)) == pytest.approx(speed.min(), rel=1e-4, abs=1e-6)
        # the major axis points along the fastest current (either way along it)
        angle = np.degrees(np.arctan2(v[k], u[k])) % 180.0
        d = abs(angle - float(e.inclination))
        assert min(d, 180.0 - d) < 0.05
        assert 0.0 <= float(e.inclination) < 180.0 and 0.0 <= float(e.phase) < 360.0
        # counter-clockwise rotation (u v' − v u' > 0) is a positive minor axis
        ccw = np.mean(u * np.gradient(v) - v * np.gradient(u)) > 0
        assert (float(e.minor) > 0) == ccw
        # at ωt = phase the current is the largest, pointing along +inclination
        g = np.radians(float(e.phase))
        ug, vg = (U * np.exp(1j * g)).real, (V * np.exp(1j * g)).real
        th = np.radians(float(e.inclination))
        assert ug * np.cos(th) + vg * np.sin(th) == pytest.approx(float(e.major), rel=1e-9)


def test_from_ellipse_is_the_inverse():
    major, minor = np.array([1.0, 0.8, 0.3]), np.array([0.05, -0.4, 0.29])
    incl, phase = np.array([30.0, 135.0, 0.0]), np.array([10.0, 250.0, 359.0])
    u, v = from_ellipse(major, minor, incl, phase)
    e = ellipse(u, v)
    np.testing.assert_allclose(e.major, major, rtol=1e-12)
    np.testing.assert_allclose(e.minor, minor, rtol=1e-12)
    np.testing.assert_allclose(e.inclination, incl, atol=1e-9)
    np.testing.assert_allclose(e.phase, phase, atol=1e-9)
    assert e.ratio == pytest.approx(major / np.abs(minor))


def test_covariance_is_the_mean_product_over_a_cycle():
    U, V = _cases(10)
    c = covariance(U, V)
    for k in range(10):
        u, v = _sampled(U[k], V[k])
        np.testing.assert_allclose(c[k], [np.mean(u * u), np.mean(u * v), np.mean(v * v)],
                                   rtol=1e-9, atol=1e-12)


def test_the_covariance_axes_are_the_ellipse_axes():
    U, V = _cases(30, seed=9)
    c = covariance(U, V)
    major, minor, direction = axes_from_covariance(c)
    e = ellipse(U, V)
    np.testing.assert_allclose(major, e.major, rtol=1e-9)
    np.testing.assert_allclose(minor, np.abs(e.minor), rtol=1e-6, atol=1e-9)
    for k in range(30):
        w, vec = np.linalg.eigh([[c[k, 0], c[k, 1]], [c[k, 1], c[k, 2]]])
        assert major[k] == pytest.approx(np.sqrt(2 * w[1]), rel=1e-9)
        assert abs(np.dot(direction[k], vec[:, 1])) == pytest.approx(1.0, abs=1e-9)
    # a circle has no major axis: east by convention
    m, n, d = axes_from_covariance(covariance(np.array([1.0]), np.array([1j])))
    assert m[0] == pytest.approx(n[0]) and d[0].tolist() == [1.0, 0.0]
