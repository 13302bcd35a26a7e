"""What a run will cost (meshviz.core.meshing.estimate), recomputed by hand from its documented
model: a cheap first pass and full passes split in two above SPLIT_ABOVE for one sea, full
passes of each tile spread over the cores for tiles; memory per element; the question's text."""

from __future__ import annotations

import pytest

from meshviz.core.meshing.estimate import MESHER_BYTES, WINDOW_BYTES, estimate_run
from meshviz.core.meshing.mmg import FULL_COST, mmg_rate
from meshviz.core.meshing.passes import SPLIT_ABOVE, SPLIT_PARTS


def test_one_sea_by_hand():
    n = 1_000_000
    e = estimate_run(n, passes=4, tiles=1, workers=2)
    full = n / mmg_rate(n / SPLIT_PARTS) / min(2, SPLIT_PARTS)
    cheap = n / mmg_rate(n) / FULL_COST
    assert e.seconds == pytest.approx(cheap + 3 * full)
    assert e.bytes == pytest.approx(n * (MESHER_BYTES["one"] + WINDOW_BYTES))
    assert (e.elements, e.passes, e.tiles, e.workers) == (n, 4, 1, 2)
    small = estimate_run(SPLIT_ABOVE - 1, passes=4, tiles=1, workers=2)
    assert small.workers == 1  # not split below SPLIT_ABOVE: one core


def test_tiles_by_hand():
    n = 4_600_000
    e = estimate_run(n, passes=4, tiles=46, workers=8)
    assert e.seconds == pytest.approx(4 * n / mmg_rate(n / 46) / 8)
    assert e.workers == 8 and e.bytes == pytest.approx(n * (MESHER_BYTES["tiled"] + WINDOW_BYTES))
    assert estimate_run(n, 4, 3, workers=8).workers == 3  # no more cores than tiles


def test_the_text_in_its_units():
    text = estimate_run(2_000_000, passes=4, tiles=1, workers=2).text()
    lines = text.splitlines()
    assert lines[0] == "predicted elements: ≈ 2,000,000 (density integral, eq. 2–7)"
    assert "(4 passes, one sea, on 2 cores;" in lines[1] and lines[1].split("≈ ")[1].split()[1] in ("s", "min", "h")
    gb = 2_000_000 * (MESHER_BYTES["one"] + WINDOW_BYTES) / 1e9
    assert lines[2] == f"expected memory: ≈ {gb:.1f} GB"
    assert "expected time: ≈ 0 s of MMG2D passes" in estimate_run(100, 4, 1, 2).text()
    hours = estimate_run(5e8, 4, 1, 2).text().splitlines()[1]
    assert hours.split("≈ ")[1].split()[1] == "h"
