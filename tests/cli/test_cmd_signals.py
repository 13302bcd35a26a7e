"""Signals and shared output folders (issue 18, items 3 and 4): SIGTERM and SIGHUP stop a run
as Ctrl-C does, a killed run leaves no process writing, one run per --out at a time."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from meshviz.cli import main
from tests.machine import scaled

psutil = pytest.importorskip("psutil")
ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--bbox", "-8", "-4", "55", "58"]


def _env(**extra):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def _wait_for(predicate, what: str, seconds: float = 300.0):
    end = time.monotonic() + scaled(seconds)
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError(f"gave up waiting for {what}")
        time.sleep(0.02)


# A hook inside mesh.msh's writer: signal the meshviz process (or its whole process group, as
# a terminal does) half-way through the file, from whichever process writes it (a writer child
# with MESHVIZ_WRITERS=2; writer children run in process groups of their own).
SIGNAL_DURING_WRITE = """
import os, signal, sys
import meshviz.core.io.msh as msh
real = msh.write_rows
main_pid = os.getpid()
def write_rows(f, columns):
    real(f, columns)
    sig = getattr(signal, os.environ["SIG"])
    if os.environ["TO"] == "group":
        os.killpg(os.getpgid(main_pid), sig)
    else:
        os.kill(main_pid, sig)
msh.write_rows = write_rows
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig, code, words", [("SIGTERM", 143, "terminated (SIGTERM)"),
                                              ("SIGHUP", 129, "hung up (SIGHUP)")])
@pytest.mark.parametrize("to, workers", [("process", "1"), ("process", "2"), ("group", "2")])
def test_sigterm_and_sighup_during_writing_leave_nothing(tmp_path, sig, code, words, to, workers):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    proc = subprocess.run([sys.executable, "-c", SIGNAL_DURING_WRITE, "mesh", *SMALL, "--quiet",
                           "--out", str(out)], start_new_session=True, capture_output=True,
                          text=True, env=_env(SIG=sig, TO=to, MESHVIZ_WRITERS=workers),
                          timeout=scaled(300))
    assert proc.returncode == code, proc.stderr
    assert proc.stderr == f"meshviz: {words}\n" and proc.stdout == ""
    # no mesh.*, no .meshviz-* stage, no .meshviz.lock
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


# SIGTERM sent by the meshviz process to itself while it forks its n-th MMG2D child, from a
# fork hook: where a Python signal handler would raise into Python's fork hooks, which ignore
# exceptions ("Exception ignored in ..."), so the run went on to the end (exit 0).
SIGNAL_DURING_FORK = """
import os, signal, sys
count = [0]
def after_fork_in_parent():
    count[0] += 1
    if count[0] == int(os.environ["NTH"]):
        os.kill(os.getpid(), signal.SIGTERM)
os.register_at_fork(after_in_parent=after_fork_in_parent)
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _stop_children(kids):
    for k in kids:  # the MMG2D child of that moment, and any other
        _wait_for(lambda: not k.is_running() or k.status() == psutil.STATUS_ZOMBIE,
                  f"child {k.pid} to stop", 30)


#: A progress line of ``meshviz mesh`` on a stderr that is not a terminal (cli/common.py).
PROGRESS = re.compile(r"meshviz: (?!error:|warning:|terminated|interrupted|hung up)\S+ +.* \d+\.\d s(  .*)?\n")


@pytest.mark.parametrize("to", ["process", "group"])
def test_sigterm_during_meshing_stops_mmg2d_too(tmp_path, to):
    """SIGTERM while MMG2D runs in its child: one line, 143, no child left, no --out left."""
    out = tmp_path / "new"
    p = subprocess.Popen([sys.executable, "-m", "meshviz", "mesh", *SMALL, "--out", str(out)],
                         stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=_env(),
                         start_new_session=True)
    seen = []
    for line in p.stderr:
        seen.append(line)
        if "pass 1/" in line:
            break
    kids = psutil.Process(p.pid).children(recursive=True)
    if to == "group":
        os.killpg(p.pid, signal.SIGTERM)
    else:
        os.kill(p.pid, signal.SIGTERM)
    rest = p.stderr.read()
    assert p.wait(timeout=scaled(120)) == 143, "".join(seen) + rest
    # Progress lines already on their way when the signal arrives may come first (the run does
    # not stop between the line the test read and the signal); the message is the last line,
    # and nothing else is printed: no traceback, no line after it.
    *before, last = rest.splitlines(keepends=True)
    assert last == "meshviz: terminated (SIGTERM)\n", rest
    assert all(PROGRESS.match(line) for line in before), rest
    assert p.stdout.read() == ""
    assert not out.exists()
    _stop_children(kids)


@pytest.mark.parametrize("nth", [1, 3])
def test_sigterm_while_forking_an_mmg2d_child_is_not_lost(tmp_path, nth):
    out = tmp_path / "new"
    proc = subprocess.run([sys.executable, "-c", SIGNAL_DURING_FORK, "mesh", *SMALL, "--quiet",
                           "--out", str(out)], capture_output=True, text=True,
                          env=_env(NTH=str(nth)), start_new_session=True, timeout=scaled(300))
    assert proc.returncode == 143, proc.stderr
    assert proc.stderr == "meshviz: terminated (SIGTERM)\n" and proc.stdout == ""
    assert not out.exists()


# The parent is SIGKILLed while a writer process is inside mesh.msh (it says so, then writes on).
KILLED_DURING_WRITE = """
import os, sys, time
import meshviz.core.io.msh as msh
real = msh.write_rows
def write_rows(f, columns):
    real(f, columns)
    open(os.environ["FLAG"], "w").close()
    for _ in range(100):  # would keep writing for 10 s
        time.sleep(0.1)
        f.write(b"")
