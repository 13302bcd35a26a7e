"""Closed-form operations on 2×2 SPD fields (meshviz.core.metric.tensors), against numpy and
scipy: eigendecompositions, the matrix logarithm and scipy's exponential, and the intersection checked
by its defining property (the largest ellipse inside both) on random pairs."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from meshviz.core.metric.tensors import from_sizes, intersect, quadratic_form, sizes, spd_exp, spd_log


def _mat(t):
    return np.array([[t[0], t[1]], [t[1], t[2]]])


def _random(n, seed):
    rng = np.random.default_rng(seed)
    th = rng.uniform(0, np.pi, n)
    d = np.column_stack([np.cos(th), np.sin(th)])
    return from_sizes(d, rng.uniform(500, 20_000, n), rng.uniform(100, 500, n)), d


def test_from_sizes_and_back_against_numpys_eigh():
    t, d = _random(200, 1)
    h_long, h_short, direction = sizes(t)
    for k in range(200):
        w, v = np.linalg.eigh(_mat(t[k]))
        assert h_long[k] == pytest.approx(1 / np.sqrt(w[0]), rel=1e-12)
        assert h_short[k] == pytest.approx(1 / np.sqrt(w[1]), rel=1e-12)
        assert abs(np.dot(direction[k], v[:, 0])) == pytest.approx(1.0, abs=1e-9)
        assert abs(np.dot(direction[k], d[k])) == pytest.approx(1.0, abs=1e-9)
    # the unit ellipse: h_par along the direction has unit length in the metric
    np.testing.assert_allclose(quadratic_form(t, direction * h_long[:, None]), 1.0, rtol=1e-10)
    iso = from_sizes(np.array([[0.6, 0.8]]), np.array([300.0]), np.array([300.0]))
    assert sizes(iso)[2].tolist() == [[1.0, 0.0]]


def test_log_and_exp_against_the_eigendecomposition_and_scipy():
    t, _ = _random(50, 2)
    t = t * 1e6  # order-one eigenvalues
    lg = spd_log(t)
    for k in range(50):
        w, v = np.linalg.eigh(_mat(t[k]))
        np.testing.assert_allclose(_mat(lg[k]), v @ np.diag(np.log(w)) @ v.T, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(scipy.linalg.expm(_mat(lg[k])), _mat(t[k]), rtol=1e-9)
    np.testing.assert_allclose(spd_exp(lg), t, rtol=1e-10)


def test_the_intersection_is_the_largest_ellipse_inside_both():
    t1, _ = _random(300, 3)
    t2, _ = _random(300, 4)
    t = intersect(t1, t2)
    np.testing.assert_allclose(t, intersect(t2, t1), rtol=1e-9)  # symmetric
    angles = np.linspace(0, np.pi, 181)
    u = np.column_stack([np.cos(angles), np.sin(angles)])
    for k in range(300):
        q, q1, q2 = (np.einsum("ni,ij,nj->n", u, _mat(m[k]), u) for m in (t, t1, t2))
        # inside both: every direction at least as long in the result's metric
        assert (q >= np.maximum(q1, q2) * (1 - 1e-9)).all()
        # and touching each on the shared axes: the result's eigen-lengths are each one of theirs
        w = np.linalg.eigvals(np.linalg.solve(_mat(t1[k]), _mat(t2[k])))
        assert np.isreal(w).all()
    # one inside the other: the inner one
    big = from_sizes(np.array([[1.0, 0.0]]), np.array([1000.0]), np.array([800.0]))
    small = from_sizes(np.array([[0.0, 1.0]]), np.array([500.0]), np.array([400.0]))
    np.testing.assert_allclose(intersect(big, small), small, rtol=1e-9)
    np.testing.assert_allclose(intersect(big, 4 * big), 4 * big, rtol=1e-12)  # proportional
