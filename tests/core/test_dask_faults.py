"""Dask faults, with a real scheduler and real workers on localhost (``dask scheduler`` /
``dask worker`` processes): the last worker lost ends the run with one clear error, a worker that
comes back resumes it, and an unreachable scheduler is refused before anything is loaded."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from meshviz.core.errors import MeshvizError
from meshviz.core.executor import DaskExecutor, Tick, check_scheduler
from tests.conftest import dask_scheduler, dask_worker, free_port
from tests.machine import scaled

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def scheduler():
    with dask_scheduler() as (_, addr):
        yield addr


def _wait_workers(addr, n, timeout=60):
    timeout = scaled(timeout)
    t0 = time.monotonic()
    while check_scheduler(addr) < n:
        assert time.monotonic() - t0 < timeout, "the worker did not connect"
        time.sleep(0.5)


def _run(ex, tasks):
    fn = lambda seconds, cancel_name: (time.sleep(seconds), seconds * 2)[1]  # noqa: E731 (pickled by value)
    out = {}
    for item in ex.run(fn, tasks):
        if not isinstance(item, Tick):
            out[item[0]] = item[1]
    return out


def test_the_last_worker_lost_ends_the_run_with_one_error(scheduler):
    w = dask_worker(scheduler)
    try:
        _wait_workers(scheduler, 1)
        ex = DaskExecutor(scheduler=scheduler, lost_after=3.0)
        t0 = time.monotonic()
        with pytest.raises(MeshvizError, match="all Dask workers were lost"):
            gen = ex.run(lambda s, name: (time.sleep(s), s)[1], [(30.0,), (30.0,)])
            killed = False
            for _ in gen:
                if not killed and time.monotonic() - t0 > 2.0:
                    w.kill()
                    killed = True
                if time.monotonic() - t0 > scaled(25.0):  # without the check it would wait forever
                    break
        # killed at ≈ 2 s, no worker for 3 s, the client's view refreshed every 2 s
        assert time.monotonic() - t0 < scaled(20.0)
        ex.close()
    finally:
        w.kill()
        w.wait()


def test_a_worker_that_comes_back_resumes_the_run(scheduler):
    w = dask_worker(scheduler)
    try:
        _wait_workers(scheduler, 1)
        ex = DaskExecutor(scheduler=scheduler, lost_after=60.0)
        fn = lambda s, name: (time.sleep(s), s * 2)[1]  # noqa: E731
        t0 = time.monotonic()
        out, restarted = {}, False
        for item in ex.run(fn, [(1.0,), (1.0,), (1.0,), (4.0,)]):
            if not restarted and time.monotonic() - t0 > 1.5:
                w.kill()
                w.wait()
                w = dask_worker(scheduler)  # a new worker: the lost tasks go to it
                restarted = True
            if not isinstance(item, Tick):
                out[item[0]] = item[1]
        assert restarted and out == {0: 2.0, 1: 2.0, 2: 2.0, 3: 8.0}
        ex.close()
    finally:
        w.kill()
        w.wait()


def test_an_unreachable_scheduler_is_refused_before_loading(tmp_path):
    addr = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    with pytest.raises(MeshvizError, match="cannot reach the Dask scheduler"):
        check_scheduler(addr, timeout=2)
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # coarse does not tile: the address must be refused all the same
    p = subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse", "--scheduler", addr,
                        "--out", str(out)], capture_output=True, text=True, env=env, timeout=scaled(300))
    assert p.returncode == 1
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("meshviz: error: cannot reach the Dask scheduler")
    assert not out.exists()
