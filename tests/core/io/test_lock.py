"""One writer per output directory (meshviz.core.io.lock): an exclusive flock, checked with the
kernel's own view of it (``fcntl.flock`` from another open file) and with a second process."""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys

import pytest

from meshviz.core.errors import WriteError
from meshviz.core.io.lock import LOCK_NAME, output_lock
from tests.machine import scaled


def _kernel_says_locked(path) -> bool:
    """Whether another open file description can take the lock (what a second run would try)."""
    fd = os.open(path, os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)  # even a shared lock is refused
    except BlockingIOError:
        return True
    else:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return False
    finally:
        os.close(fd)


def test_the_lock_is_exclusive_names_its_owner_and_goes_with_the_run(tmp_path):
    with output_lock(tmp_path) as path:
        assert path == tmp_path / LOCK_NAME
        assert path.read_text() == f"{os.getpid()}\n"
        assert _kernel_says_locked(path)
        with pytest.raises(WriteError, match=rf"--out {tmp_path} is being written by another meshviz "
                                             rf"run \(pid {os.getpid()}\): wait for it to finish"):
            with output_lock(tmp_path):
                pass
        assert path.exists()  # the refused second attempt did not remove the holder's file
    assert list(tmp_path.iterdir()) == []


def test_a_lock_left_by_a_dead_run_is_taken_over(tmp_path):
    # a process that takes the lock and dies without cleaning up (os._exit)
    code = ("import os, sys; from meshviz.core.io.lock import output_lock\n"
            "cm = output_lock(sys.argv[1]); cm.__enter__(); os._exit(0)")
    subprocess.run([sys.executable, "-c", code, str(tmp_path)], check=True, timeout=scaled(120))
    left = (tmp_path / LOCK_NAME).read_text()
    assert left.strip().isdigit() and int(left) != os.getpid()
    assert not _kernel_says_locked(tmp_path / LOCK_NAME)  # the kernel dropped it with the process
    with output_lock(tmp_path) as path:
        assert path.read_text() == f"{os.getpid()}\n"
    assert list(tmp_path.iterdir()) == []


def test_the_lock_file_holds_the_owner_alone(tmp_path):
    (tmp_path / LOCK_NAME).write_text("999999999999\nleft by something else\n")
    with output_lock(tmp_path) as path:
        assert path.read_text() == f"{os.getpid()}\n"


def test_a_directory_that_cannot_hold_the_lock_is_one_error(tmp_path):
    with pytest.raises(WriteError, match=f"cannot write to --where {tmp_path / 'missing'}"):
        with output_lock(tmp_path / "missing", flag="--where"):
            pass
