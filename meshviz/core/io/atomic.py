"""Write-to-temp-then-rename, so a failed or interrupted write never leaves a half-written file,
for one file (:func:`atomic_path`) or a set of them (:func:`staged_directory`)."""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import threading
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
    # not mkstemp: its mode 0600 would replace the umask's permissions of a file written directly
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


#: Prefix of the private directories :func:`staged_directory` writes into.
STAGE_PREFIX = ".meshviz-"
BACKUP_PREFIX = ".old-"  #: the old version of a replaced file, kept in the stage until all are in


@contextmanager
def staged_directory(out: str | os.PathLike) -> Iterator[Path]:
    """Yield a private directory inside ``out``; on success move every file in it into ``out``.

    A set of output files (mesh.nc, mesh.msh, ..., report.json) is written into the directory
    and renamed into ``out`` together at the end, so a failure or an interrupt at any moment
    leaves ``out`` as it was: the directory is removed on the way out, whatever happens
    (further Ctrl-C are ignored while it is cleaned up). A directory left by a process that was
    killed outright (SIGKILL, power loss) is removed by the next call on the same ``out``: its
    name holds the writer's process id.

    Raises
    ------
    WriteError
        Naming the file in ``out`` (never the private directory).
    """
    out = Path(out)
    remove_stale_stages(out)
    stage = out / f"{STAGE_PREFIX}{os.getpid()}-{secrets.token_hex(4)}"
    try:
        stage.mkdir()
    except OSError as exc:
        raise WriteError(f"cannot write to {out}: {exc.strerror or one_line(exc)}") from None
    try:
        yield stage
        with _interrupts_held():
            _move_all(stage, out)
    except WriteError as exc:
        raise WriteError(str(exc).replace(str(stage) + os.sep, str(out) + os.sep)) from exc
    except OSError as exc:
        raise WriteError(f"cannot write to {out}: {exc.strerror or one_line(exc)}") from exc
    finally:
        with _interrupts_held():
            shutil.rmtree(stage, ignore_errors=True)


def remove_stale_stages(out: Path) -> list[Path]:
    """Remove the private directories of writers that no longer run; returns them."""
    removed = []
    try:
        entries = list(out.iterdir())
    except OSError:
        return removed
    for p in entries:
        if not (p.name.startswith(STAGE_PREFIX) and p.is_dir()):
            continue
        pid = p.name[len(STAGE_PREFIX):].split("-", 1)[0]
        if pid.isdigit() and _alive(int(pid)):
            continue  # another meshviz is writing there right now
        shutil.rmtree(p, ignore_errors=True)
        removed.append(p)
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # exists, owned by someone else
    return True


def _move_all(stage: Path, out: Path) -> None:
    """Rename every file of ``stage`` into ``out``; undo the renames done if one fails.

    A file of ``out`` about to be replaced is first hard-linked (or copied) into ``stage``, so
    the undo puts the old version back instead of deleting it; each rename stays atomic for
    readers of ``out``. The backups go with ``stage``.
    """
    moved = []  # (dst, backup or None)
    try:
        for src in sorted(p for p in stage.iterdir() if not p.name.startswith(BACKUP_PREFIX)):
            dst = out / src.name
            backup = None
            if dst.exists():
                backup = stage / (BACKUP_PREFIX + src.name)
                try:
                    os.link(dst, backup)
                except OSError:
                    shutil.copy2(dst, backup)
            os.replace(src, dst)
            moved.append((dst, backup))
    except BaseException:
        for dst, backup in reversed(moved):
            try:
                if backup is None:
                    dst.unlink()
                else:
                    os.replace(backup, dst)
            except OSError:
                pass
        raise


@contextmanager
def _interrupts_held() -> Iterator[None]:
    """Ignore SIGINT and hold SIGTERM / SIGHUP for the duration (main thread only): the
    renames and the clean-up must not be cut short. A held SIGTERM or SIGHUP is delivered
    when the block ends."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM, signal.SIGHUP})
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
