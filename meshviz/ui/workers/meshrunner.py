"""Background meshing: a worker thread running a generator of Progress (the core's pipeline).

The job runs on a plain Python thread (a QThreadPool/QRunnable worker crashed PySide6 6.12
with a refcount error, "deallocating None") and never touches Qt objects: it puts
``(generation, kind, payload)`` messages on a :class:`queue.Queue` that :class:`MeshRunner`
drains on the GUI thread with a QTimer (cross-thread signals carrying Python objects crashed
PySide6 6.12 with a refcount error), and the GUI thread does all rendering. Each job carries a
generation number; :class:`MeshRunner` bumps it on every new request and on cancel, asks the
running job to stop, and drops messages of an older generation, so a stale mesh is never shown.

Cancel is immediate: the core runs every MMG2D pass in a child process that it kills when
``cancel`` turns True (polled every 0.5 s, :mod:`meshviz.core.executor`), and a tiled run
(``MeshRunner.tiling``) cancels every tile. Tiled runs report each finished tile as a
a :class:`~meshviz.core.progress.TileDone`, forwarded like any progress, so
the window can draw tiles as they finish.

A job is ``make(cancel) -> generator`` (the full domain: ``iter_run``; a region:
:func:`meshviz.core.region.iter_region_run`) and ``finish(result) -> payload``, run on the job's
thread too, which builds what the map draws (:func:`meshviz.ui.model.geometry.build_geometry`), so
the GUI thread receives arrays ready to wrap.
"""

from __future__ import annotations

import queue
import threading
import time
import traceback
from dataclasses import dataclass
from typing import Any, Callable

from qtpy import QtCore

from meshviz.core.errors import Cancelled, MeshvizError, one_line
from meshviz.core.progress import drain

POLL_MS = 40


@dataclass(frozen=True)
class Finished:
    """What a job delivers: its kind ("full" / "region"), request and payload."""

    kind: str
    request: Any
    payload: Any
    seconds: float


class MeshJob:
    """One meshing run on its own daemon thread (:meth:`start`)."""

    def __init__(self, generation: int, kind: str, request, make: Callable, finish: Callable | None,
                 out: queue.Queue):
        self.generation = generation
        self.kind = kind
        self.request = request
        self.make = make
        self.finish = finish
        self.out = out
        self.cancel_event = threading.Event()
        self.done = threading.Event()
        self.thread = threading.Thread(target=self.run, name=f"meshviz-mesh-{generation}", daemon=True)

    def start(self):
        self.thread.start()

    def run(self):
        gen, put = self.generation, self.out.put
        t0 = time.perf_counter()

        def forward(prog):
            if self.cancel_event.is_set():
                raise Cancelled("meshing cancelled")
            put((gen, "progress", prog))

        try:
            result = drain(self.make(self.cancel_event.is_set), forward)
            if self.cancel_event.is_set():
                raise Cancelled("meshing cancelled")
            payload = self.finish(result) if self.finish is not None else result
            put((gen, "finished", Finished(self.kind, self.request, payload, time.perf_counter() - t0)))
        except Cancelled:
            put((gen, "cancelled", None))
        except MeshvizError as exc:
            put((gen, "failed", f"{type(exc).__name__}: {one_line(exc)}"))
        except Exception as exc:  # a bug or a library failure: report, never kill the GUI
            put((gen, "failed", f"unexpected {type(exc).__name__}: {exc}\n"
                                + traceback.format_exc(limit=4)))
        finally:
            self.done.set()


class MeshRunner(QtCore.QObject):
    """Starts jobs, keeps the generation counter, forwards only current-generation messages."""

    progress = QtCore.Signal(object)
    finished = QtCore.Signal(object)  # Finished
    failed = QtCore.Signal(str)
    cancelled = QtCore.Signal()
    busy_changed = QtCore.Signal(bool)

    def __init__(self, parent=None, tiling=None):
        super().__init__(parent)
        #: :class:`meshviz.core.meshing.tiling.TilingParams` of full-domain jobs (None: the core's default).
        self.tiling = tiling
        self.generation = 0
        self.job: MeshJob | None = None
        self.messages: queue.Queue = queue.Queue()
        self.timer = QtCore.QTimer(self)
        self.timer.setInterval(POLL_MS)
        self.timer.timeout.connect(self.drain)
        self.stale_dropped = 0
        self._jobs: list[MeshJob] = []

    @property
    def busy(self) -> bool:
        return self.job is not None

    @property
    def request(self):
        """The request of the running job (None when idle)."""
        return None if self.job is None else self.job.request

    def start(self, kind: str, request, make: Callable, finish: Callable | None = None) -> int:
        """Start ``make(cancel)`` (a generator of Progress returning a result) on a new thread,
        cancelling the running job; returns the job's generation."""
        self._cancel(emit=False)
        self.generation += 1
        # A cancelled job's MMG2D child is killed within 0.5 s; the new one starts now.
        self.job = MeshJob(self.generation, kind, request, make, finish, self.messages)
        self._jobs = [j for j in self._jobs if not j.done.is_set()] + [self.job]
        self.job.start()
        self.timer.start()
        self.busy_changed.emit(True)
        return self.generation

    def cancel(self) -> None:
        """Ask the running job to stop; its late messages are then stale and dropped."""
        self._cancel(emit=True)

    def _cancel(self, emit: bool) -> None:
        if self.job is not None:
            self.job.cancel_event.set()
            self.job = None
            self.generation += 1
            self.busy_changed.emit(False)
            if emit:
                self.cancelled.emit()

    def alive(self) -> list[MeshJob]:
        """Jobs whose thread has not ended (cancelled ones included)."""
        return [j for j in self._jobs if not j.done.is_set()]

    def wait(self, msecs: int = 60_000) -> bool:
        """Join every job thread (cancelled ones too); True when all ended in time."""
        end = time.monotonic() + msecs / 1e3
        for j in list(self._jobs):
            j.thread.join(max(0.0, end - time.monotonic()))
        self.drain()
        return all(j.done.is_set() for j in self._jobs)

    def drain(self) -> None:
        """Handle the queued messages (GUI thread)."""
        while True:
            try:
                gen, kind, payload = self.messages.get_nowait()
            except queue.Empty:
                break
            if gen != self.generation:
                self.stale_dropped += 1
                continue
            if kind == "progress":
                self.progress.emit(payload)
                continue
            self.job = None
            self.busy_changed.emit(False)
            if kind == "finished":
                self.finished.emit(payload)
            elif kind == "failed":
                self.failed.emit(payload)
            else:
                self.cancelled.emit()
        if all(j.done.is_set() for j in self._jobs) and self.messages.empty():
            self.timer.stop()
