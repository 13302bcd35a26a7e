"""Progress of long computations: every long step of meshviz is a generator of these.

The CLI turns them into a progress line, the GUI worker into signals; :func:`drain` runs a
generator to its return value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Generator, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Progress:
    """One step of a long computation.

    Attributes
    ----------
    stage : str
        One of "boundary", "triangulate", "seed", "remesh", "done" (meshing) and "quality"
        (the gauges), in that order.
    step, total : int
        Pass number (1-based; 0 before the first pass) and the pass limit.
    vertices, elements : int
        Current mesh size.
    seconds : float
        Wall time since the start.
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


def drain(gen: Generator[Progress, None, T], on_progress: Callable[[Progress], None] | None = None) -> T:
    """Run ``gen`` to the end, calling ``on_progress`` on each item; return its return value."""
    while True:
        try:
            item = next(gen)
        except StopIteration as stop:
            return stop.value
        if on_progress is not None:
            on_progress(item)
