"""GUI tests: a real window under Xvfb (``xvfb-run -a -s "-screen 0 1280x1024x24"``).

One window is shared by the module (``win``), so the coarse mesh is computed only a few times.
The fine preset is never meshed here.
"""

import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

os.environ.setdefault("QT_API", "pyside6")

import meshviz.ui.qtcompat  # noqa: E402,F401  (PySide6 6.12 None-refcount workaround)


def window(qapp, interactive_errors: bool = True, size=None):
    """A shown main window on the bundled asset (generator: closes it at the end)."""
    if os.environ.get("QT_QPA_PLATFORM") == "offscreen":
        pytest.skip("the VTK view is blank offscreen: run under xvfb-run")
    from meshviz.ui.app import MainWindow, WindowOptions

    w = MainWindow(options=WindowOptions(interactive_errors=interactive_errors))
    if size is not None:
        w.resize(*size)
    w.show()
    qapp.processEvents()
    assert w.wait_loaded()  # the constructor returns at once; the bathymetry loads meanwhile
    w.set_camera("full")
    assert w.wait_idle()
    yield w
    w.close()
    qapp.processEvents()


@pytest.fixture(scope="module")
def win(qapp):
    yield from window(qapp)


def wait_mesh(qtbot, win, timeout=90_000):
    """Wait until no mesh or background computation is pending and a result is shown."""
    qtbot.waitUntil(lambda: not win.debounce.isActive() and not win.runner.busy
                    and not win.tasks.busy("metric") and win.result is not None, timeout=timeout)
    assert win.wait_idle()


def make_current(qtbot, win, timeout=180_000):
    """Bring the mesh shown up to the panel's values (a stale mesh is dimmed) and wait."""
    wait_mesh(qtbot, win, timeout)

    def current():
        r = win.result
        return r.params.metric == win.param_panel.params and r.params.tides == win.params.tides

    if not current():
        win.start_mesh()
        qtbot.waitUntil(lambda: current() and not win.runner.busy and not win.debounce.isActive(),
                        timeout=timeout)
    assert win.wait_idle()
    assert not win.mesh.stale()


def wait_idle(qtbot, win, timeout=60_000):
    """Wait until no background computation (metric, layers) is pending."""
    qtbot.waitUntil(lambda: not win.tasks.busy(), timeout=timeout)
    assert win.wait_idle()


def settle(win, qtbot, seconds: float) -> None:
    """Let pending work finish, at most ``seconds`` (no failure when it does not)."""
    import time

    end = time.monotonic() + seconds
    while time.monotonic() < end and (win.runner.busy or win.debounce.isActive() or win.tasks.busy()):
        qtbot.wait(50)
