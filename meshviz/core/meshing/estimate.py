"""What a whole-domain run will cost, before it starts (pure; no Qt): the question "Full mesh"
asks above the automatic-remesh limit.

- Elements: the density integral N = (4/√3) ∫ dA / (h∥ h⊥) over the sea
  (:meth:`~meshviz.core.metric.paper.MetricField.density`), the size the mesher aims at.
- Time: the pass loop of :mod:`meshviz.core.meshing.passes` on N elements at MMG2D's measured
  throughput (:func:`meshviz.core.meshing.mmg.mmg_rate`, which falls with the size of the piece being
  made). One sea: a cheap first pass (:data:`~meshviz.core.meshing.mmg.FULL_COST` times cheaper than a
  full one) and ``max_passes − 1`` full passes, each split in
  :data:`~meshviz.core.meshing.passes.SPLIT_PARTS` parts from :data:`~meshviz.core.meshing.passes.SPLIT_ABOVE`
  elements. Tiles: ``max_passes`` full passes of each tile, never split (the tiles are the
  parallel unit), spread over the cores. The seeding pass, the seams, the optimiser, the gauges
  and the writing add to it, so it is of the order of the wall time, from below.
- Memory: bytes per element measured on the fine preset (below), which the window's copy of the
  mesh (its geometry, gauges and locator) adds to.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from meshviz.core.meshing.mmg import FULL_COST, mmg_rate
from meshviz.core.meshing.passes import SPLIT_ABOVE, SPLIT_PARTS

#: Peak memory of the meshing, bytes per element, in one piece and tiled (all processes summed):
#: the fine preset's runs (docs/performance.md, "Constants and the measurements behind them").
MESHER_BYTES = {"one": 1.72e9 / 4.5e6, "tiled": 2.57e9 / 4.5e6}
#: The window's copy of a mesh, bytes per element (the result, its gauges, the map geometry and
#: locator, the layers' VTK arrays; ``benchmarks/bench_gui.py --memory``).
WINDOW_BYTES = 550.0


@dataclass(frozen=True)
class RunEstimate:
    """The predicted cost of a run.

    Attributes
    ----------
    elements : int
        Density integral over the sea.
    passes : int
        MMG2D passes (``MesherParams.max_passes``; a run may stop earlier), the first cheap.
    tiles, workers : int
        Round-1 tiles (1: one sea) and the cores meshing them and their parts.
    seconds : float
        Expected MMG2D time, s.
    bytes : float
        Expected peak memory, the mesher's and the window's, bytes.
    """

    elements: int
    passes: int
    tiles: int
    workers: int
    seconds: float
    bytes: float

    def text(self) -> str:
        """The figures of the question, one per line."""
        how = "one sea" if self.tiles == 1 else f"{self.tiles} tiles"
        return (f"predicted elements: ≈ {self.elements:,} (density integral, eq. 2–7)\n"
                f"expected time: ≈ {_duration(self.seconds)} of MMG2D passes ({self.passes} passes, "
                f"{how}, on {self.workers} cores; the seeding, the seams, the optimiser and the "
                f"gauges come on top)\n"
                f"expected memory: ≈ {self.bytes / 1e9:.1f} GB")


def estimate_run(elements: float, passes: int, tiles: int, workers: int | None = None) -> RunEstimate:
    """The cost of meshing ``elements`` (the density integral) in ``passes`` passes, as
    ``tiles`` tiles on ``workers`` cores (None: the cores of this machine)."""
    n = float(elements)
    tiles = max(int(tiles), 1)
    cores = workers or os.cpu_count() or 1
    if tiles == 1:
        parts = SPLIT_PARTS if n >= SPLIT_ABOVE else 1
        w = min(cores, parts)
        full = n / mmg_rate(n / parts) / w        # one full pass, split
        cheap = n / mmg_rate(n) / FULL_COST
        seconds = cheap + max(passes - 1, 0) * full
    else:
        w = min(cores, tiles)
        seconds = passes * n / mmg_rate(n / tiles) / w
    per = MESHER_BYTES["one" if tiles == 1 else "tiled"] + WINDOW_BYTES
    return RunEstimate(int(round(n)), int(passes), tiles, w, seconds, per * n)


def _duration(s: float) -> str:
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"
