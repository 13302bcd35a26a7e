"""The ``meshviz`` command (meshviz.cli): exit codes and one-line messages, checked in fresh
interpreters (what a shell sees), and what importing the package loads."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from meshviz.cli import main
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]


def _run(*args, code=None):
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, *(args if code is None else ("-c", code, *args))],
                          capture_output=True, text=True, env=env, timeout=scaled(120))


def test_version_and_help_exit_0():
    import meshviz

    p = _run("-m", "meshviz", "--version")
    assert p.returncode == 0 and p.stdout == f"meshviz {meshviz.__version__}\n"
    from importlib.metadata import version

    assert meshviz.__version__ == version("meshviz")  # what pip installed
    p = _run("-m", "meshviz", "--help")
    assert p.returncode == 0 and all(f"\n    {c}" in p.stdout for c in ("mesh", "info", "extrude", "gui"))


@pytest.mark.parametrize("argv", [[], ["frobnicate"], ["mesh", "--no-such-flag"], ["mesh", "--s", "x"]])
def test_usage_errors_are_one_line_and_exit_2(argv):
    p = _run("-m", "meshviz", *argv)
    assert p.returncode == 2 and p.stdout == ""
    lines = p.stderr.splitlines()
    prog = "meshviz mesh" if argv[:1] == ["mesh"] else "meshviz"
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: "), p.stderr
    assert lines[0].endswith(f"(see {prog} --help)"), p.stderr


def test_an_anticipated_error_is_one_line_and_exit_1(tmp_path, capsys):
    assert main(["info", str(tmp_path / "nothing.nc")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("meshviz: error: ")


def test_a_closed_pipe_is_not_an_error(tmp_path):
    # `meshviz mesh --help | head -1`: the reader has what it wanted, no traceback
    code = ("import os, sys\nr, w = os.pipe()\nos.close(r)\nos.dup2(w, 1)\n"
            "from meshviz.cli import main\nrc = main(['info', sys.argv[1]])\n"
            "sys.stderr.write(f'rc={rc}\\n')")
    from meshviz.core.io import write_mesh
    from tests.conftest import make_island_mesh

    mesh, depth = make_island_mesh()
    path = write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth})
    p = _run(str(path), code=code)
    assert "rc=141" in p.stderr and "Traceback" not in p.stderr, p.stderr


def test_importing_the_cli_loads_only_the_standard_library():
    code = ("import sys, meshviz.cli\n"
            "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numpy', 'netCDF4', 'pyproj', 'shapely', 'scipy', 'mmgpy', 'qtpy', 'PySide6', 'vtk'))\n"
            "print(bad)")
    p = _run(code=code)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stdout + p.stderr


def test_the_lazy_names():
    import meshviz.cli as cli
    from meshviz.cli.common import ProgressLine
    from meshviz.cli.resolve import resolve_params
    from meshviz.cli.summary import print_summary
    from meshviz.core.params import TABLE1

    assert cli.ProgressLine is ProgressLine and cli.resolve_params is resolve_params
    assert cli.print_summary is print_summary and cli.TABLE1 is TABLE1
    assert [m.__name__.rsplit(".", 1)[1] for m in cli.SUBCOMMANDS] == ["cmd_mesh", "cmd_info", "cmd_extrude", "cmd_gui"]
    with pytest.raises(AttributeError):
        cli.nothing_here  # noqa: B018
