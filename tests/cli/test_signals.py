"""Ctrl-C, SIGTERM and SIGHUP stop a run once (meshviz.cli.signals), checked with real signals
sent to this process: the first raises in the main thread, later ones are ignored, and the
handlers are put back afterwards."""

from __future__ import annotations

import os
import signal

import pytest

from meshviz.cli.signals import Terminated, catch_termination, interrupt_once, restore_handlers


@pytest.fixture
def handlers():
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
    yield
    for s, h in saved.items():
        signal.signal(s, h)


@pytest.mark.parametrize("sig, code, words", [(signal.SIGTERM, 143, "terminated (SIGTERM)"),
                                              (signal.SIGHUP, 129, "hung up (SIGHUP)")])
def test_termination_is_raised_once_as_an_interrupt(handlers, sig, code, words):
    previous = catch_termination()
    with pytest.raises(Terminated) as info:
        os.kill(os.getpid(), sig)
        signal.sigtimedwait([], 0)  # give the handler its bytecode boundary
    assert isinstance(info.value, KeyboardInterrupt)
    assert info.value.signum == sig and info.value.exit_code == code and info.value.words == words
    # once is enough: the next stop signals are ignored
    for s in (signal.SIGTERM, signal.SIGHUP, signal.SIGINT):
        assert signal.getsignal(s) == signal.SIG_IGN
        os.kill(os.getpid(), s)
    restore_handlers(previous)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert signal.getsignal(signal.SIGTERM) == previous[signal.SIGTERM]


def test_ctrl_c_after_interrupt_once_is_a_keyboard_interrupt_then_ignored(handlers):
    interrupt_once()
    with pytest.raises(KeyboardInterrupt) as info:
        os.kill(os.getpid(), signal.SIGINT)
        signal.sigtimedwait([], 0)
    assert not isinstance(info.value, Terminated)
    os.kill(os.getpid(), signal.SIGINT)  # ignored now: nothing raised
    assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
