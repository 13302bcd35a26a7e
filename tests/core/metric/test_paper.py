"""The paper's metric (meshviz.core.metric.paper), eqs 2–7 with the depth floor and the cap,
evaluated at hand-chosen depths and slopes; the projection of a tensor checked against the
definition (lengths of true vectors are kept when both are mapped by J); the composite
quadrature of a segment's metric length against the closed form in a linear metric."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.metric.paper import evaluate, project, segment_lengths, unproject
from meshviz.core.params import COARSE

P = COARSE.metric  # D* 25 m, h* 6 km, s 0.3, h_min 6 km, h_max 38 km, floor 25 m, cap 10


def test_eqs_3_to_7_by_hand():
    depth = np.array([100.0, 2500.0, 1000.0, 10.0, 1000.0])
    grad = np.array([[0.0, 0.0], [0.0, 0.0], [0.01, 0.0], [0.001, 0.0], [0.0, 0.2]])
    jac = np.tile(np.eye(2), (5, 1, 1))
    s = evaluate(depth, grad, jac, P)
    # eq. 3: h* √(D/D*), clipped to [h_min, h_max]: 12 km, 60 → 38 km, 37.9 km, 3.8 → 6 km
    np.testing.assert_allclose(s.h_par, [12_000.0, 38_000.0, 6_000.0 * np.sqrt(40.0), 6_000.0, 6_000.0 * np.sqrt(40.0)])
    # eqs 5, 7: h⊥ = min(h∥, s D/|∇D|): flat → h∥; 0.3 × 1000/0.01 = 30 km; at 10 m the floor
    # (25 m): 0.3 × 25/0.001 = 7.5 km ≥ h∥ → h∥; steep: 0.3 × 1000 / 0.2 = 1.5 km, capped at h∥/10
    np.testing.assert_allclose(s.h_perp, [12_000.0, 38_000.0, 30_000.0, 6_000.0, s.h_par[4] / 10])
    assert s.lengthscale[2] == pytest.approx(1000 / 0.01) and s.lengthscale[3] == pytest.approx(25 / 0.001)
    # eq. 2: the long axis along the isobaths, normal to ∇D (east here: the axis is north)
    np.testing.assert_allclose(np.abs(s.direction[2]), [0.0, 1.0], atol=1e-12)
    w, v = np.linalg.eigh([[s.tensor[2, 0], s.tensor[2, 1]], [s.tensor[2, 1], s.tensor[2, 2]]])
    np.testing.assert_allclose(1 / np.sqrt(w), [s.h_par[2], s.h_perp[2]], rtol=1e-12)


def test_project_keeps_the_lengths_of_mapped_vectors():
    rng = np.random.default_rng(5)
    jac = rng.normal(size=(100, 2, 2)) + 2 * np.eye(2)
    m = rng.uniform(1, 2, (100, 3))
    m[:, 1] = 0.3
    v = rng.normal(size=(100, 2))
    p = project(m, jac)
    jv = np.einsum("nij,nj->ni", jac, v)
    lhs = np.einsum("ni,ni->n", jv, np.stack([p[:, 0] * jv[:, 0] + p[:, 1] * jv[:, 1],
                                               p[:, 1] * jv[:, 0] + p[:, 2] * jv[:, 1]], -1))
    rhs = m[:, 0] * v[:, 0] ** 2 + 2 * m[:, 1] * v[:, 0] * v[:, 1] + m[:, 2] * v[:, 1] ** 2
    np.testing.assert_allclose(lhs, rhs, rtol=1e-10)
    np.testing.assert_allclose(unproject(p, jac), m, rtol=1e-10)


class Linear:
    """An isotropic metric whose size grows linearly east: h(x) = h0 (1 + x / L)."""

    def __init__(self, h0=1000.0, L=20_000.0, cell=500.0):
        self.h0, self.L = h0, L
        self.grid = SimpleNamespace(dx=cell, dy=cell)

    def tensor_at(self, xy):
        h = self.h0 * (1 + xy[:, 0] / self.L)
        t = np.zeros((len(xy), 3))
        t[:, 0] = t[:, 2] = 1 / h**2
        return t


def test_a_segments_metric_length_against_the_closed_form():
    """∫ dx / h(x) = (L / h0) ln(1 + x / L) along the x axis; any direction scales it by |cos|."""
    m = Linear()
    a = np.array([[0.0, 0.0], [0.0, 0.0], [5_000.0, 3_000.0]])
    b = np.array([[30_000.0, 0.0], [200.0, 0.0], [5_000.0, 9_000.0]])
    got = segment_lengths(a, b, m)
    want0 = (m.L / m.h0) * np.log(1 + 30_000.0 / m.L)
    want1 = (m.L / m.h0) * np.log(1 + 200.0 / m.L)
    want2 = 6_000.0 / (m.h0 * (1 + 5_000.0 / m.L))  # northwards: h is constant
    np.testing.assert_allclose(got, [want0, want1, want2], rtol=1e-7)
