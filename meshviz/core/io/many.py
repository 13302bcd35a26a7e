"""Write one mesh in several formats at once, the formats shared among a few processes.

Each file costs seconds of CPU at the fine size (zlib in HDF5, zlib in the VTU writer, text
formatting; docs/performance.md), bound to one core each. On Linux the writers run in
forked child processes (:func:`meshviz.core.executor.fork_map`), which see the mesh and its data
without copying them, so the files are written in about the time of the largest one per core.
Elsewhere, or for a single format, they are written one after the other in this process.

Interrupts: each child runs in its own process group with SIGINT ignored, so only the caller
sees Ctrl-C, SIGTERM or SIGHUP (from a terminal or sent to the whole group); when the caller is
interrupted, terminated or a writer fails, the children are killed and reaped before the error
propagates, so the caller can remove the directory with nothing still writing into it. If the
caller dies outright (SIGKILL), Linux kills the children with it (``PR_SET_PDEATHSIG``): none
goes on writing, none prints a traceback. (Not a ``multiprocessing.Pool``: a SIGTERM to the
whole group can kill a worker holding the pool's queue lock, and ``Pool.terminate`` then waits
for it forever; CHANGELOG.md.)
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

#: Relative cost of each format at equal size, so that the formats dealt to the processes
#: longest first finish together (docs/performance.md, "Constants and the measurements behind them").
_COST = {"nc": 8, "vtu": 6, "msh": 5, "fort14": 5, "gr3": 5, "ll": 5, "2dm": 5, "msh-bin": 1,
         "dflowfm": 6, "mike": 4, "telemac": 1, "cli": 1, "fvcom": 4, "fvcom-dep": 2,
         "fvcom-obc": 1, "pli": 1}
#: The text formats print the same columns (node numbers, x / y or lon/lat, depths, the
#: triangles), so they go to one process, in this order: each shares most with the one before.
_TEXT = ("fort14", "ll", "gr3", "fvcom", "fvcom-dep", "2dm", "mike", "msh", "msh-bin")
_FAMILY = {name: "text" for name in _TEXT}


def write_many(directory: str | os.PathLike, outputs, formats, *, workers: int | None = None,
               min_depth: float | None = None, on_tick=None) -> dict[str, Path]:
    """Write ``outputs`` in each of ``formats`` (names of :data:`meshviz.core.io.FORMATS`) into
    ``directory``, under each format's file name.

    ``outputs`` has the attributes ``mesh``, ``node_data``, ``face_data`` and ``attrs`` (a
    :class:`meshviz.core.outputs.Outputs`), the arguments of :func:`meshviz.core.io.write_mesh`,
    as is ``min_depth``; ``workers`` caps the processes (default: the environment variable
    ``MESHVIZ_WRITERS``, else the CPU count; 1 writes in this process). ``on_tick(seconds)`` is
    called every 0.5 s while child processes write (a heartbeat). Returns ``{format name:
    path}`` in the order of ``formats``.

    Raises
    ------
    WriteError
        The first failure of a writer (the others are stopped).
    """
    from meshviz.core.io import FORMATS

    directory = Path(directory)
    paths = {name: directory / FORMATS[name].filename for name in formats}
    mesh = outputs.mesh
    kwargs = {"node_data": outputs.node_data, "face_data": outputs.face_data,
              "attrs": outputs.attrs, "min_depth": min_depth}
    workers = workers or int(os.environ.get("MESHVIZ_WRITERS", 0)) or os.cpu_count() or 1
    n = min(len(paths), workers)
    if n <= 1 or sys.platform != "linux":
        for name, path in paths.items():
            _write(name, path, mesh, kwargs)
        return paths
    from meshviz.core.executor import fork_map

    # families longest first to the least loaded process: one family's columns are formatted once
    queues: list[list[str]] = [[] for _ in range(n)]
    load = [0.0] * n
    families: dict[str, list[str]] = {}
    for name in sorted(paths, key=lambda x: _TEXT.index(x) if x in _TEXT else -1):
        families.setdefault(_FAMILY.get(name, name), []).append(name)
    for names in sorted(families.values(), key=lambda ns: -sum(_COST.get(x, 5) for x in ns)):
        i = min(range(n), key=load.__getitem__)
        queues[i].extend(names)
        load[i] += sum(_COST.get(x, 5) for x in names)
    queues = [q for q in queues if q]
    gen = fork_map(_write_queue, [([(name, paths[name]) for name in q], mesh, kwargs) for q in queues])
    while True:
        try:
            tick = next(gen)
        except StopIteration:
            return paths
        if on_tick is not None:
            on_tick(tick.seconds)


def _write_queue(jobs, mesh, kwargs) -> None:
    """In a child: write each (format, path) of ``jobs`` in turn."""
    # the caller decides about SIGHUP and SIGTERM (fork_map's children leave SIGINT ignored)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    for name, path in jobs:
        _write(name, path, mesh, kwargs)


def _write(name: str, path: Path, mesh, kwargs) -> None:
    import meshviz.core.io as io  # looked up at call time (tests may patch write_mesh)

    io.write_mesh(path, mesh, fmt=name, **kwargs)
