"""Write-to-temp-then-rename, so a failed write never leaves a half-written output file."""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from meshviz.core.errors import MeshvizError, WriteError, one_line


@contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; move it onto ``path`` only on success.

    The temporary file is ``.<name>.<random hex>.tmp`` in the directory of ``path`` (same file
    system, so the final :func:`os.replace` is atomic and an existing ``path`` is either kept
    intact or fully replaced). The caller creates the file at the yielded path; it is flushed to
    disk and renamed when the ``with`` block exits normally, and deleted when it raises.

    Parameters
    ----------
    path : str or os.PathLike
        Final output path.

    Yields
    ------
    pathlib.Path
        Temporary path to write to (does not exist yet).

    Raises
    ------
    WriteError
        The directory of ``path`` does not exist, ``path`` is a directory, or writing or renaming
        failed (the message names ``path``, not the temporary file).
        Any other :class:`Exception` is also turned into a :class:`WriteError` (chained), except
        :class:`~meshviz.core.errors.MeshvizError` subclasses and non-``Exception`` exceptions
        (``KeyboardInterrupt``), which propagate unchanged after the clean-up.
    """
    path = Path(path)
    parent = path.parent
    if not parent.is_dir():
        raise WriteError(f"cannot write {path}: directory {parent} does not exist")
    if path.is_dir():
        raise WriteError(f"cannot write {path}: it is a directory")
    # Not mkstemp: it creates the file with mode 0600, and the output should get the usual
    # umask-derived permissions of a file the writer creates itself.
    tmp = parent / f".{path.name}.{secrets.token_hex(6)}.tmp"
    try:
        yield tmp
        _fsync(tmp)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass  # nothing better to do; the original error is the one worth reporting
        if isinstance(exc, OSError):
            raise WriteError(f"cannot write {path}: {exc.strerror or one_line(exc)}") from exc
        if isinstance(exc, Exception) and not isinstance(exc, MeshvizError):
            # e.g. netCDF4 RuntimeError, encoding errors: callers only need to handle WriteError.
            msg = f"{type(exc).__name__}: {one_line(exc)}"
            raise WriteError(f"cannot write {path}: {msg}") from exc
        raise  # WriteError, Cancelled and other MeshvizErrors, KeyboardInterrupt, SystemExit


def _fsync(path: Path) -> None:
    """Flush ``path`` to disk so the rename cannot expose an empty file after a crash."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
