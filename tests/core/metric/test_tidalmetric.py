"""The tidal metric of section 5 (meshviz.core.metric.tides.tidalmetric) by hand: the shelf
weight is the cubic smoothstep over ``blend_width`` below ``tidal_depth`` (values and slopes at
chosen depths), and r = clip(tidal_fraction · major/minor, 1, cap) with the isotropy threshold,
the speed safeguard and the fade applied in log r."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.metric.tides.tidalmetric import shelf_weight, tidal_anisotropy
from meshviz.core.params import TideParams

P = TideParams(path="x", tidal_depth=200.0, blend_width=50.0, tidal_fraction=0.25,
               isotropy_threshold=1.1, min_speed=0.01)


def test_the_shelf_weight_is_a_smoothstep_over_the_blend():
    depth = np.array([0.0, 150.0, 155.0, 175.0, 195.0, 200.0, 250.0])
    t = np.clip((200.0 - depth) / 50.0, 0.0, 1.0)  # 1 on the shelf, 0 at the break
    np.testing.assert_allclose(shelf_weight(depth, P), 3 * t**2 - 2 * t**3)
    assert shelf_weight(np.array([175.0]), P)[0] == 0.5
    assert shelf_weight(np.array([195.0]), P)[0] == pytest.approx(0.028)  # t = 0.1: flat at the end
    # a sharp cut without a blend
    sharp = TideParams(path="x", blend_width=0.0)
    np.testing.assert_array_equal(shelf_weight(np.array([199.9, 200.0, 300.0]), sharp), [1.0, 0.0, 0.0])


def test_r_is_the_fraction_of_the_axis_ratio_within_its_limits():
    #            ratio  major  valid  depth   →  r
    cases = [(40.0, 1.0, True, 50.0, 10.0),      # 0.25 × 40 = 10
             (100.0, 1.0, True, 50.0, 12.0),     # capped at max_anisotropy
             (8.0, 1.0, True, 50.0, 2.0),
             (4.2, 1.0, True, 50.0, 1.05),       # below the isotropy threshold 1.1: r = 1
             (40.0, 0.005, True, 50.0, 1.0),     # slower than min_speed: no direction
             (40.0, 1.0, False, 50.0, 1.0),      # no tide there
             (np.inf, 1.0, True, 50.0, 12.0),    # a rectilinear current: the cap
             (40.0, 1.0, True, 175.0, 10.0**0.5),  # half-way through the fade, in log r
             (40.0, 1.0, True, 300.0, 1.0),      # beyond the shelf
             (4.4, 1.0, True, 50.0, 1.1),        # r exactly at the threshold: not below it
             (40.0, 0.01, True, 50.0, 10.0)]     # exactly min_speed: not slower than it
    ratio, major, valid, depth, want = (np.array(c) for c in zip(*cases))
    want = np.where(want == 1.05, 1.0, want)
    field = SimpleNamespace(ratio=ratio, major=major, valid=valid.astype(bool))
    np.testing.assert_allclose(tidal_anisotropy(field, depth, P, 12.0), want, rtol=1e-12)
