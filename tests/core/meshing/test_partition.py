"""Recursive coordinate bisection (meshviz.core.meshing.partition): weights split in the ratio of
the tile counts, across the longer side, every point in exactly one box; checked on hand-made
point sets and against the weights summed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.meshing.partition import Cut, bisect, split_elements


def _owner(xy, boxes):
    """Index of the box each point lies in (half-open [x0, x1) × [y0, y1)); -1 if none."""
    out = np.full(len(xy), -1)
    for i, (x0, x1, y0, y1) in enumerate(boxes):
        inside = (xy[:, 0] >= x0) & (xy[:, 0] < x1) & (xy[:, 1] >= y0) & (xy[:, 1] < y1)
        assert not (inside & (out >= 0)).any()  # boxes do not overlap
        out[inside] = i
    return out


@pytest.mark.parametrize("k", [2, 3, 5, 7, 8])
def test_equal_weights_in_any_number_of_boxes(k):
    rng = np.random.default_rng(k)
    xy = rng.uniform([0, 0], [3, 2], (4000, 2))
    w = rng.uniform(0.5, 1.5, len(xy))
    boxes, cuts, weights = bisect(xy, w, k, (0.0, 3.0, 0.0, 2.0), tol=0.0)
    assert len(boxes) == k and len(cuts) == k - 1
    owner = _owner(xy, boxes)
    assert (owner >= 0).all()
    # each box's weight as reported and summed by hand: a k-th of the total, to one point's
    # weight (≤ 1.5) per level of the recursion
    by_hand = np.bincount(owner, weights=w, minlength=k)
    np.testing.assert_allclose(weights, by_hand)
    assert np.abs(by_hand - w.sum() / k).max() <= 1.5 * np.ceil(np.log2(k)) + 1e-9


def test_a_box_is_cut_across_its_longer_side():
    xy = np.array([[x, y] for x in np.arange(8) + 0.5 for y in (0.25, 0.75)])
    boxes, (cut,), _ = bisect(xy, np.ones(len(xy)), 2, (0.0, 8.0, 0.0, 1.0), tol=0.0)
    assert cut.axis == 0 and cut.at == pytest.approx(4.0) and (cut.lo, cut.hi) == (0.0, 1.0)
    np.testing.assert_array_equal(cut.segment(), [[4.0, 0.0], [4.0, 1.0]])
    _, (cut,), _ = bisect(xy[:, ::-1].copy(), np.ones(len(xy)), 2, (0.0, 1.0, 0.0, 8.0), tol=0.0)
    assert cut.axis == 1 and cut.at == pytest.approx(4.0)
    assert Cut(1, 2.0, -1.0, 3.0).segment().tolist() == [[-1.0, 2.0], [3.0, 2.0]]


def test_points_on_a_cut_are_kept_once():
    """All points on one meridian of a wide box: no cut between distinct coordinates exists,
    the cut falls on the box's middle, on the points; none may be lost."""
    rng = np.random.default_rng(0)
    xy = np.column_stack([np.full(50, 0.5), rng.uniform(0, 0.2, 50)])
    w = rng.uniform(1, 2, 50)
    boxes, _, weights = bisect(xy, w, 2, (0.0, 1.0, 0.0, 0.2))
    assert weights.sum() == pytest.approx(w.sum())
    assert (_owner(xy, boxes) >= 0).all()


def test_odd_counts_split_in_proportion():
    """3 boxes of 30 equal points in a row: the first cut leaves 10 | 20 (1 : 2), not 15 | 15."""
    xy = np.column_stack([np.arange(30) + 0.5, np.full(30, 0.5)])
    boxes, cuts, weights = bisect(xy, np.ones(30), 3, (0.0, 30.0, 0.0, 1.0), tol=0.0)
    assert cuts[0].at == pytest.approx(10.0)
    assert weights.tolist() == [10.0, 10.0, 10.0]


def test_split_elements_gives_equal_counts():
    rng = np.random.default_rng(2)
    pts = rng.uniform(0, 100, (300, 2))
    tri = rng.integers(0, 300, (600, 3))
    labels = split_elements(pts, tri, np.arange(600), 4)
    assert np.bincount(labels).tolist() == [150, 150, 150, 150]
    assert split_elements(pts, tri, np.arange(5), 4).tolist() == [0] * 5  # too few to split
