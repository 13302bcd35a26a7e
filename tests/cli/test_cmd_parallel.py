"""The parallel options as a user meets them: too many tiles, workers for a job that does not
tile (subprocess runs of ``meshviz mesh`` on a small bbox of the bundled grid)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]
BBOX = ["--bbox", "-8", "-4", "55", "58"]


def _mesh(tmp_path, *args):
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    p = subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse", *BBOX, *args, "--quiet",
                        "--out", str(out)], capture_output=True, text=True, env=env, timeout=scaled(600))
    return p, out


def test_too_many_tiles_are_lowered_with_one_warning(tmp_path):
    p, out = _mesh(tmp_path, "--tiles", "4096", "--workers", "1")
    assert p.returncode == 0, p.stderr
    warns = [ln for ln in p.stderr.splitlines() if "tiles asked for" in ln]
    assert len(warns) == 1 and warns[0].startswith("meshviz: warning: 4096 tiles asked for")
    report = json.loads((out / "report.json").read_text())
    used = int(warns[0].split("using ")[1].split()[0])
    predicted = float(warns[0].split("predict about ")[1].split()[0].replace(",", ""))
    assert used == int(predicted // 500)  # MIN_TILE_ELEMENTS = 500 predicted elements a tile
    round1 = [t for t in report["tiles"] if t["round"] == 1]
    assert len(round1) == used and sum(t["predicted"] for t in round1) == pytest.approx(predicted, rel=0.01)
    assert "Traceback" not in p.stderr


def test_workers_for_a_job_that_does_not_tile_are_announced(tmp_path):
    p, out = _mesh(tmp_path, "--workers", "2")
    assert p.returncode == 0, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if "meshed in one piece" in ln]
    assert len(lines) == 1 and "not on 2 workers" in lines[0] and "--tiles K" in lines[0]
    assert (out / "mesh.nc").exists()
