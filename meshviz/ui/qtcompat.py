"""Work around a PySide6 6.12.0 bug on Python < 3.12: every Qt call returning ``void``
(``QLabel.setText``, ``QTimer.stop``, ``processEvents`` …) returns ``None`` without taking a
reference, so ``None``'s reference count falls by one per call and the interpreter aborts with
"Fatal Python error: none_dealloc: deallocating None" after a few thousand calls (seconds of GUI
use). Python 3.12+ makes ``None`` immortal, so only older interpreters are affected.

:func:`apply` measures the leak once and, if present, adds 2⁴⁰ to ``None``'s reference count
(``None`` is never freed anyway, so the count only has to stay positive). The proper fix is a
PySide6 without the bug (pin ``PySide6-Essentials != 6.12.0``) or Python ≥ 3.12.
"""

from __future__ import annotations

import ctypes
import sys

_applied = False


def leaks_none() -> bool:
    """True when a void Qt call drops None's reference count."""
    from qtpy import QtCore

    t = QtCore.QTimer()
    before = sys.getrefcount(None)
    for _ in range(50):
        t.stop()
    return sys.getrefcount(None) < before - 25


def apply() -> bool:
    """Apply the workaround if needed; returns True when it was applied (once per process)."""
    global _applied
    if _applied or sys.version_info >= (3, 12) or sys.implementation.name != "cpython":
        return _applied
    if leaks_none():
        ctypes.c_ssize_t.from_address(id(None)).value += 1 << 40
        _applied = True
    return _applied


apply()
