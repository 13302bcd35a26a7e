"""Write-then-rename (meshviz.core.io.atomic): a failed or interrupted write leaves the old file
and no temporary one, for one file and for a set of them.

Interrupts are real signals: a child process with the command line's handlers (SIGTERM raised
as :class:`~meshviz.cli.signals.Terminated`, SIGINT as KeyboardInterrupt) signals itself from
inside ``os.fsync`` — the moment a writer has finished its temporary file and not yet renamed
it — for every module that writes through :func:`atomic_path` directly (each mesh format, the
survey writer, the prisms), and for ``meshviz extrude``, which writes its file that way too.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from meshviz.cli.signals import Terminated
from meshviz.core.errors import MeshvizError, WriteError
from meshviz.core.io.atomic import STAGE_PREFIX, atomic_path, remove_stale_stages, staged_directory
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[3]


def _leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.startswith("."))


def test_a_write_that_succeeds_replaces_the_file_and_leaves_nothing(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    old = os.umask(0o022)
    try:
        with atomic_path(target) as tmp:
            assert tmp.parent == tmp_path and not tmp.exists() and tmp.name.endswith(".tmp")
            tmp.write_text("new")
            assert target.read_text() == "old"  # nothing visible before the end
    finally:
        os.umask(old)
    assert target.read_text() == "new" and _leftovers(tmp_path) == []
    # the permissions a file the writer creates itself gets (not mkstemp's 0600)
    assert stat.S_IMODE(target.stat().st_mode) == 0o644


@pytest.mark.parametrize("exc, raised", [(ValueError("bad value"), WriteError),
                                         (OSError(28, "No space left on device"), WriteError),
                                         (MeshvizError("its own words"), MeshvizError),
                                         (KeyboardInterrupt(), KeyboardInterrupt),
                                         (Terminated(signal.SIGTERM), Terminated)])
def test_a_failed_or_interrupted_write_keeps_the_old_file(tmp_path, exc, raised):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with pytest.raises(raised) as info:
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise exc
    assert target.read_text() == "old" and _leftovers(tmp_path) == []
    assert type(info.value) is raised  # a MeshvizError of the writer's own goes out in its own words
    if raised is MeshvizError:
        assert str(info.value) == "its own words"
    if raised is WriteError:  # the message names the file, never the temporary one
        assert str(info.value).startswith(f"cannot write {target}: ") and ".tmp" not in str(info.value)


def test_a_missing_directory_or_a_directory_target_is_refused(tmp_path):
    with pytest.raises(WriteError, match="does not exist"):
        with atomic_path(tmp_path / "nowhere" / "f.txt"):
            pass
    with pytest.raises(WriteError, match="it is a directory"):
        with atomic_path(tmp_path):
            pass


# ------------------------------------------------------------------ real signals, every writer

#: Run in a child: every direct user of atomic_path writes onto an existing file, and the child
#: signals itself once inside os.fsync. One JSON line per writer: what was raised, what is left.
WRITERS = r"""
import json, os, signal, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from tests.conftest import make_island_mesh
from meshviz.cli.signals import Terminated, catch_termination
from meshviz.core.io import write_mesh
from meshviz.core.inputs.survey import write_projected
from meshviz.core.extrude import extrude, write_prisms

sig = getattr(signal, sys.argv[2])
out = sys.argv[3]
mesh, depth = make_island_mesh()
real_fsync = os.fsync
armed = [False]

def fsync(fd):
    if armed[0]:
        armed[0] = False
        os.kill(os.getpid(), sig)  # the handler raises at the next bytecode, here
    return real_fsync(fd)

os.fsync = fsync
x = 500_000.0 + 1000.0 * np.arange(6)
y = 6_000_000.0 + 1000.0 * np.arange(6)
jobs = {f"mesh.{fmt}": (lambda p, fmt=fmt: write_mesh(p, mesh, fmt=fmt, node_data={"depth": depth}))
        for fmt in ("nc", "msh", "msh-bin", "vtu", "fort14", "gr3", "ll", "2dm")}
jobs["survey.nc"] = lambda p: write_projected(p, x, y, -np.ones((6, 6)), mesh.crs)
jobs["prisms.vtu"] = lambda p: write_prisms(p, extrude(mesh.points, mesh.triangles, depth), crs=mesh.crs)
for name, job in jobs.items():
    path = os.path.join(out, name)
    with open(path, "w") as f:
        f.write("old")
    catch_termination()
    signal.signal(signal.SIGINT, signal.default_int_handler)
    armed[0] = True
    try:
        job(path)
        raised = None
    except Terminated as exc:
        raised = f"Terminated {exc.signum}"
    except KeyboardInterrupt:
        raised = "KeyboardInterrupt"
    left = sorted(p for p in os.listdir(out) if p.startswith("."))
    print(json.dumps({"writer": name, "raised": raised, "kept": open(path).read() == "old",
                      "left": left}), flush=True)
