"""dask.distributed is the ``parallel`` extra: without it a run that needs workers stops with one
line naming the extra, and everything else (tiles meshed serially included) runs as before.

``meshviz mesh`` runs in a subprocess in which ``import distributed`` fails, as it does where the
extra is not installed (a ``None`` entry in ``sys.modules`` makes the import raise ImportError).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]
BBOX = ["--bbox", "-8", "-4", "55", "58"]
WITHOUT_DASK = ("import sys; sys.modules['distributed'] = sys.modules['dask'] = None; "
                "from meshviz.cli import main; sys.exit(main(sys.argv[1:]))")


def _mesh(out: Path, *args):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", WITHOUT_DASK, "mesh", "--preset", "coarse", *BBOX, *args,
                           "--quiet", "--out", str(out)], capture_output=True, text=True, env=env, timeout=scaled(600))


def test_tiles_on_workers_without_the_extra_is_one_line_naming_it(tmp_path):
    out = tmp_path / "out"
    p = _mesh(out, "--tiles", "2", "--workers", "2")
    assert p.returncode == 1, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith("meshviz: error: meshing tiles on 2 workers needs dask.distributed")
    assert "pip install 'meshviz[parallel]'" in lines[0] and "--workers 1" in lines[0]
    assert not out.exists()  # nothing left behind


def test_a_scheduler_without_the_extra_is_one_line_naming_it(tmp_path):
    p = _mesh(tmp_path / "out", "--scheduler", "tcp://127.0.0.1:1")
    assert p.returncode == 1
    assert p.stderr.strip() == ("meshviz: error: --scheduler needs dask.distributed, which is not "
                                "installed: pip install 'meshviz[parallel]'")


def test_tiles_meshed_serially_need_no_dask(tmp_path):
    out = tmp_path / "out"
    p = _mesh(out, "--tiles", "2", "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert (out / "mesh.nc").stat().st_size > 0 and (out / "report.json").exists()
