"""Gauges of section 3: β = 1 for a triangle equilateral in the metric, γ = 1 for unit edges."""

from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.gauges.quality import edge_gauge, shape_gauge
from meshviz.core.meshing.boundary import metric_length


class ConstantMetric:
    """Duck-typed metric with one tensor everywhere."""

    grid = SimpleNamespace(dx=1e9, dy=1e9)  # no cells: one quadrature piece per edge

    def __init__(self, m11, m12, m22):
        self.t = np.array([m11, m12, m22])

    def tensor_at(self, xy):
        return np.tile(self.t, (len(xy), 1))


class LinearMetric:
    """Isotropic metric 1/h(x)² with h = h0 (1 + x / L): edge length has a closed form."""

    grid = SimpleNamespace(dx=2000.0, dy=2000.0)  # pieces of ≤ 2 km

    def __init__(self, h0, L):
        self.h0, self.L = h0, L

    def tensor_at(self, xy):
        h = self.h0 * (1 + xy[:, 0] / self.L)
        t = np.zeros((len(xy), 3))
        t[:, 0] = t[:, 2] = 1 / h**2
        return t


def test_beta_is_one_for_a_triangle_equilateral_in_an_anisotropic_metric():
    # metric with h_par = 10 km along 30°, h_perp = 1 km: map a unit equilateral triangle back
    th = np.radians(30)
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    M = R @ np.diag([1 / 10_000.0**2, 1 / 1_000.0**2]) @ R.T
    metric = ConstantMetric(M[0, 0], M[0, 1], M[1, 1])
    tri = np.array([[0, 0], [1, 0], [0.5, np.sqrt(3) / 2]])
    phys = tri @ (R @ np.diag([10_000.0, 1_000.0])).T  # x = R diag(h) x'
    b = np.array([metric_length(phys[[i, (i + 1) % 3]], metric)[0] for i in range(3)])
    assert b == pytest.approx([1, 1, 1], rel=1e-12)
    assert shape_gauge(b[None])[0] == pytest.approx(1.0, abs=1e-12)
    assert edge_gauge(b) == pytest.approx([1, 1, 1])
    # the same triangle, not rotated into the metric, is poor
    b2 = np.array([metric_length(tri[[i, (i + 1) % 3]] * 10_000.0, metric)[0] for i in range(3)])
    assert shape_gauge(b2[None])[0] < 0.5


def test_shape_gauge_hand_values():
    assert shape_gauge(np.array([[1.0, 1.0, 2.0]]))[0] == 0.0  # degenerate
    # right isosceles 1, 1, √2: β = √(3 b Π(b − 2 b_i)) / (b max b_i)
    # by hand: b = 2 + √2, Π(b − 2b_i) = √2 · √2 · (2 − √2) = 1.1716, so
    # β = √(3 · 3.4142 · 1.1716) / (3.4142 · √2) = 3.4641 / 4.8284 = 0.7174
    b = np.array([1.0, 1.0, np.sqrt(2)])
    assert shape_gauge(b[None])[0] == pytest.approx(0.71744, abs=1e-5)
    assert shape_gauge(np.array([[2.0, 2.0, 2.0]]))[0] == pytest.approx(1.0)  # equilateral
    assert shape_gauge(np.array([[1.0, 1.0, 3.0]]))[0] == 0.0  # triangle inequality broken


def test_edge_gauge_hand_values():
    assert edge_gauge(np.array([1.0, 0.5, 1.5, 3.0])) == pytest.approx([1.0, 0.5, 0.5, -1.0])


def test_quadrature_integrates_eq9_along_the_edge():
    h0, L = 1000.0, 5000.0
    metric = LinearMetric(h0, L)
    a, b = 0.0, 10_000.0
    exact = L / h0 * np.log((1 + b / L) / (1 + a / L))  # ∫ dx / (h0 (1 + x/L))
    got = metric_length(np.array([[a, 0.0], [b, 0.0]]), metric)[0]
    midpoint = (b - a) / (h0 * (1 + 0.5 * (a + b) / L))
    assert got == pytest.approx(exact, rel=1e-6)  # composite rule: 5 pieces of 2 km
    assert abs(got - exact) < abs(midpoint - exact) / 1000  # far better than one midpoint sample


def test_summary_figures_by_hand():
    """Mean, min, percentiles and the count below 0.5 of 0, 0.01, …, 1 (101 values, so the
    percentiles fall on values), and the histogram's unit area."""
    from meshviz.core.gauges.quality import HIST_BINS, summary

    v = np.arange(101) / 100.0
    s = summary(v)
    assert (s["mean"], s["min"], s["p1"], s["p5"], s["p50"]) == pytest.approx((0.5, 0.0, 0.01, 0.05, 0.5))
    assert s["below_0.5"] == 50
    assert sum(s["histogram"]) * (HIST_BINS[1] - HIST_BINS[0]) == pytest.approx(1.0, abs=1e-4)


def test_unit_band_is_one_over_root_two_to_root_two():
    """The share of edges with metric length in [1/√2, √2] (0.7071…, 1.4142…), by hand."""
    from meshviz.core.gauges.quality import QualityReport

    lengths = np.array([0.5, 0.70, 0.7072, 1.0, 1.41, 1.4143, 2.0])
    rep = QualityReport(np.ones(1), edge_gauge(lengths), lengths, np.zeros((7, 2), np.int64),
                        np.zeros((1, 3), np.int64))
    s = rep.summary()
    assert s["edges_in_unit_band"] == pytest.approx(3 / 7)
    # the band is closed: edges exactly at its ends are in it
    ends = np.array([1 / np.sqrt(2), np.sqrt(2)])
    rep = QualityReport(np.ones(1), edge_gauge(ends), ends, np.zeros((2, 2), np.int64), np.zeros((1, 3), np.int64))
    assert rep.summary()["edges_in_unit_band"] == 1.0
    assert s["edge_length"] == pytest.approx({"mean": lengths.mean(), "p50": 1.0, "max": 2.0})
