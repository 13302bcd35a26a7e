"""``meshviz gui`` (meshviz.cli.cmd_gui) before it opens a window: its parser lists the named
cameras without importing the explorer, a screenshot must be a PNG, and without a display it
says so in one line (no Qt abort)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from meshviz.cli import main
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]


def _run(*argv, **env):
    e = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""), **env}
    for k in [k for k, v in env.items() if v is None]:
        e.pop(k, None)
    return subprocess.run([sys.executable, *argv], capture_output=True, text=True, env=e, timeout=scaled(120))


def test_help_names_the_cameras_without_loading_the_explorer():
    from meshviz.bookmarks import BOOKMARKS

    code = ("import sys, contextlib, io\nfrom meshviz.cli import main\nout = io.StringIO()\n"
            "with contextlib.redirect_stdout(out):\n    main(['gui', '--help'])\n"
            "print(' '.join(out.getvalue().split()))\n"
            "gui = ('meshviz.ui', 'qtpy', 'PySide6', 'pyvista', 'vtk')\n"
            "print(sorted(m for m in sys.modules if m.startswith(gui)))")
    p = _run("-c", code)
    help_text, loaded = p.stdout.splitlines()
    assert loaded == "[]", loaded
    listed = help_text.replace("- ", "-")  # argparse wraps lines at hyphens
    assert f"named camera view: {', '.join(BOOKMARKS)} (default: full)" in listed


def test_a_screenshot_must_be_a_png(tmp_path, capsys):
    assert main(["gui", "--screenshot", str(tmp_path / "map.jpg")]) == 1
    want = f"meshviz: error: --screenshot must name a .png file, got {tmp_path / 'map.jpg'}\n"
    assert capsys.readouterr().err == want
    assert not (tmp_path / "map.jpg").exists()


def test_no_display_is_one_line_not_a_crash():
    p = _run("-m", "meshviz", "gui", DISPLAY=None, WAYLAND_DISPLAY=None, QT_QPA_PLATFORM=None)
    assert p.returncode == 1
    assert p.stderr.startswith("meshviz: error: no display available for the GUI") and p.stderr.count("\n") == 1
