"""The metric floored for a time step (meshviz.core.metric.timestep, ``--min-dt``): the floor
by hand, the floored sizes by an eigen-decomposition written here, the parameter's checks."""

import numpy as np
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.metric.timestep import MARGIN, G, TimestepMetric, bound, size_floor, with_time_step
from meshviz.core.params import COARSE, MesherParams
from meshviz.core.pipeline import prepare


def test_floor_and_bound_by_hand():
    # 60 s at D = 40 m: 60 · √(9.81 · 40) = 1188.6 m; at Courant 0.5 twice that
    assert size_floor(np.array([40.0]), 60.0)[0] == pytest.approx(60 * np.sqrt(9.81 * 40), rel=1e-12)
    assert size_floor(np.array([40.0]), 60.0, 0.5)[0] == pytest.approx(2 * 1188.6, rel=1e-4)
    assert size_floor(np.array([-3.0]), 60.0)[0] == 0.0
    # a 1 km edge over 1000 m of water allows 1000 / √(9810) = 10.10 s, 20.2 s at Courant 2
    b = bound(np.array([1000.0, 1000.0, 5.0]), np.array([1000.0, 1000.0, 0.0]), np.array([1.0, 2.0, 1.0]))
    np.testing.assert_allclose(b[:2], [1000 / np.sqrt(9810), 2000 / np.sqrt(9810)], rtol=1e-12)
    assert b[2] == np.inf
    assert G == 9.81


@pytest.fixture(scope="module")
def metric(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, COARSE).metric(COARSE.metric)


def _true_sizes(tensor, jac):
    """(h_long, h_short, long-axis direction) of projected tensors in true metres, by numpy's
    eigen-decomposition of Jᵀ M J (independent of meshviz.core.metric.tensors)."""
    out = []
    for t, j in zip(tensor, jac):
        m = np.array([[t[0], t[1]], [t[1], t[2]]])
        w, v = np.linalg.eigh(j.T @ m @ j)
        out.append((1 / np.sqrt(w[0]), 1 / np.sqrt(w[1]), v[:, 0]))
    return out


def test_floored_sizes_against_an_eigen_decomposition(metric):
    """Both sizes are max(asked, √2 · S·√(g D̂)/C) with D̂ the deepest of the 3 × 3 grid nodes
    around (found here by a loop over the nodes), the long axis keeps its direction, and where
    nothing is raised the tensor is the paper's, bit for bit."""
    g = metric.grid
    fm = TimestepMetric(metric, 60.0, 1.0)
    rng = np.random.default_rng(3)
    xy = np.column_stack([rng.uniform(g.x[2], g.x[-3], 400), rng.uniform(g.y[2], g.y[-3], 400)])
    base, floored = metric.at(xy), fm.at(xy)
    # D̂ at the nodes by hand, sampled bilinearly as the floor is
    ny, nx = g.depth.shape
    deep = np.array([[g.depth[max(j - 1, 0):j + 2, max(i - 1, 0):i + 2].max() for i in range(nx)]
                     for j in range(ny)])
    d_hat = g.sample_field(deep[..., None], xy)[:, 0]
    floor = MARGIN * 60.0 * np.sqrt(9.81 * np.maximum(d_hat, 0.0))
    jac = g.sample(xy)[2]
    raised = (base.h_perp < floor) | (base.h_par < floor)
    assert 20 < raised.sum() < len(xy) - 20  # both cases are tested
    for k, (hl, hs, v) in enumerate(_true_sizes(floored.tensor, jac)):
        assert hl == pytest.approx(max(base.h_par[k], floor[k]), rel=1e-9)
        assert hs == pytest.approx(max(base.h_perp[k], floor[k]), rel=1e-9)
        if raised[k] and hl > hs * 1.001:
            _, _, v0 = _true_sizes(base.tensor[k:k + 1], jac[k:k + 1])[0]
            assert abs(v @ v0) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_array_equal(floored.tensor[~raised], base.tensor[~raised])
    np.testing.assert_allclose(fm.tensor_at(xy), floored.tensor)
    # fewer elements predicted, never more
    assert fm.density() < metric.density()


def test_with_time_step_and_the_parameters(metric):
    assert with_time_step(metric, MesherParams()) is metric
    fm = with_time_step(metric, MesherParams(min_dt=30.0, courant=0.8))
    assert (fm.min_dt, fm.courant) == (30.0, 0.8)
    for bad in ({"min_dt": 0.0}, {"min_dt": -5.0}, {"min_dt": float("inf")}, {"courant": 0.0},
                {"courant": -1.0}, {"min_dt": True}):
        with pytest.raises(ParameterError):
            MesherParams(**bad)


def test_parameter_file_times(tmp_path):
    from meshviz.core.inputs.paramfile import load_params

    for text, want in (("min_dt = 90", 90.0), ('min_dt = "2 min"', 120.0), ('min_dt = "45 s"', 45.0),
                       ('min_dt = "0.5 h"', 1800.0)):
        p = tmp_path / "p.toml"
        p.write_text(f"[mesher]\n{text}\ncourant = 0.7\n")
        mesher = load_params(p)[1].mesher
        assert (mesher.min_dt, mesher.courant) == (want, 0.7)
    p.write_text('[mesher]\nmin_dt = "2 km"\n')
    with pytest.raises(ParameterError, match="min_dt must be a time"):
        load_params(p)
    p.write_text("[mesher]\nmin_dt = -1\n")
    with pytest.raises(ParameterError, match="min_dt must be a positive number, got -1 s"):
        load_params(p)
