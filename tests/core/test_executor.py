"""Killable MMG2D passes: heartbeats, cancel, errors, no child left behind; Ctrl-C in the CLI."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from meshviz.core.errors import Cancelled, MeshingError
from meshviz.core.executor import SerialExecutor, Tick, call, drain_ticks
from meshviz.core.meshing.mmg import mmg_pass
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]


def _children() -> set[int]:
    return {p.pid for p in psutil.Process().children(recursive=True)}


def _boom(x):
    raise MeshingError(f"bad input {x}")


def _square(n: int):
    """A 1 km square, its boundary at the target spacing, and an isotropic metric of ~n triangles."""
    from meshviz.core.meshing.boundary import Boundary
    from meshviz.core.meshing.mesher import initial_triangulation

    h = 1000 * np.sqrt(4 / np.sqrt(3) / n)
    m = int(np.ceil(1000 / h))
    t = np.linspace(0, 1000, m + 1)[:-1]
    ring = np.concatenate([np.column_stack([t, 0 * t]), np.column_stack([0 * t + 1000, t]),
                           np.column_stack([1000 - t, 0 * t + 1000]), np.column_stack([0 * t, 1000 - t])])
    k = len(ring)
    edges = np.column_stack([np.arange(k), (np.arange(k) + 1) % k])
    bnd = Boundary(ring, edges, np.ones(k, np.int8), np.array([0, k]), 0.0)
    pts, tri = initial_triangulation(bnd)
    iso = np.zeros((len(pts), 3))
    iso[:, 0] = iso[:, 2] = 1 / h**2
    from meshviz.core.mesh import MeshArrays

    return MeshArrays(pts, tri, edges, np.ones(k, np.int8)), iso


def _wait_for_file(path: str, bound: float) -> str:
    """In the child: return once ``path`` exists (the parent creates it), at most ``bound`` s."""
    end = time.monotonic() + bound
    while not os.path.exists(path) and time.monotonic() < end:
        time.sleep(0.01)
    return "released" if os.path.exists(path) else "gave up"


def test_call_returns_result_and_yields_heartbeats(tmp_path):
    """The child runs until the parent has seen three heartbeats (an event, not a time)."""
    before = _children()
    flag = tmp_path / "release"
    gen = call(_wait_for_file, (str(flag), scaled(60.0)), tick=0.05)
    ticks = []
    while True:
        try:
            ticks.append(next(gen))
        except StopIteration as stop:
            assert stop.value == "released"
            break
        if len(ticks) == 3:
            flag.touch()
    assert len(ticks) >= 3 and all(isinstance(t, Tick) for t in ticks)
    assert [t.seconds for t in ticks] == sorted(t.seconds for t in ticks)
    assert _children() == before


def test_call_reraises_the_childs_error():
    with pytest.raises(MeshingError, match="bad input 7"):
        list(call(_boom, (7,)))


def test_a_real_mmg_pass_in_a_child_equals_the_same_pass_inline():
    args = _square(2_000)
    gen = call(mmg_pass, args)
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            child = stop.value
            break
    inline = mmg_pass(*args)
    assert child.n_elements > 1_000
    for name in ("points", "triangles", "edges", "tags"):
        np.testing.assert_array_equal(getattr(child, name), getattr(inline, name))


def test_cancel_kills_a_running_mmg_pass_at_once():
    args = _square(3_000_000)  # ~60 s of MMG2D if it were left to run
    before = _children()
    t0 = time.perf_counter()
    asked = []

    def cancel():
        if time.perf_counter() - t0 > 0.3:
            asked.append(True)
        return bool(asked)

    ticks_after = 0
    gen = call(mmg_pass, args, cancel=cancel, tick=0.05)
    with pytest.raises(Cancelled):
        for _ in gen:
            ticks_after += bool(asked)
    # the first "yes" stops it: no further tick, no second question
    assert len(asked) == 1 and ticks_after == 0
    # killed, not finished: a behavioural bound, a fifth of the pass's own length on this
    # machine, not a speed target
    assert time.perf_counter() - t0 < scaled(12.0)
    assert _children() == before  # killed and reaped


def test_closing_the_generator_kills_the_child():
    before = _children()
    gen = call(time.sleep, (30,), tick=0.05)
    next(gen)
    assert len(_children() - before) == 1
    gen.close()
    assert _children() == before


def test_serial_executor_runs_tasks_in_order():
    got = drain_ticks(SerialExecutor().run(_double, [(1,), (2,), (3,)]))
    assert got == [2, 4, 6]


def _double(x, cancel_name):
    assert cancel_name is None
    return 2 * x


def test_ctrl_c_during_a_pass_exits_130_with_no_child_left(tmp_path):
    # coarse parameters at 3 km: passes of a few seconds, so the signal lands inside one
    cmd = [sys.executable, "-m", "meshviz", "mesh", "--bbox", "-12", "0", "48", "60",
           "--h-star", "2", "--h-min", "2", "--out", str(tmp_path / "o")]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=str(ROOT))
    me = psutil.Process(proc.pid)
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if "seed" in line or "remesh" in line:
            break
    kids = [c.pid for c in me.children(recursive=True)]
    os.kill(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=scaled(30))
    err = "".join(lines) + err
    assert proc.returncode == 130, err
    assert "interrupted" in err.splitlines()[-1]
    assert "Program killed" not in out + err and "Traceback" not in err
    assert not [k for k in kids if psutil.pid_exists(k) and psutil.Process(k).status() != "zombie"]
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_bad_scheduler_scheme_is_a_meshviz_error():
    from meshviz.core.errors import MeshvizError
    from meshviz.core.executor import DaskExecutor

    with pytest.raises(MeshvizError, match="foo://bar:9.*unknown address scheme"):
        DaskExecutor(scheduler="foo://bar:9")


def test_eta_counts_down_and_extrapolates_the_work_done():
    from meshviz.core.progress import Eta

    now = [0.0]
    eta = Eta([1.0, 1.0, 2.0], model=40.0, clock=lambda: now[0])
    assert eta.left() == 40.0  # nothing finished: the model
    now[0] = 10.0
    assert eta.left() == 30.0
    eta.finished(1.0)  # a quarter of the work in 10 s: 30 s more, by extrapolation
    assert eta.left() == 30.0
    now[0] = 15.0  # no news: it counts down
    assert eta.left() == 25.0
    now[0] = 20.0
    eta.finished(1.0)  # half in 20 s → 20 s more, as the countdown says
    assert eta.left() == 20.0
    shown = []
    for t in np.arange(20.0, 50.0, 0.5):  # heartbeats, past the estimate: never rising
        now[0] = t
        shown.append(eta.left())
    assert all(b <= a for a, b in zip(shown, shown[1:])) and shown[-1] == 0.0
    # a faster task brings it down at once
    now[0] = 50.0
    eta3 = Eta([1.0] * 4, model=100.0, clock=lambda: now[0])
    now[0] = 51.0
    eta3.finished(1.0)
    assert eta3.left() == 3.0
    # the model was 60× too short: an honest jump up, not a stall at "0 s left"
    now[0] = 0.0
    eta2 = Eta([1.0, 1.0], model=1.0, clock=lambda: now[0])
    now[0] = 0.5
    assert eta2.left() == 0.5
    now[0] = 100.0
    eta2.finished(1.0)
    assert eta2.left() == 100.0


# -- a whole job in a child: stream ----------------------------------------------------------------

def _events(n, size):
    """A job: n events carrying arrays, then a value that says what was sent."""
    for i in range(n):
        yield i, np.full(size, float(i))
    return {"sent": n, "pid": os.getpid()}


def _fails_after(n):
    for i in range(n):
        yield i
    raise MeshingError(f"failed after {n}")


def _sleeps_then_meshes():
    # a long MMG2D pass of its own, run inside the job's child: cancel must stop it there
    yield "started"
    mmg_pass(*_square(3_000_000))
    yield "never"


def test_stream_forwards_every_event_in_order_and_returns_the_value():
    from meshviz.core.executor import stream
    from meshviz.core.progress import drain

    before = _children()  # a child another test left (a Dask worker, a forkserver) is not ours
    got = []
    value = drain(stream(_events, (5, 300_000)), got.append)  # 2.4 MB a frame: several reads each
    assert [i for i, _ in got] == list(range(5))
    assert all(a.shape == (300_000,) and (a == i).all() for i, a in got)
    assert value["sent"] == 5 and value["pid"] != os.getpid()  # made in another process
    assert _children() <= before


def test_stream_raises_the_childs_error_after_its_events():
    from meshviz.core.executor import stream

    before = _children()
    got = []
    with pytest.raises(MeshingError, match="failed after 3"):
        for e in stream(_fails_after, (3,)):
            got.append(e)
    assert got == [0, 1, 2] and _children() <= before


def test_cancel_and_close_kill_the_streamed_job_and_its_passes():
    from meshviz.core.executor import stream

    before = _children()
    asked = []
    gen = stream(_sleeps_then_meshes, (), cancel=lambda: bool(asked), tick=0.05)
    assert next(gen) == "started"
    # the job's child is running its pass
    t0 = time.perf_counter()
    while len(_children() - before) < 1 and time.perf_counter() - t0 < 60:
        time.sleep(0.01)
    asked.append(True)
    with pytest.raises(Cancelled):
        next(gen)
    t0 = time.perf_counter()
    while _children() - before and time.perf_counter() - t0 < 30:
        time.sleep(0.05)
    assert _children() == before
    gen = stream(_events, (100, 10))
    next(gen)
    gen.close()
    assert _children() == before
