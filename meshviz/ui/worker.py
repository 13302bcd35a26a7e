"""Background meshing: a QRunnable consuming :func:`meshviz.core.pipeline.iter_run`.

The job runs on a QThreadPool thread and only emits signals (queued to the GUI thread, where
all rendering happens). Each job carries a generation number; :class:`MeshRunner` bumps it on
every new request and cancels the running job (``cancel`` is polled by the core between passes),
and results of an older generation are dropped, so a stale mesh is never shown.
"""

from __future__ import annotations

import threading
import traceback

from qtpy import QtCore

from meshviz.core.errors import Cancelled, MeshvizError
from meshviz.core.pipeline import iter_run


class JobSignals(QtCore.QObject):
    progress = QtCore.Signal(int, object)   # generation, Progress
    finished = QtCore.Signal(int, object)   # generation, RunResult
    failed = QtCore.Signal(int, str)        # generation, message
    cancelled = QtCore.Signal(int)


class MeshJob(QtCore.QRunnable):
    def __init__(self, generation: int, prepared, params, signals: JobSignals):
        super().__init__()
        self.setAutoDelete(True)
        self.generation = generation
        self.prepared = prepared
        self.params = params
        self.signals = signals
        self.cancel_event = threading.Event()
        self.done = threading.Event()

    def run(self):
        gen = self.generation
        try:
            it = iter_run(self.prepared, self.params, cancel=self.cancel_event.is_set)
            while True:
                try:
                    prog = next(it)
                except StopIteration as stop:
                    result = stop.value
                    break
                if self.cancel_event.is_set():
                    raise Cancelled("meshing cancelled")
                self.signals.progress.emit(gen, prog)
            if self.cancel_event.is_set():
                raise Cancelled("meshing cancelled")
            self.signals.finished.emit(gen, result)
        except Cancelled:
            self.signals.cancelled.emit(gen)
        except MeshvizError as exc:
            self.signals.failed.emit(gen, f"{type(exc).__name__}: {exc}")
        except Exception as exc:  # a bug or a library failure: report, never kill the GUI
            self.signals.failed.emit(gen, f"unexpected {type(exc).__name__}: {exc}\n"
                                          + traceback.format_exc(limit=4))
        finally:
            self.done.set()


class MeshRunner(QtCore.QObject):
    """Starts jobs, keeps the generation counter, forwards only current-generation signals."""

    progress = QtCore.Signal(object)
    finished = QtCore.Signal(object)
    failed = QtCore.Signal(str)
    cancelled = QtCore.Signal()
    busy_changed = QtCore.Signal(bool)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.pool = QtCore.QThreadPool(self)
        self.pool.setMaxThreadCount(1)  # one mesh at a time; a cancelled one ends within a pass
        self.generation = 0
        self.job: MeshJob | None = None
        self.signals = JobSignals(self)
        self.signals.progress.connect(self._on_progress)
        self.signals.finished.connect(self._on_finished)
        self.signals.failed.connect(self._on_failed)
        self.signals.cancelled.connect(self._on_cancelled)
        self.stale_dropped = 0

    @property
    def busy(self) -> bool:
        return self.job is not None

    def start(self, prepared, params) -> int:
        self.cancel()
        self.generation += 1
        self.job = MeshJob(self.generation, prepared, params, self.signals)
        self.pool.start(self.job)
        self.busy_changed.emit(True)
        return self.generation

    def cancel(self) -> None:
        """Ask the running job to stop; its late signals are then stale and dropped."""
        if self.job is not None:
            self.job.cancel_event.set()
            self.job = None
            self.generation += 1
            self.busy_changed.emit(False)
            self.cancelled.emit()

    def wait(self, msecs: int = 60_000) -> bool:
        return self.pool.waitForDone(msecs)

    def _current(self, gen: int) -> bool:
        if gen != self.generation:
            self.stale_dropped += 1
            return False
        return True

    def _on_progress(self, gen, prog):
        if self._current(gen):
            self.progress.emit(prog)

    def _on_finished(self, gen, result):
        if self._current(gen):
            self.job = None
            self.busy_changed.emit(False)
            self.finished.emit(result)

    def _on_failed(self, gen, msg):
        if self._current(gen):
            self.job = None
            self.busy_changed.emit(False)
            self.failed.emit(msg)

    def _on_cancelled(self, gen):
        # cancel() already reported it; a job cancelled by the core for its own reasons:
        if gen == self.generation and self.job is not None:
            self.job = None
            self.busy_changed.emit(False)
            self.cancelled.emit()
