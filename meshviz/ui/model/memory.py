"""Give the memory of dropped meshes back to the system (glibc only; elsewhere nothing is done).

Every remesh builds its arrays (the mesh, its gauges, the map geometry, the metric on the grid)
on worker threads and drops the previous ones. glibc keeps freed blocks in per-thread arenas,
and after each large free it raises its mmap threshold so that later arrays of that size come
from those arenas too; the window's resident memory then grows with the number of remeshes
although the live data do not. :func:`tune` fixes the threshold (large arrays are mapped and
unmapped whole) and caps the arenas; :func:`trim` returns the free top of the heaps after a
mesh lands. Measured in ``benchmarks/bench_gui.py`` (RSS after the live-remesh steps).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

#: mallopt parameters (malloc.h).
M_MMAP_THRESHOLD, M_ARENA_MAX = -3, -8
#: Arrays from this size on are mapped on their own (numpy's big per-edge arrays of a mesh).
MMAP_THRESHOLD = 256 * 1024
#: Arenas at most: the GUI thread, the mesh job and a few tasks.
ARENAS = 4

_libc = None


def _glibc():
    global _libc
    if _libc is None:
        _libc = False
        if sys.platform.startswith("linux"):
            try:
                lib = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
                lib.mallopt  # noqa: B018
                lib.malloc_trim  # noqa: B018
                _libc = lib
            except (OSError, AttributeError):
                pass
    return _libc or None


def tune() -> bool:
    """Fix glibc's mmap threshold and cap its arenas (once per process); False elsewhere."""
    lib = _glibc()
    if lib is None:
        return False
    return bool(lib.mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(lib.mallopt(M_ARENA_MAX, ARENAS))


def trim() -> None:
    """Return the free memory at the top of glibc's heaps to the system."""
    lib = _glibc()
    if lib is not None:
        lib.malloc_trim(0)
