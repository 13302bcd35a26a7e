"""The explorer's jobs in a child process (meshviz.ui.workers.offprocess): what comes back is the
run a thread would have made, light on the way, with the window's own prepared bathymetry put
back; a lock another thread of the window holds at the fork does not hang the child."""

from __future__ import annotations

import dataclasses
import threading

import numpy as np
import pytest

from meshviz.core.executor import stream
from meshviz.core.metric.paper import MetricField
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import Measuring, drain
from meshviz.ui.workers.offprocess import _cold, cold_job, portable

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0,
                                                                 h_max=20000.0))


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


def test_a_cold_job_in_a_child_is_the_run_in_this_process(prepared):
    seen = []
    result = drain(cold_job(prepared, PARAMS, None, lambda: False), seen.append)
    here = drain(iter_run(prepared, PARAMS))
    assert result.prepared is prepared  # the window's own, put back
    assert result.metric is prepared.metric(PARAMS.metric)
    np.testing.assert_array_equal(result.mesh.points, here.mesh.points)
    np.testing.assert_array_equal(result.mesh.triangles, here.mesh.triangles)
    np.testing.assert_array_equal(result.quality.beta, here.quality.beta)
    assert any(isinstance(e, Measuring) for e in seen)  # the events came through
    light = portable(here)
    assert light.prepared is None and light.metric is None and light.mesher_metric is None


def test_a_lock_held_at_the_fork_does_not_hang_the_child(prepared):
    """The metric worker of the window computing a metric map holds the class-wide lock of
    ``MetricField.sizes_on_grid`` (Python 3.11's cached_property) and the prepared bathymetry's
    cache lock; a job forked meanwhile needs both."""
    held = threading.Event()
    release = threading.Event()

    def hold():
        with MetricField.sizes_on_grid.lock, prepared._lock:
            held.set()
            release.wait(600)

    t = threading.Thread(target=hold, daemon=True)
    t.start()
    held.wait(60)
    other = dataclasses.replace(PARAMS, metric=dataclasses.replace(PARAMS.metric, s=0.25))  # not cached
    done = []
    # the child's part alone (putting the window's prepared back needs its lock, held here)
    runner = threading.Thread(target=lambda: done.append(drain(stream(_cold, (prepared, other, None)))),
                              daemon=True)
    runner.start()
    runner.join(300)  # a guard only: a hung child never returns
    release.set()
    t.join()
    assert done and done[0].params == other
