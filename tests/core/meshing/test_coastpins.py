"""Which coast edges MMG2D must keep (meshviz.core.meshing.coastpins), on a hand-made boundary:
a bay whose mouth is a 1 km neck between coast edges 2 km long. The edges of the neck's two
shores are pinned, the rest of the coast is not; open edges are always required; edges near a
collapsed chord are pinned after the fact."""

from __future__ import annotations

import numpy as np

from meshviz.core.mesh import COAST, OPEN
from meshviz.core.meshing.coastpins import CoastPins


def _bay():
    """A 20 km square sea with a 10 × 6 km bay north of it, joined by a 1 km wide, 4 km long
    channel; coast edges of 2 km (the channel's sides in 2 km steps), the south side open."""
    ring = [(0, 0), (10, 0), (20, 0), (20, 10), (20, 20), (10.5, 20)]
    ring += [(10.5, 22), (10.5, 24)]                    # the channel's east side
    ring += [(15.5, 24), (15.5, 30), (4.5, 30), (4.5, 24), (9.5, 24)]  # the bay
    ring += [(9.5, 22), (9.5, 20)]                      # the channel's west side
    ring += [(0, 20), (0, 10)]
    pts = 1000.0 * np.array(ring, float)
    n = len(pts)
    edges = np.column_stack([np.arange(n), (np.arange(n) + 1) % n])
    tags = np.full(n, COAST, np.int8)
    tags[:2] = OPEN
    return pts, edges, tags


def test_the_shores_of_a_neck_are_pinned():
    pts, edges, tags = _bay()
    pins = CoastPins()
    n = pins.pin_necks(pts, edges, tags)
    req = pins.required(pts, edges, tags)
    mid = 0.5 * (pts[edges[:, 0]] + pts[edges[:, 1]])
    channel = (mid[:, 1] > 20_000) & (mid[:, 1] < 24_000) & (np.abs(mid[:, 0] - 10_000) < 1_000)
    assert channel.sum() == 4 and req[channel].all()  # 1 km apart, edges 2 km long: pinned
    assert n == len(pins) and n >= 4
    far = (mid[:, 0] >= 19_000) | (mid[:, 0] <= 1_000)  # the square's east and west coasts
    assert not req[far & (tags == COAST)].any()
    assert req[tags == OPEN].all()  # open edges are always kept


def test_edges_near_a_collapsed_chord_are_pinned_afterwards():
    pts, edges, tags = _bay()
    pins = CoastPins()
    assert not pins.required(pts, edges, tags)[tags == COAST].any()
    chord = np.array([[[20_000.0, 10_000.0], [20_000.0, 14_000.0]]])  # 4 km on the east coast
    pins.pin_near(pts, edges, tags, chord, factor=1.0)
    req = pins.required(pts, edges, tags)
    mid = 0.5 * (pts[edges[:, 0]] + pts[edges[:, 1]])
    near = np.hypot(mid[:, 0] - 20_000.0, mid[:, 1] - 12_000.0) < 7_000.0
    assert req[near & (tags == COAST)].all() and not req[(mid[:, 0] < 5_000) & (tags == COAST)].any()
    # remembered by coordinates: the same edges, renumbered, are still pinned
    perm = np.random.default_rng(0).permutation(len(pts))
    inv = np.argsort(perm)
    assert (pins.required(pts[perm], inv[edges], tags) == req).all()
