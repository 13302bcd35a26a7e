"""One writer per output directory: an advisory lock on ``--out``, held for the whole run.

Two runs writing into one directory at once would leave the files of whichever finished last,
and the other run's report would list them as its own. :func:`output_lock` takes an exclusive
``flock`` on a lock file inside the directory (``.meshviz.lock``, holding the owner's process
id) and refuses, naming that process, when another run holds it. The kernel drops a ``flock``
when its process ends in any way (SIGKILL included), so a lock file left by a killed run is
stale by construction: the next run finds it unlocked, takes it over and says so in no message
at all. The file is removed when the run ends, so nothing of the lock stays in the directory.
"""

from __future__ import annotations

import errno
import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from meshviz.core.errors import WriteError, one_line

#: The lock file's name inside the output directory.
LOCK_NAME = ".meshviz.lock"


@contextmanager
def output_lock(out: str | os.PathLike, flag: str = "--out") -> Iterator[Path]:
    """Hold the lock of directory ``out`` (which must exist) for the ``with`` block.

    Raises
    ------
    WriteError
        Another process holds it ("``--out DIR`` is being written by another meshviz run
        (pid N)"), or the lock file cannot be created.
    """
    path = Path(out) / LOCK_NAME
    fd = _acquire(path, Path(out), flag)
    try:
        yield path
    finally:
        # unlink first: a run waiting on this inode sees it gone and retries, not locking another inode
        try:
            os.unlink(path)
        except OSError:
            pass
        os.close(fd)


def _acquire(path: Path, out: Path, flag: str) -> int:
    for _ in range(100):  # a lock file replaced between open() and flock() means: again
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise WriteError(f"cannot write to {flag} {out}: "
                             f"{exc.strerror or one_line(exc)}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            owner = _read_pid(fd)
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                who = f" (pid {owner})" if owner else ""
                raise WriteError(f"{flag} {out} is being written by another meshviz run{who}: "
                                 "wait for it to finish, or choose another directory") from None
            raise WriteError(f"cannot lock {flag} {out}: {exc.strerror or one_line(exc)}") \
                from None
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(fd)
            continue
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        return fd
    raise WriteError(f"cannot lock {flag} {out}: its lock file keeps changing")


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None
