"""Eqs (2)–(7) against hand values, on an analytic shelf–slope–ocean profile like Fig. 2."""

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.metric import evaluate, spd_exp, spd_log
from meshviz.core.params import COARSE, FINE, MetricParams
from tests.conftest import shelf_profile

P = dataclasses.replace(COARSE.metric, depth_min=1e-9, max_anisotropy=1e12, smoothing=0.0)


def profile_sample(p=P):
    x_km = np.linspace(0.0, 200.0, 401)
    depth = shelf_profile(x_km)
    slope = np.gradient(depth, x_km * 1e3)
    grad = np.stack([slope, np.zeros_like(slope)], axis=-1)
    return x_km, depth, slope, evaluate(depth, grad, np.ones_like(depth), p)


def test_h_par_follows_eq6_on_the_profile():
    x, depth, _, m = profile_sample()
    shelf = x < 40
    # eq. (3) on the shelf: 6 km * sqrt(100 / 25) = 12 km
    assert np.allclose(m.h_par[shelf], 12_000.0)
    # ocean: 6 km * sqrt(4000 / 25) = 75.9 km, clamped to h_max = 38 km by eq. (6)
    assert np.allclose(m.h_par[x > 160], 38_000.0)
    mid = (depth > 100) & (depth < 1000)
    assert np.allclose(m.h_par[mid], 6_000.0 * np.sqrt(depth[mid] / 25.0))


def test_h_perp_follows_eqs_5_and_7_on_the_slope():
    x, depth, slope, m = profile_sample()
    # on the slope |∇D| = 3900 m / 100 km; at D = 1000 m, s D/|∇D| = 0.3 * 1000 / 0.039 = 7.69 km
    i = np.argmin(np.abs(depth - 1000.0))
    assert m.h_perp[i] == pytest.approx(0.3 * depth[i] / 0.039, rel=1e-9)
    assert m.h_perp[i] == pytest.approx(0.3 * depth[i] / abs(slope[i]), rel=1e-12)
    assert m.h_perp[i] < m.h_par[i]
    # flat shelf and ocean: no gradient, h_perp = h_par (isotropic), lengthscale infinite
    flat = (x < 40) | (x > 160)
    assert np.array_equal(m.h_perp[flat], m.h_par[flat])
    assert np.all(np.isinf(m.lengthscale[flat]))


def test_tensor_is_eq2_with_direction_along_isobaths():
    depth = np.array([500.0])
    grad = np.array([[0.03, 0.04]])  # |∇D| = 0.05, along (0.6, 0.8)
    m = evaluate(depth, grad, np.ones(1), P)
    v = m.direction[0]
    n = np.array([0.6, 0.8])
    assert abs(v @ n) < 1e-15 and np.hypot(*v) == pytest.approx(1.0)
    t = m.tensor[0]
    M = np.array([[t[0], t[1]], [t[1], t[2]]])
    assert v @ M @ v == pytest.approx(1 / m.h_par[0] ** 2, rel=1e-12)
    assert n @ M @ n == pytest.approx(1 / m.h_perp[0] ** 2, rel=1e-12)
    assert m.h_perp[0] == pytest.approx(0.3 * 500 / 0.05)
    # eq. (2) written out
    vx, vy = v
    a, b = 1 / m.h_par[0] ** 2, 1 / m.h_perp[0] ** 2
    assert t == pytest.approx([vx**2 * a + vy**2 * b, vx * vy * (a - b), vy**2 * a + vx**2 * b], rel=1e-12)


def test_isotropic_where_gradient_vanishes_and_scale_factor():
    m = evaluate(np.array([100.0]), np.zeros((1, 2)), np.array([1.04]), P)
    h = 12_000.0 * 1.04  # projected metres
    assert m.tensor[0] == pytest.approx([1 / h**2, 0.0, 1 / h**2], rel=1e-12)


def test_safeguards_bound_h_perp():
    depth = np.array([0.0, 2.0])  # the coast: D -> 0, eq. (5) gives h_perp -> 0
    grad = np.array([[0.01, 0.0], [0.01, 0.0]])
    raw = evaluate(depth, grad, np.ones(2), P)
    assert raw.h_perp[0] < 1e-3
    safe = evaluate(depth, grad, np.ones(2), dataclasses.replace(P, depth_min=25.0, max_anisotropy=10.0))
    assert safe.h_perp[0] == pytest.approx(0.3 * 25.0 / 0.01)  # 750 m, depth floored at 25 m
    capped = evaluate(depth, grad, np.ones(2), dataclasses.replace(P, depth_min=1.0, max_anisotropy=4.0))
    assert capped.h_perp[1] == pytest.approx(6_000.0 / 4.0)
    assert np.all(capped.anisotropy <= 4.0 + 1e-12)