"""


@pytest.mark.parametrize("sig, raised", [("SIGINT", "KeyboardInterrupt"),
                                         ("SIGTERM", f"Terminated {int(signal.SIGTERM)}")])
def test_every_direct_writer_cleans_up_on_a_signal(tmp_path, sig, raised):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", WRITERS, str(ROOT), sig, str(tmp_path)],
                          capture_output=True, text=True, env=env, timeout=scaled(600))
    assert proc.returncode == 0, proc.stderr
    rows = [json.loads(line) for line in proc.stdout.splitlines()]
    assert len(rows) == 10
    for row in rows:
        # the signal landed (the writer did reach its fsync) and stopped the write ...
        assert row["raised"] == raised, row
        # ... which left the old file as it was and no temporary file
        assert row["kept"] and row["left"] == [], row


#: ``meshviz extrude`` writes its VTU with atomic_path directly (no staging directory).
EXTRUDE = r"""
import os, signal, sys
real_fsync = os.fsync
def fsync(fd):
    os.fsync = real_fsync
    os.kill(os.getpid(), getattr(signal, os.environ["SIG"]))
    return real_fsync(fd)
os.fsync = fsync
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig, code, words", [("SIGINT", 130, "interrupted"),
                                              ("SIGTERM", 143, "terminated (SIGTERM)")])
def test_meshviz_extrude_interrupted_while_writing_leaves_nothing(tmp_path, island_mesh, sig, code, words):
    from meshviz.core.io import write_mesh

    mesh, depth = island_mesh
    surface = write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth})
    out = tmp_path / "out"
    out.mkdir()
    env = {**os.environ, "SIG": sig,
           "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run([sys.executable, "-c", EXTRUDE, "extrude", str(surface), "--out",
                           str(out / "prisms.vtu")], capture_output=True, text=True, env=env,
                          timeout=scaled(300))
    assert proc.returncode == code, proc.stderr
    assert proc.stderr == f"meshviz: {words}\n"
    assert list(out.iterdir()) == []


# ---------------------------------------------------------------------------- staged directory


def test_a_staged_set_appears_together(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old a")
    with staged_directory(out) as stage:
        assert stage.parent == out and stage.name.startswith(STAGE_PREFIX)
        (stage / "a.txt").write_text("new a")
        (stage / "b.txt").write_text("new b")
        assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".")) == ["a.txt"]
    assert (out / "a.txt").read_text() == "new a" and (out / "b.txt").read_text() == "new b"
    assert _leftovers(out) == []


def test_a_rename_failing_half_way_puts_the_old_files_back(tmp_path, monkeypatch):
    out = tmp_path / "out"
    out.mkdir()
    for name in ("a.txt", "b.txt", "c.txt"):
        (out / name).write_text(f"old {name}")
    real = os.replace

    def replace(src, dst):
        if Path(dst) == out / "c.txt":  # the third of three (they are moved in name order)
            raise OSError(5, "Input/output error")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    with pytest.raises(WriteError, match=f"cannot write to {out}: Input/output error"):
        with staged_directory(out) as stage:
            for name in ("a.txt", "b.txt", "c.txt", "d.txt"):
                (stage / name).write_text(f"new {name}")
    monkeypatch.setattr(os, "replace", real)
    # every old file back as it was, the new one not there, nothing private left
    assert {p.name: p.read_text() for p in out.iterdir()} == {
        "a.txt": "old a.txt", "b.txt": "old b.txt", "c.txt": "old c.txt"}


def test_an_interrupt_inside_the_stage_leaves_out_as_it_was(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(KeyboardInterrupt):
        with staged_directory(out) as stage:
            (stage / "mesh.nc").write_text("half")
            raise KeyboardInterrupt
    assert [p.name for p in out.iterdir()] == ["keep.txt"]


def test_stale_stages_of_dead_writers_are_removed_live_ones_kept(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    alive = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        stages = {who: out / f"{STAGE_PREFIX}{pid}-abcd" for who, pid in
                  (("dead", dead.pid), ("alive", alive.pid), ("me", os.getpid()))}
        for p in stages.values():
            p.mkdir()
            (p / "mesh.nc").write_text("x")
        (out / "mine").mkdir()  # not a stage: the user's own directory
        removed = remove_stale_stages(out)
        assert removed == [stages["dead"]]
        assert stages["alive"].exists() and stages["me"].exists() and not stages["dead"].exists()
        assert (out / "mine").is_dir()
    finally:
        alive.communicate(b"")
