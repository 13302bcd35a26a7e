"""Progress (meshviz.core.progress): drain returns the generator's value and shows every event
in order; the ETA of a batch, with a clock set by hand, counts down, follows the work done,
and jumps up only when a new estimate is more than half again what is shown."""

from __future__ import annotations

import pytest

from meshviz.core.progress import Eta, Heartbeat, Progress, drain


def test_drain_returns_the_value_and_shows_every_event():
    def gen():
        yield Progress("seed", 0, 3, 10, 20, 0.1)
        yield Heartbeat("remesh", 1, 3, 11, 21, 0.2, running=0.5)
        return "result"

    seen = []
    assert drain(gen(), seen.append) == "result"
    assert [p.stage for p in seen] == ["seed", "remesh"] and [isinstance(p, Heartbeat) for p in seen] == [False, True]
    assert drain(gen()) == "result"


class Clock:
    def __init__(self):
        self.t = 1000.0

    def __call__(self):
        return self.t


def test_the_eta_follows_the_work_done_and_counts_down():
    clock = Clock()
    eta = Eta([10.0, 10.0, 20.0, 60.0], model=50.0, clock=clock)
    assert eta.left() == 50.0  # the model until a task has finished
    clock.t += 5.0
    assert eta.left() == pytest.approx(45.0)
    clock.t += 5.0  # 10 s: the first task (10 of 100 units) is done → 10 units / 10 s
    eta.finished(10.0)
    assert eta.left() == pytest.approx(90.0)  # 90 units left at 1 unit/s: above 1.5 × 40 + 1
    clock.t += 10.0
    assert eta.left() == pytest.approx(80.0)
    clock.t += 10.0  # 30 s: a second task of 10 → 20 units / 30 s: 120 s for 80 units, more
    eta.finished(10.0)  # than half again the countdown's 70 s (1.5 × 70 + 1 = 106): shown
    assert eta.left() == pytest.approx(120.0)
    clock.t += 20.0  # 50 s: 40 units done at 0.8 units/s: 75 s for 60, below the countdown (100)
    eta.finished(20.0)
    assert eta.left() == pytest.approx(75.0)


def test_the_eta_never_rises_on_small_disagreements():
    clock = Clock()
    eta = Eta([1.0] * 10, model=100.0, clock=clock)
    shown = [eta.left()]
    for _ in range(9):
        clock.t += 11.0  # each task takes 11 s: estimates a little above the countdown
        eta.finished(1.0)
        shown.append(eta.left())
    assert all(b <= a for a, b in zip(shown, shown[1:]))
    assert shown[-1] == pytest.approx(0.0, abs=12.0)
    clock.t += 100.0
    assert eta.left() == 0.0  # later than any estimate said: 0, not negative
