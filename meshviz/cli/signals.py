"""Ctrl-C, SIGTERM and SIGHUP stop a run the same way: raised once in the main thread, so that
every clean-up path runs, then ignored. Standard library only, so that the handlers are in
place before the slow imports of numpy, netCDF4 or mmgpy start.
"""

from __future__ import annotations

import signal
import threading


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread as Ctrl-C is, so that the same clean-up
    runs (MMG2D children killed, writer processes stopped, the private output directory and
    the lock removed). A KeyboardInterrupt, so every ``except BaseException`` clean-up path
    and nothing that catches ``Exception`` sees it.

    Attributes
    ----------
    signum : int
        The signal; the command exits with ``128 + signum`` (143 SIGTERM, 129 SIGHUP), as a
        shell reports a process killed by it.
    """

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def words(self) -> str:
        return {signal.SIGTERM: "terminated (SIGTERM)",
                signal.SIGHUP: "hung up (SIGHUP)"}.get(self.signum, f"signal {self.signum}")


#: The signals that stop a run like Ctrl-C does.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _stop(signum, frame):
    # one stop is enough: a repeated one (the process group's SIGINT) must not cut the clean-up short
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Terminated(signum)


def interrupt_once() -> None:
    """Make Ctrl-C, SIGTERM and SIGHUP raise once (KeyboardInterrupt, :class:`Terminated`),
    then be ignored for the rest of the process.

    A terminal sends SIGINT to the whole process group, and a user may press Ctrl-C again
    while meshviz cleans up: a second KeyboardInterrupt raised inside the clean-up (stopping
    the writer processes, removing the private output directory) or at interpreter shut-down
    would leave files behind or print a traceback. One interrupt is enough to stop.
    Main thread only (a no-op elsewhere).
    """
    if threading.current_thread() is not threading.main_thread():
        return
    for s in STOP_SIGNALS:
        signal.signal(s, _stop)


def catch_termination():
    """SIGTERM and SIGHUP raise :class:`Terminated` (once) from now on; returns the previous
    handlers for :func:`restore_handlers` (None off the main thread). SIGINT keeps Python's
    own KeyboardInterrupt until :func:`interrupt_once`."""
    if threading.current_thread() is not threading.main_thread():
        return None
    previous = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    for s in previous:
        signal.signal(s, _stop)
    return previous


def restore_handlers(previous) -> None:
    """Put back handlers saved by :func:`catch_termination` (SIGINT: Python's default)."""
    if previous is None or threading.current_thread() is not threading.main_thread():
        return
    for s, handler in previous.items():
        signal.signal(s, handler if handler is not None else signal.SIG_DFL)
    if signal.getsignal(signal.SIGINT) in (_stop, signal.SIG_IGN):
        signal.signal(signal.SIGINT, signal.default_int_handler)
