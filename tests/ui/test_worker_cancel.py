"""The GUI's background mesher: Cancel reaches into a running MMG2D pass; tiles are forwarded."""

from __future__ import annotations

import dataclasses

import psutil
import pytest

from meshviz.core.meshing.tiling import TilingParams
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import Heartbeat, TileDone

pytestmark = pytest.mark.gui


def _children() -> set[int]:
    return {p.pid for p in psutil.Process().children(recursive=True)}


def test_cancel_kills_the_running_pass(qtbot, asset):
    from meshviz.ui.workers.meshrunner import MeshRunner

    # coarse at 2 km: passes of several seconds, so cancel lands inside one
    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_star=2000.0, h_min=2000.0))
    prepared = prepare(asset, params)
    runner = MeshRunner()
    seen = []
    runner.progress.connect(seen.append)
    before = _children()
    runner.start("full", (prepared, params, None), lambda cancel: iter_run(prepared, params, cancel))
    qtbot.waitUntil(lambda: any(isinstance(p, Heartbeat) for p in seen), timeout=60_000)
    assert _children() - before  # the pass runs in a child process
    runner.cancel()
    assert runner.wait(10_000)
    assert _children() == before


def test_tiles_are_forwarded(qtbot, synthetic_bathymetry):
    from meshviz.ui.workers.meshrunner import MeshRunner

    params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0,
                                                                     h_max=20000.0))
    runner = MeshRunner(tiling=TilingParams(tiles=2, workers=1))
    seen, done = [], []
    runner.progress.connect(seen.append)
    runner.finished.connect(done.append)
    prepared = prepare(synthetic_bathymetry, params)
    runner.start("full", (prepared, params, None),
                 lambda cancel: iter_run(prepared, params, cancel, tiling=runner.tiling))
    qtbot.waitUntil(lambda: bool(done), timeout=60_000)
    tiles = [p for p in seen if isinstance(p, TileDone)]
    assert [p.step for p in tiles if p.round == 1] == [1, 2]
    assert all(len(p.triangles) > 0 for p in tiles)
    assert done[0].payload.mesh.n_elements > 100