msh.write_rows = write_rows
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_sigkill_of_the_parent_stops_its_writers_silently(tmp_path):
    out, flag = tmp_path / "out", tmp_path / "flag"
    p = subprocess.Popen([sys.executable, "-c", KILLED_DURING_WRITE, "mesh", *SMALL, "--quiet",
                          "--out", str(out)], stderr=subprocess.PIPE, stdout=subprocess.PIPE,
                         text=True, env=_env(FLAG=str(flag), MESHVIZ_WRITERS="2"),
                         start_new_session=True)
    _wait_for(flag.exists, "a writer inside mesh.msh")
    writers = psutil.Process(p.pid).children(recursive=True)
    assert writers
    os.kill(p.pid, signal.SIGKILL)
    # communicate() returns only when every holder of the pipes (the writers too) is gone
    stdout, stderr = p.communicate(timeout=scaled(60))
    assert p.returncode == -signal.SIGKILL
    assert stderr == "" and stdout == ""  # no BrokenPipeError traceback from the writers
    for w in writers:
        _wait_for(lambda: not w.is_running() or w.status() == psutil.STATUS_ZOMBIE,
                  f"writer {w.pid} to die", 10)
    # what the killed run left (its private stage, its lock) goes with the next run
    left = sorted(q.name for q in out.iterdir())
    assert left[0].startswith(".meshviz-") and left[1:] == [".meshviz.lock"]
    assert main(["mesh", *SMALL, "--quiet", "--max-passes", "1", "--format", "nc",
                 "--out", str(out)]) == 0
    assert sorted(q.name for q in out.iterdir()) == ["mesh.nc", "report.json"]


# ------------------------------------------------------------------------- one run per --out


@pytest.fixture
def loading_forbidden(monkeypatch):
    import meshviz.cli.cmd_mesh as cli_mesh

    def boom(*a, **k):
        raise AssertionError("the bathymetry was loaded although --out is not usable")

    monkeypatch.setattr(cli_mesh, "_load_bathymetry", boom)


def _one_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("meshviz: error: "), err
    return lines[0]


def test_a_second_run_into_a_busy_out_is_refused_naming_the_first(tmp_path, capsys,
                                                                    loading_forbidden):
    from meshviz.core.io.lock import output_lock

    out = tmp_path / "out"
    out.mkdir()
    # the other run: a separate process holding the lock of out
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from meshviz.core.io.lock import output_lock\n"
         "with output_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(120)",
         str(out)], stdout=subprocess.PIPE, text=True, env=_env())
    try:
        assert holder.stdout.readline() == "held\n"
        assert main(["mesh", *SMALL, "--quiet", "--out", str(out)]) == 1
        assert _one_error(capsys) == (
            f"meshviz: error: --out {out} is being written by another meshviz run (pid "
            f"{holder.pid}): wait for it to finish, or choose another directory")
    finally:
        holder.kill()
        holder.wait()
    # its lock died with it: the file it left is stale, and taken over
    assert (out / ".meshviz.lock").read_text() == f"{holder.pid}\n"
    with output_lock(out) as path:
        assert path.read_text() == f"{os.getpid()}\n"
    assert list(out.iterdir()) == []  # released: the lock file goes too


def test_empty_out_is_refused(capsys, loading_forbidden):
    assert main(["mesh", *SMALL, "--out", ""]) == 1
    assert _one_error(capsys) == ("meshviz: error: --out is empty: give the directory to write "
                                  "into (--out . for the current directory)")
