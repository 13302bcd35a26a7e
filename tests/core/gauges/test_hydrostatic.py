"""Hydrostatic consistency on the mesh (eq. 4) and rx0, on hand cases."""

import numpy as np
import pytest

from meshviz.core.gauges import hydrostatic

TRI = np.array([[0, 1, 2]])
PTS = np.array([[0.0, 0.0], [1000.0, 0.0], [0.0, 1000.0]])


def test_hc_is_gradient_times_extent_over_mean_depth():
    depth = np.array([100.0, 200.0, 300.0])
    # by hand: ∇D_h = (0.1, 0.2) per metre, |∇D_h| = 0.2236; the extent along it is the spread
    # of the vertices' projections on (0.447, 0.894): 0, 447.2, 894.4 m; D̄ = 200 m
    g = np.array([0.1, 0.2])
    n = g / np.linalg.norm(g)
    extent = np.ptp(PTS @ n)
    assert extent == pytest.approx(894.427, abs=1e-3)
    expected = np.linalg.norm(g) * extent / depth.mean()
    assert expected == pytest.approx(1.0, rel=1e-12)
    assert hydrostatic.element_hc(TRI, depth)[0] == pytest.approx(1.0, rel=1e-12)
    assert hydrostatic.element_hc(TRI, np.full(3, 50.0))[0] == 0.0  # flat: consistent


def test_rx0_is_the_worst_edge():
    depth = np.array([100.0, 200.0, 300.0])
    # edges: |100−200|/300 = 1/3, |200−300|/500 = 0.2, |100−300|/400 = 0.5
    assert hydrostatic.element_rx0(TRI, depth)[0] == pytest.approx(0.5)


def test_rx0_does_not_depend_on_the_vertex_order():
    """The same triangle in its six vertex orders (either orientation), and a random mesh
    against the largest |D_i − D_j| / (D_i + D_j) over every pair of its vertices."""
    from itertools import permutations

    depth = np.array([100.0, 200.0, 300.0])
    for order in permutations(range(3)):
        assert hydrostatic.element_rx0(np.array([order]), depth)[0] == pytest.approx(0.5)
    rng = np.random.default_rng(7)
    tri = np.array([rng.permutation(9)[:3] for _ in range(40)])
    d = rng.uniform(10.0, 500.0, 9)
    pairs = [max(abs(d[a] - d[b]) / (d[a] + d[b]) for a in t for b in t) for t in tri]
    np.testing.assert_allclose(hydrostatic.element_rx0(tri, d), pairs, rtol=1e-12)


def test_an_element_exactly_at_s_is_within_it():
    """HC ≤ s is the criterion (eq. 5 meets eq. 4 with equality): depths 90, 90, 120 m give
    HC = 30 / 100 = 0.3 = s exactly, and 0.6 = 2s for 80, 80, 140."""
    tri = np.array([[0, 1, 2], [3, 4, 5]])
    depth = np.array([90.0, 90.0, 120.0, 80.0, 80.0, 140.0])
    assert hydrostatic.element_hc(tri, depth).tolist() == [0.3, 0.6]
    s = hydrostatic.summary(tri, depth, s=0.3, depth_min=10.0)
    assert s["share_le_s"] == 0.5 and s["share_le_2s"] == 1.0
    # bands are [lo, hi): a mean depth of exactly 100 m is in 100–200, not 50–100
    band = {tuple(b["depth_m"]): b for b in s["bands"]}
    assert band[(100.0, 200.0)]["elements"] == 2 and band[(50.0, 100.0)]["elements"] == 0


def test_summary_floors_the_coast_and_bands_by_depth():
    tri = np.array([[0, 1, 2], [3, 4, 5]])
    depth = np.array([0.0, 10.0, 30.0, 1000.0, 1010.0, 1020.0])
    s = hydrostatic.summary(tri, depth, s=0.3, depth_min=25.0)
    # coast element: floored depths 25, 25, 30 → HC = 5 / 26.667 = 0.1875 (unfloored: 30 / 13.3)
    # deep element: 20 / 1010 = 0.0198
    assert s["hc_max"] == pytest.approx(0.1875)
    assert s["share_le_s"] == 1.0 and s["floored_share"] == 0.5
    band = {tuple(b["depth_m"]): b for b in s["bands"]}
    # banded by the true mean depth (13.3 m), not the floored one
    assert band[(0.0, 25.0)]["elements"] == 1 and band[(1000.0, 2500.0)]["elements"] == 1
    steep = hydrostatic.summary(tri, np.array([100.0, 200.0, 300.0, 1000, 1000, 1000]), 0.3, 25.0)
    # HC = 1.0 and 0: one element of two within s, and within 2s (1.0 > 0.6)
    assert steep["share_le_s"] == 0.5 and steep["share_le_2s"] == 0.5
    assert steep["hc_max"] == pytest.approx(1.0) and steep["rx0_max"] == pytest.approx(0.5)


def test_shares_within_s_and_2s_by_hand():
    """Three elements with HC 0.2, 0.45 and 0.9 (s = 0.3): one within s, two within 2s."""
    tri = np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]])
    # HC = (max − min) / mean: 100, 100, 120 -> 20/106.67 = 0.1875; 100, 100, 160 -> 0.4737;
    # 100, 100, 250 -> 1.0
    depth = np.array([100, 100, 120, 100, 100, 160, 100, 100, 250], float)
    hc = hydrostatic.element_hc(tri, depth)
    assert hc == pytest.approx([20 / (320 / 3), 60 / 120, 150 / 150])
    s = hydrostatic.summary(tri, depth, s=0.3, depth_min=25.0)
    assert s["share_le_s"] == pytest.approx(1 / 3) and s["share_le_2s"] == pytest.approx(2 / 3)
    assert s["hc_p99"] == pytest.approx(np.percentile(hc, 99))


def test_rx0_p99_over_elements_by_hand():
    """100 separate elements with depths 100, 100, 100 + 2k m (k = 0 … 99): rx0 by hand is
    2k / (200 + 2k) (their worst edge), HC is 2k / (100 + 2k/3); the report's p99 is rx0's."""
    k = np.arange(100.0)
    depth = np.column_stack([np.full(100, 100.0), np.full(100, 100.0), 100.0 + 2 * k]).ravel()
    tri = np.arange(300).reshape(100, 3)
    rx0 = 2 * k / (200 + 2 * k)
    s = hydrostatic.summary(tri, depth, s=0.3, depth_min=25.0)
    assert s["rx0_p99"] == pytest.approx(np.percentile(rx0, 99))
    assert s["rx0_max"] == pytest.approx(rx0.max())
    band = {tuple(b["depth_m"]): b for b in s["bands"]}[(100.0, 200.0)]  # mean depths 100–166 m
    assert band["elements"] == 100 and band["rx0_p99"] == pytest.approx(np.percentile(rx0, 99))
