"""Latest-wins background computations for the GUI: a worker computes arrays, the GUI renders.

A :class:`TaskRunner` runs plain functions on daemon threads, one *channel* at a time per
function family ("metric", "lod:beta", "ellipses", …). Within a channel only the newest request
matters: a request made while another runs waits as *pending* (replacing any older pending one),
and results of superseded requests are dropped, so a slider burst costs one computation per
finished result, not one per event. Results reach the GUI thread through a :class:`queue.Queue`
drained by a QTimer, the same pattern as :mod:`meshviz.ui.workers.meshrunner` (cross-thread Qt signals
carrying Python objects crashed PySide6 6.12); callbacks run on the GUI thread only.

A task function receives ``post(value)`` as its first argument to deliver intermediate results
(a coarse preview before the refinement); its return value is the final result.
"""

from __future__ import annotations

import queue
import threading
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from qtpy import QtCore

from meshviz.core.errors import MeshvizError, one_line

POLL_MS = 15


@dataclass
class _Request:
    channel: str
    generation: int
    fn: Callable
    args: tuple
    on_done: Callable[[Any], None] | None
    on_partial: Callable[[Any], None] | None
    on_error: Callable[[str], None] | None
    cancel: threading.Event = field(default_factory=threading.Event)


class TaskRunner(QtCore.QObject):
    """Run functions off the GUI thread; deliver only the newest result of each channel."""

    def __init__(self, parent=None):
        super().__init__(parent)
        self.messages: queue.Queue = queue.Queue()
        self.generation: dict[str, int] = {}
        self.running: dict[str, _Request] = {}
        self.pending: dict[str, _Request] = {}
        self.threads: list[threading.Thread] = []
        self.dropped = 0
        self.completed = 0
        self.timer = QtCore.QTimer(self)
        self.timer.setInterval(POLL_MS)
        self.timer.timeout.connect(self.drain)

    # -- API ---------------------------------------------------------------------------------------
    def submit(self, channel: str, fn: Callable, *args, on_done=None, on_partial=None,
               on_error=None) -> int:
        """Request ``fn(post, *args)`` on ``channel``; returns the request's generation.

        The callbacks run on the GUI thread, and only for the newest request of the channel.
        """
        gen = self.generation.get(channel, 0) + 1
        self.generation[channel] = gen
        req = _Request(channel, gen, fn, args, on_done, on_partial, on_error)
        if channel in self.running:
            self.running[channel].cancel.set()  # a cooperative hint; its result is stale anyway
            self.pending[channel] = req
        else:
            self._start(req)
        self.timer.start()
        return gen

    def cancel(self, channel: str | None = None) -> None:
        """Forget the current and pending requests of ``channel`` (all channels when None)."""
        for ch in [channel] if channel is not None else list(self.generation):
            self.generation[ch] = self.generation.get(ch, 0) + 1
            self.pending.pop(ch, None)
            if ch in self.running:
                self.running[ch].cancel.set()

    def busy(self, channel: str | None = None) -> bool:
        """True while ``channel`` (any channel when None) has a running or pending request."""
        if channel is None:
            return bool(self.running or self.pending)
        return channel in self.running or channel in self.pending

    def wait(self, timeout_s: float = 30.0) -> bool:
        """Process results until nothing is running or pending (tests, headless export)."""
        import time

        from qtpy import QtWidgets

        app = QtWidgets.QApplication.instance()
        end = time.monotonic() + timeout_s
        while self.busy() or not self.messages.empty():
            self.drain()
            if app is not None:
                app.processEvents(QtCore.QEventLoop.AllEvents, 10)
            if time.monotonic() > end:
                return False
            time.sleep(0.002)
        self.drain()
        return True

    # -- internals ---------------------------------------------------------------------------------
    def _start(self, req: _Request) -> None:
        self.running[req.channel] = req
        t = threading.Thread(target=self._run, args=(req,), daemon=True,
                             name=f"meshviz-task-{req.channel}")
        self.threads = [x for x in self.threads if x.is_alive()] + [t]
        t.start()

    def _run(self, req: _Request) -> None:
        put = self.messages.put

        def post(value):
            put((req, "partial", value))

        try:
            put((req, "done", req.fn(post, *req.args)))
        except MeshvizError as exc:
            put((req, "error", f"{type(exc).__name__}: {one_line(exc)}"))
        except Exception as exc:  # a bug or a library failure: report, never kill the GUI
            put((req, "error", f"unexpected {type(exc).__name__}: {exc}\n"
                               + traceback.format_exc(limit=4)))

    def drain(self) -> None:
        """Deliver queued results of current requests (GUI thread)."""
        while True:
            try:
                req, kind, value = self.messages.get_nowait()
            except queue.Empty:
                break
            ch = req.channel
            if kind != "partial" and self.running.get(ch) is req:
                del self.running[ch]
                nxt = self.pending.pop(ch, None)
                if nxt is not None:
                    self._start(nxt)
            if req.generation != self.generation.get(ch):
                self.dropped += 1
                continue
            cb = {"partial": req.on_partial, "done": req.on_done, "error": req.on_error}[kind]
            if kind == "done":
                self.completed += 1
            if cb is not None:
                cb(value)
        if not self.running and not self.pending and self.messages.empty():
            self.timer.stop()
