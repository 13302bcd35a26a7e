"""Eqs (2)–(7) against hand values, on an analytic shelf–slope–ocean profile like Fig. 2."""

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.metric.paper import evaluate, project, unproject
from meshviz.core.metric.tensors import from_sizes, intersect, sizes, spd_exp, spd_log
from meshviz.core.params import COARSE, FINE, MetricParams
from tests.conftest import shelf_profile

P = dataclasses.replace(COARSE.metric, depth_min=1e-9, max_anisotropy=1e12)


def eye(n):
    """n identity Jacobians (a projection that keeps true metres)."""
    return np.tile(np.eye(2), (n, 1, 1))


def profile_sample(p=P):
    x_km = np.linspace(0.0, 200.0, 401)
    depth = shelf_profile(x_km)
    slope = np.gradient(depth, x_km * 1e3)
    grad = np.stack([slope, np.zeros_like(slope)], axis=-1)
    return x_km, depth, slope, evaluate(depth, grad, eye(len(depth)), p)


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
    m = evaluate(depth, grad, eye(1), P)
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
    k = 1.04
    m = evaluate(np.array([100.0]), np.zeros((1, 2)), k * eye(1), P)
    h = 12_000.0 * k  # projected metres
    assert m.tensor[0] == pytest.approx([1 / h**2, 0.0, 1 / h**2], rel=1e-12)


def test_non_conformal_jacobian_stretches_each_direction_by_its_own_scale():
    # EPSG:4087 at 63°N: east stretched by 2.197, north by 0.9987 (true → projected metres)
    jac = np.array([[[2.197, 0.0], [0.0, 0.9987]]])
    depth = np.array([500.0])
    grad = np.array([[0.0, 0.05]])  # ∇D due north: isobaths run east–west
    m = evaluate(depth, grad, jac, P)
    t = m.tensor[0]
    # along the isobath (east) the target is h_par true metres = 2.197 h_par projected metres
    assert t[0] == pytest.approx(1 / (2.197 * m.h_par[0]) ** 2, rel=1e-12)
    assert t[2] == pytest.approx(1 / (0.9987 * m.h_perp[0]) ** 2, rel=1e-12)
    assert t[1] == pytest.approx(0.0, abs=1e-30)
    assert np.allclose(unproject(m.tensor, jac), project(m.tensor, np.linalg.inv(jac)))
    # a single isotropic factor √(areal scale) = 1.48 would be 33 % short east–west
    assert 1 / np.sqrt(t[0]) / (1.4813 * m.h_par[0]) == pytest.approx(2.197 / 1.4813)


def test_safeguards_bound_h_perp():
    depth = np.array([0.0, 2.0])  # the coast: D -> 0, eq. (5) gives h_perp -> 0
    grad = np.array([[0.01, 0.0], [0.01, 0.0]])
    raw = evaluate(depth, grad, eye(2), P)
    assert raw.h_perp[0] < 1e-3
    safe = evaluate(depth, grad, eye(2), dataclasses.replace(P, depth_min=25.0, max_anisotropy=10.0))
    assert safe.h_perp[0] == pytest.approx(0.3 * 25.0 / 0.01)  # 750 m, depth floored at 25 m
    capped = evaluate(depth, grad, eye(2), dataclasses.replace(P, depth_min=1.0, max_anisotropy=4.0))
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
     dict(max_anisotropy=0.5), dict(depth_min=0.0), dict(h_min=float("nan"))],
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
    depth = np.array([500.0, 100.0])
    grad = np.array([[0.03, 0.04], [0.0, 0.0]])
    m = evaluate(depth, grad, eye(2), P)
    h_long, h_short, d = sizes(m.tensor)
    assert np.allclose(h_long, m.h_par) and np.allclose(h_short, m.h_perp)
    assert abs(abs(d[0] @ m.direction[0]) - 1) < 1e-12  # same axis (sign free)
    assert np.allclose(d[1], [1.0, 0.0])  # isotropic
    assert np.allclose(from_sizes(d, h_long, h_short), m.tensor, rtol=1e-12)


def test_intersection_is_the_largest_ellipse_inside_both():
    east = np.array([[1.0, 0.0]])
    t1 = from_sizes(east, np.array([10.0]), np.array([1.0]))  # long east–west
    t2 = from_sizes(east, np.array([5.0]), np.array([5.0]))  # a circle of 5
    h_long, h_short, d = sizes(intersect(t1, t2))
    assert (h_long[0], h_short[0]) == pytest.approx((5.0, 1.0))  # hand value: min per axis
    # crossed ellipses: the result lies inside both (M − M_i positive semi-definite)
    north = np.array([[0.0, 1.0]])
    t3 = from_sizes(north, np.array([10.0]), np.array([1.0]))
    t = intersect(t1, t3)
    M = lambda v: np.array([[v[0, 0], v[0, 1]], [v[0, 1], v[0, 2]]])  # noqa: E731
    assert np.linalg.eigvalsh(M(t) - M(t1)).min() > -1e-12
    assert np.linalg.eigvalsh(M(t) - M(t3)).min() > -1e-12
    assert sizes(t)[0][0] == pytest.approx(1.0)  # 1 × 1: the crossing's square
    assert np.allclose(intersect(t3, t1), t)


