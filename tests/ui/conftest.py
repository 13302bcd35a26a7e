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
from tests.machine import scaled  # noqa: E402


def ms(seconds: float) -> int:
    """A wait bound written for a quiet machine, in ms for qtbot, scaled to this one now."""
    return int(1000 * scaled(seconds))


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
    assert w.wait_loaded(scaled(300.0))  # the constructor returns at once; the bathymetry loads meanwhile
    w.set_camera("full")
    assert w.wait_idle(scaled(60.0))
    yield w
    w.close()
    qapp.processEvents()


@pytest.fixture(scope="module")
def win(qapp):
    yield from window(qapp)


def wait_mesh(qtbot, win, timeout=None):
    """Wait until no mesh or background computation is pending and a result is shown (the
    bound, ms, defaults to 90 s on a quiet machine, scaled to this one)."""
    qtbot.waitUntil(lambda: not win.debounce.isActive() and not win.runner.busy
                    and not win.tasks.busy("metric") and win.result is not None,
                    timeout=timeout or ms(90.0))
    assert win.wait_idle(scaled(60.0))


def make_current(qtbot, win, timeout=None):
    """Bring the mesh shown up to the panel's values (a stale mesh is dimmed) and wait (the
    bound, ms, defaults to 180 s on a quiet machine, scaled to this one)."""
    timeout = timeout or ms(180.0)
    wait_mesh(qtbot, win, timeout)

    def current():
        r = win.result
        return r.params.metric == win.param_panel.params and r.params.tides == win.params.tides

    if not current():
        win.start_mesh()
        qtbot.waitUntil(lambda: current() and not win.runner.busy and not win.debounce.isActive(),
                        timeout=timeout)
    assert win.wait_idle(scaled(60.0))
    assert not win.mesh.stale()


def wait_idle(qtbot, win, timeout=None):
    """Wait until no background computation (metric, layers) is pending (the bound, ms,
    defaults to 60 s on a quiet machine, scaled to this one)."""
    qtbot.waitUntil(lambda: not win.tasks.busy(), timeout=timeout or ms(60.0))
    assert win.wait_idle(scaled(60.0))


def settle(win, qtbot, seconds: float) -> None:
    """Let pending work finish, at most ``seconds`` (no failure when it does not)."""
    import time

    end = time.monotonic() + seconds
    while time.monotonic() < end and (win.runner.busy or win.debounce.isActive() or win.tasks.busy()):
        qtbot.wait(50)
