"""The named regions (meshviz.core.geo.regions): data the command line lists without numpy,
each a valid lon/lat box on the continental slope's depth band, inside the paper's domain."""

from __future__ import annotations

import subprocess
import sys

import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.geo.regions import REGIONS, Region


def test_the_regions_lie_in_the_papers_domain_on_the_slope():
    names = [r.name for r in REGIONS]
    assert len(set(names)) == len(names)
    for r in REGIONS:
        w, e, s, n = r.bbox
        assert -20.0 <= w < e <= 13.0 and 43.0 <= s < n <= 63.0, r.name
        assert r.depth == (200.0, 2500.0)


@pytest.mark.parametrize("bbox, depth, needle", [
    ((-8, -10, 55, 56), (200, 2500), "W < E, .*got W -8° E -10° S 55° N 56°"),
    ((-10, -8, 56, 55), (200, 2500), "S < N, .*got W -10° E -8° S 56° N 55°"),
    ((-10, -8, 55, 95), (200, 2500), "latitudes within ±90°, .*got W -10° E -8° S 55° N 95°"),
    ((-10, -8, 55, 56), (300, 200), "0 ≤ shallowest < deepest, in m, got 300 to 200 m"),
    ((-10, -8, 55, 56), (-1, 200), "0 ≤ shallowest < deepest, in m, got -1 to 200 m")])
def test_bad_regions_are_refused_by_name(bbox, depth, needle):
    with pytest.raises(ParameterError, match=f"^region x: .*{needle}"):
        Region("x", bbox, depth)


def test_the_module_loads_no_numpy():
    code = "import sys, meshviz.core.geo.regions; print('numpy' in sys.modules)"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "False"