def test_spd_log_exp_round_trip():
    rng = np.random.default_rng(0)
    A = rng.normal(size=(50, 2, 2))
    S = A @ A.transpose(0, 2, 1) + 0.1 * np.eye(2)
    t = np.stack([S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]], axis=-1)
    assert np.allclose(spd_exp(spd_log(t)), t, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize(
    "kwargs",
    [dict(h_min=7000.0, h_max=6000.0), dict(s=0.0), dict(s=-1.0), dict(h_star=0.0), dict(D_star=-5.0),
     dict(max_anisotropy=0.5), dict(smoothing=-1.0), dict(h_min=float("nan"))],
)
def test_bad_parameters_raise_parameter_error(kwargs):
    with pytest.raises(ParameterError):
        MetricParams(**kwargs)


def test_presets_are_table1():
    c, f = COARSE.metric, FINE.metric
    assert (c.D_star, c.h_star, c.s, c.h_min, c.h_max) == (25.0, 6000.0, 0.3, 6000.0, 38000.0)
    assert (f.D_star, f.h_star, f.s, f.h_min, f.h_max) == (10.0, 500.0, 0.05, 500.0, 5000.0)


def test_closed_form_log_exp_match_eigendecomposition():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(200, 2, 2))
    S = A @ A.transpose(0, 2, 1) + 0.01 * np.eye(2)
    S[0] = np.diag([3.0, 3.0])  # isotropic: the closed forms' r = 0 branch
    lam, vec = np.linalg.eigh(S)
    L = np.einsum("kij,kj,klj->kil", vec, np.log(lam), vec)
    t = np.stack([S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]], axis=-1)
    assert np.allclose(spd_log(t), np.stack([L[:, 0, 0], L[:, 0, 1], L[:, 1, 1]], -1), atol=1e-10)


def test_sizes_and_direction_recovered_from_a_tensor():
    from meshviz.core.metric import _from_tensor

    depth = np.array([500.0, 100.0])
    grad = np.array([[0.03, 0.04], [0.0, 0.0]])
    m = evaluate(depth, grad, np.ones(2), P)
    back = _from_tensor(m.tensor, np.ones(2), depth, m.lengthscale)
    assert np.allclose(back.h_par, m.h_par) and np.allclose(back.h_perp, m.h_perp)
    assert abs(abs(back.direction[0] @ m.direction[0]) - 1) < 1e-12  # same axis (sign free)
    assert np.allclose(back.direction[1], [1.0, 0.0])  # isotropic


def test_smoothed_metric_keeps_the_bounds(synthetic_bathymetry):
    from meshviz.core.pipeline import prepare
    from meshviz.core.params import Params

    p = dataclasses.replace(COARSE.metric, h_min=3000.0, h_star=3000.0, h_max=20000.0, smoothing=2.0)
    mf = prepare(synthetic_bathymetry, Params(metric=p)).metric(p)
    m = mf.on_grid
    tol = 1e-5  # the smoothed log tensor is stored in float32
    assert m.h_par.min() >= p.h_min * (1 - tol) and m.h_par.max() <= p.h_max * (1 + tol)
    assert (m.h_par / m.h_perp).max() <= p.max_anisotropy * (1 + tol)
    assert (m.h_perp <= m.h_par * (1 + tol)).all()
    # smoothing changes the field where it varies (the slope) ...
    raw = dataclasses.replace(p, smoothing=0.0)
    r = prepare(synthetic_bathymetry, Params(metric=raw)).metric(raw).on_grid
    assert np.abs(m.h_perp / r.h_perp - 1).max() > 0.1
    # ... and not where it is uniform
    from meshviz.core.bathymetry import Bathymetry

    lon, lat = np.linspace(-9, -4, 41), np.linspace(54, 57, 31)
    flat = Bathymetry(lon, lat, np.full((31, 41), -500.0), "flat", "z")
    fm = prepare(flat, Params(metric=p)).metric(p).on_grid
    assert np.allclose(fm.h_par, p.h_star * np.sqrt(500 / p.D_star), rtol=tol)
    assert np.allclose(fm.h_perp, fm.h_par, rtol=tol)
