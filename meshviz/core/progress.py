"""Progress of long computations: every long step of meshviz is a generator of these.

The CLI turns them into a progress line, the GUI worker into signals; :func:`drain` runs a
generator to its return value.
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
        flips and moves after MMG2D, :mod:`meshviz.core.meshing.optimise`) and "quality" (the gauges),
        in that order; a tiled run has "partition" and "tile" in place of
        "triangulate", "seed" and "remesh"; a warm remesh (:mod:`meshviz.core.meshing.warm`) has
        "warm" in place of "boundary" to "done".
    step, total : int
        Pass number (1-based; 0 before the first pass) and the pass limit; for "tile", tiles
        done and tiles in the round.
    vertices, elements : int
        Current mesh size.
    seconds : float
        Wall time since the start.
    message : str
        One human line.
    data : any, optional
        Stage-specific payload, default None. "tile": a dict with the finished tile's
        ``points`` (n, 2) and ``triangles`` (m, 3) (projected metres), ``round``, ``tile`` and
        ``eta`` (s); a heartbeat while a pass or tiles run: ``{"heartbeat": s, "eta": s}``;
        "remesh" / "warm" after a pass: ``{"arrays": (points, triangles, edges, tags), "pass",
        "full"}`` (a warm remesh turns these into ``{"mesh": Mesh, "pass", "final", "params"}``,
        :mod:`meshviz.core.meshing.warm`); "quality": ``{"mesh": Mesh}``, the mesh being measured.
    """

    stage: str
    step: int
    total: int
    vertices: int
    elements: int
    seconds: float
    message: str = ""
    data: Any = None

    @property
    def heartbeat(self) -> bool:
        """True for a "still running" beat (no new mesh since the last Progress)."""
        return isinstance(self.data, dict) and "heartbeat" in self.data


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


def drain(gen: Generator[Progress, None, T], on_progress: Callable[[Progress], None] | None = None) -> T:
    """Run ``gen`` to the end, calling ``on_progress`` on each item; return its return value."""
    while True:
        try:
            item = next(gen)
        except StopIteration as stop:
            return stop.value
        if on_progress is not None:
            on_progress(item)