def test_gradient_keeps_its_value_across_the_open_boundary():
    """A slope that runs through the bbox edge: ∇D is differenced one-sided there, not flattened."""
    from meshviz.core.geo.grid import ProjectedGrid
    from meshviz.core.geo.projection import Projector, resolve_crs
    from meshviz.core.inputs.bathymetry import Bathymetry

    lon = np.linspace(-10.0, -8.0, 25)
    lat = np.linspace(55.0, 56.0, 13)
    LON, _ = np.meshgrid(lon, lat)
    elev = -1000.0 - 500.0 * (LON + 10.0)  # deepens eastwards by 500 m per degree everywhere
    b = Bathymetry(lon, lat, elev, "synthetic", "z")
    g = ProjectedGrid.from_bathymetry(b, Projector(resolve_crs(None, b.bbox)))
    from meshviz.core.geo.projection import radii_of_curvature

    phi = np.clip(g.lonlat[1], 55.0, 56.0)  # nodes beyond the data take the edge's value
    _, n = radii_of_curvature(phi)
    expected = 500.0 / (np.radians(1.0) * n * np.cos(np.radians(phi)))  # per true metre
    # every node, the columns at and beyond the bbox edges included (bilinear in φ: 1e-4)
    assert np.allclose(g.grad[..., 0], expected, rtol=1e-3)
    assert np.allclose(g.grad[..., 1], 0.0, atol=1e-9)


def test_density_integral_of_a_uniform_metric():
    from meshviz.core.inputs.bathymetry import Bathymetry
    from meshviz.core.params import Params
    from meshviz.core.pipeline import prepare

    lon, lat = np.linspace(-9, -4, 41), np.linspace(54, 57, 31)
    flat = Bathymetry(lon, lat, np.full((31, 41), -500.0), "flat", "z")
    p = dataclasses.replace(COARSE.metric, h_max=1e5)
    prep = prepare(flat, Params(metric=p))
    mf = prep.metric(p)
    h = p.h_star * np.sqrt(500 / p.D_star)  # 26.8 km, isotropic
    assert np.allclose(mf.on_grid.h_par, h) and np.allclose(mf.on_grid.h_perp, h)
    area = prep.sea.area  # true m², geodesic
    # (4/√3) A / h², over the grid's own cells (which reach a half cell past the sea)
    assert mf.density(prep.sea_mask) == pytest.approx(4 / np.sqrt(3) * area / h**2, rel=0.05)


def test_sample_field_is_bilinear_and_clamped():
    from meshviz.core.geo.grid import ProjectedGrid
    from meshviz.core.geo.projection import Projector, resolve_crs
    from meshviz.core.inputs.bathymetry import Bathymetry

    lon, lat = np.linspace(-9, -8, 11), np.linspace(55, 56, 11)
    b = Bathymetry(lon, lat, np.full((11, 11), -100.0), "flat", "z")
    g = ProjectedGrid.from_bathymetry(b, Projector(resolve_crs(None, b.bbox)))
    X, Y = np.meshgrid(g.x, g.y)
    field = np.stack([2.0 * X + 3.0 * Y, X * 0 + 7.0], axis=-1)  # linear: bilinear is exact
    pts = np.array([[g.x[0] + 0.3 * g.dx, g.y[2] + 0.6 * g.dy], [g.x[0] - 1e6, g.y[0]]])
    v = g.sample_field(field, pts)
    assert v[0] == pytest.approx([2 * pts[0, 0] + 3 * pts[0, 1], 7.0])
    assert v[1, 0] == pytest.approx(2 * g.x[0] + 3 * g.y[0])  # outside: the nearest edge node


def test_the_sizes_alone_are_the_sizes_of_the_full_sample(coarse_prepared):
    """The maps and the density read ``sizes_on_grid`` (no tensor); it must hold the very
    values ``on_grid`` holds, and the density integral be the one of the full sample."""
    from meshviz.core.params import COARSE

    mf = coarse_prepared.metric(COARSE.metric).with_params(COARSE.metric)  # a fresh cache
    sizes = mf.sizes_on_grid
    assert "on_grid" not in mf.__dict__  # the tensor was not computed for them
    full = mf.on_grid
    for name in ("depth", "lengthscale", "h_par", "h_perp", "anisotropy"):
        np.testing.assert_array_equal(getattr(sizes, name), getattr(full, name))
    cell = mf.grid.dx * mf.grid.dy / mf.grid.scale**2
    by_hand = (4.0 / np.sqrt(3.0)) * cell / (full.h_par * full.h_perp)
    np.testing.assert_array_equal(mf.density_on_grid(), by_hand)
