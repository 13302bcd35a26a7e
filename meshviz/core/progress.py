"""Progress of long computations: every long step of meshviz is a generator of these events.

Every event is a :class:`Progress` (the stage, the counts, the time, one human line); the events
that carry something more are its subclasses, matched by type:

- :class:`Heartbeat` — still running, nothing new since the last event (a pass, a round of
  tiles, the gauges);
- :class:`PassLanded` — a pass of the pass loop has landed: its :class:`~meshviz.core.mesh.MeshArrays`;
- :class:`MeshLanded` — a displayable :class:`~meshviz.core.mesh.Mesh` of a remesh after a
  parameter change, a pass or the finished mesh (:mod:`meshviz.core.remesh`);
- :class:`TileDone` — a tile of a tiled run has finished;
- :class:`Measuring` — the gauges start on the finished mesh;
- :class:`ColdStart` — a remesh cannot start from the mesh shown and meshes from scratch.

The CLI turns them into a progress line, the GUI worker into signals. :func:`drain` runs a
generator to its return value; :func:`relay` forwards a sub-generator's events, transformed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Generator, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Progress:
    """One step of a long computation.

    Attributes
    ----------
    stage : str
        One of "boundary", "triangulate", "seed", "remesh", "done" (meshing), "optimise" (the
        flips and moves after MMG2D, :mod:`meshviz.core.meshing.optimise`) and "quality" (the
        gauges), in that order; a tiled run has "partition" and "tile" in place of
        "triangulate", "seed" and "remesh"; a remesh after a parameter change
        (:mod:`meshviz.core.remesh`) has "warm" in place of "boundary" to "done".
    step, total : int
        Pass number (1-based; 0 before the first pass) and the pass limit; for "tile", tiles
        done and tiles in the round.
    vertices, elements : int
        Current mesh size.
    seconds : float
        Wall time since the start, s.
    message : str
        One human line.
    """

    stage: str
    step: int
    total: int
    vertices: int
    elements: int
    seconds: float
    message: str = ""


@dataclass(frozen=True, kw_only=True)
class Heartbeat(Progress):
    """Still running, no new mesh since the last event.

    ``running``: seconds the current pass, round or measurement has run; ``left``: seconds it
    has left by the estimate, or None when there is none; ``round``: the round of a tiled run
    (1–3), else None.
    """

    running: float
    left: float | None = None
    round: int | None = None


@dataclass(frozen=True, kw_only=True)
class PassLanded(Progress):
    """A pass of the pass loop has landed (:mod:`meshviz.core.meshing.passes`): ``mesh`` is its
    :class:`~meshviz.core.mesh.MeshArrays`, ``number`` the pass (1-based), ``full`` whether it
    was a full pass (else splits and collapses only)."""

    mesh: Any
    number: int
    full: bool


@dataclass(frozen=True, kw_only=True)
class MeshLanded(Progress):
    """A displayable mesh of a remesh after a parameter change: ``mesh`` the validated
    :class:`~meshviz.core.mesh.Mesh` of pass ``number``, or the finished mesh (``final``: after
    the optimiser, before the gauges), made with ``params`` (:class:`~meshviz.core.params.Params`)."""

    mesh: Any
    number: int
    final: bool
    params: Any


@dataclass(frozen=True, kw_only=True)
class TileDone(Progress):
    """A tile of round ``round`` of a tiled run has finished: its ``points`` (n, 2) and
    ``triangles`` (m, 3) in projected metres; ``tile`` its index; ``left`` the seconds the round
    has left by the estimate."""

    points: Any
    triangles: Any
    round: int
    tile: int
    left: float


@dataclass(frozen=True, kw_only=True)
class Measuring(Progress):
    """The gauges start on ``mesh``, the finished :class:`~meshviz.core.mesh.Mesh`."""

    mesh: Any


@dataclass(frozen=True, kw_only=True)
class ColdStart(Progress):
    """A remesh after a parameter change meshes from scratch instead, for ``reason``."""

    reason: str


class Eta:
    """Seconds left of a batch of tasks, from the work done so far: one estimate that moves one
    way, not one per task.

    ``work`` (k,) is each task's predicted cost in any unit (predicted elements over MMG2D's
    rate); ``model`` the predicted seconds of the whole batch, used until a task has finished.
    At each finished task the work done per second so far gives the time the rest needs, which
    then counts down. What is shown never rises, except when a new estimate exceeds it by more
    than half (the prediction was wrong; the jump is then honest), so the countdown does not flip
    between two formulas from one line to the next.
    """

    def __init__(self, work, model: float, clock: Callable[[], float] | None = None):
        import time

        self._clock = clock or time.perf_counter
        self.t0 = self._clock()
        self.total = float(sum(work)) or 1.0
        self.done_work = 0.0
        self._estimate, self._estimated_at = float(model), self.t0
        self._shown: float | None = None
        self._at = self.t0

    def finished(self, work: float) -> None:
        """A task of cost ``work`` finished (now)."""
        now = self._clock()
        self.done_work += float(work)
        rate = self.done_work / max(now - self.t0, 1e-9)
        self._estimate, self._estimated_at = (self.total - self.done_work) / rate, now

    def left(self) -> float:
        """Seconds left, ≥ 0 (0 when the batch runs later than any estimate said)."""
        now = self._clock()
        raw = max(self._estimate - (now - self._estimated_at), 0.0)
        if self._shown is not None:
            countdown = max(self._shown - (now - self._at), 0.0)
            if raw <= 1.5 * countdown + 1.0:
                raw = min(raw, countdown)
        self._shown, self._at = raw, now
        return raw


def drain(gen: Generator[Any, Any, T], on_progress: Callable[[Any], None] | None = None) -> T:
    """Run ``gen`` to the end, calling ``on_progress`` on each item; return its return value."""
    while True:
        try:
            item = next(gen)
        except StopIteration as stop:
            return stop.value
        if on_progress is not None:
            on_progress(item)


def relay(gen: Generator[Any, Any, T], transform: Callable[[Any], Any]) -> Generator[Progress, None, T]:
    """Forward ``gen``'s items, each through ``transform`` (which returns an event, a tuple of
    events, or None to drop the item), and return ``gen``'s return value. ``gen`` is closed
    when the relay is (a consumer that stops early stops the work under it)."""
    try:
        while True:
            try:
                item = next(gen)
            except StopIteration as stop:
                return stop.value
            out = transform(item)
            if isinstance(out, tuple):
                yield from out
            elif out is not None:
                yield out
    finally:
        gen.close()
