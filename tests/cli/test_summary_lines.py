"""The summary's words where a figure reads as something it is not (issue 27): a worst β of 0,
a blend of the bundled grid, a tiled run before its first tile; and the progress line."""

from __future__ import annotations

import io
import json

import pytest

from meshviz.cli.common import ProgressLine
from meshviz.cli.summary import summary_lines
from meshviz.core.inputs.bathymetry import default_asset_path
from meshviz.core.progress import Heartbeat, TileDone


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The report of a small real run (a shelf grid written here, large elements)."""
    import numpy as np

    from meshviz.cli import main
    from tests.conftest import write_lonlat_grid

    d = tmp_path_factory.mktemp("summary")
    lon, lat = np.arange(-10.0, -2.0 + 1e-9, 1 / 12), np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    grid = write_lonlat_grid(d / "g.nc", lon, lat,
                             np.where(lon[None, :] < -5, -100.0, 50.0) * np.ones((lat.size, 1)))
    assert main(["mesh", "--bathymetry", str(grid), "--h-min", "20", "--h-star", "20", "--h-max",
                 "60", "--quiet", "--format", "nc", "--out", str(d / "o")]) == 0
    return json.loads((d / "o" / "report.json").read_text(encoding="utf-8"))


def _quality(lines):
    return next(ln for ln in lines if ln.strip().startswith("quality"))


def test_a_worst_beta_of_zero_says_what_it_is(report):
    """β = 0 where an element's metric edge lengths break the triangle inequality (eq. 8 clips
    the product there): the line says so, not "0.000"; a positive worst β is printed as it is."""
    r = json.loads(json.dumps(report))
    r["gauges"]["paper"]["beta"]["min"] = 0.0
    line = _quality(summary_lines(r))
    assert "worst β 0 (the metric varies so much across some elements that their metric edge " \
        "lengths break the triangle inequality; not degenerate triangles)" in line
    assert "0.000" not in line
    r["gauges"]["paper"]["beta"]["min"] = 0.2712
    assert "worst β 0.271, 1 % below" in _quality(summary_lines(r))


def test_the_bundled_grid_blended_is_said_so(report):
    r = json.loads(json.dumps(report))
    src = r["input"]["sources"][0]
    r["input"]["sources"] = [{**src, "path": str(default_asset_path())},
                             {**src, "path": "/x/survey.nc"}]
    r["table1"] = {**(r.get("table1") or {}), "comparable": False,
                   "not_comparable_because": ["bathymetry is not the bundled ETOPO-5 asset"]}
    first = summary_lines(r)[0]
    assert "the bundled ETOPO-5 grid is blended with survey.nc" in first
    assert "is not the bundled" not in first


def test_no_tile_has_finished_yet():
    """An 8-tile round: before any tile has finished the estimate is no estimate, and the line
    says so, not "the last tiles are taking longer"."""
    buf = io.StringIO()
    line = ProgressLine(buf)
    line.BEAT_EVERY = 0.0  # every heartbeat shown (the line is not a terminal here)
    line.progress(Heartbeat(stage="tile", step=0, total=8, vertices=0, elements=0, seconds=1.0,
                            running=1.0, left=0.0, round=1))
    for done, left in ((3, 0.4), (3, 12.0)):
        line.progress(TileDone(stage="tile", step=done, total=8, vertices=0, elements=0,
                               seconds=2.0, points=None, triangles=None, round=1, tile=done,
                               left=left))
    shown = buf.getvalue().splitlines()
    assert shown[0].endswith("no tile has finished yet")
    assert shown[1].endswith("the last tiles are taking longer") and shown[2].endswith("~12 s left")
