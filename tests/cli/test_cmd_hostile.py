"""A newcomer's hostile inputs, round 3 (issue 27): each ends in a right result or one line
naming the input and what to do (exit 1, 2 for usage), nothing half-written in --out.

The grids are written by the tests; the runs are real (MMG2D), on small grids with large
elements so that each takes seconds.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from meshviz.cli import build_parser, main
from tests.conftest import dask_scheduler, dask_worker, write_lonlat_grid, write_unwritten_grid

ROOT = Path(__file__).resolve().parents[2]
FAST = ["--h-min", "20", "--h-star", "20", "--h-max", "60", "--quiet"]
LON = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
LAT = np.arange(54.0, 59.0 + 1e-9, 1 / 12)


def _env(**extra):
    env = dict(os.environ, **extra)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _shelf():
    """100 m deep west of 5°W, land (50 m) east of it."""
    return np.where(LON[None, :] < -5, -100.0, 50.0) * np.ones((LAT.size, 1))


@pytest.fixture(scope="module")
def grid(tmp_path_factory) -> Path:
    return write_lonlat_grid(tmp_path_factory.mktemp("g") / "shelf.nc", LON, LAT, _shelf())


def _one_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and ": error: " in lines[0] and "Traceback" not in err, err
    return lines[0]


@pytest.fixture
def loading_forbidden(monkeypatch):
    """Any read of grid data fails the test: what is checked must be checked before it."""
    import meshviz.core.inputs.bathymetry as bm

    def boom(*a, **k):
        raise AssertionError("the data were read before the check")

    monkeypatch.setattr(bm, "_read_runs", boom)


# ------------------------------------------------------------------------------ sentinels


def test_a_9999_hole_is_never_written_as_a_depth(tmp_path, capsys):
    """A -9999 hole in a 100 m shelf sea (no fill attribute): one warning, and no depth of
    fort.14 is deeper than the sea around it (the file's own numbers, read back here)."""
    z = _shelf()
    z[20:26, 30:37] = -9999.0
    path = write_lonlat_grid(tmp_path / "holes.nc", LON, LAT, z)
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), *FAST, "--format", "nc,fort14",
                 "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "42 nodes of 'elevation' hold implausible values" in err
    assert "at -9999 (a round fill value the file does not declare" in err
    lines = (out / "fort.14").read_text().splitlines()
    np_ = int(lines[1].split()[1])
    depth = np.array([float(v.split()[3]) for v in lines[2:2 + np_]])
    assert depth.max() <= 100.0 + 1e-6


# ------------------------------------------------------------------------------ polar


def test_a_polar_cap_is_meshed_in_ups_without_a_seam(tmp_path, capsys):
    """A cap of a global 1° grid: UPS North, the pole inside the mesh, every boundary edge on
    the 75°N circle (open) or round the island (coast): none along 180° nor at the pole; the
    open boundary one closed string of fort.14."""
    lon = np.arange(0.0, 360.0, 1.0)
    lat = np.arange(60.25, 90.0, 0.5)
    LO, LA = np.meshgrid(lon, lat)
    z = np.where(np.hypot((LO - 30) * np.cos(np.radians(85)), LA - 85) < 1.0, 200.0, -3000.0)
    path = write_lonlat_grid(tmp_path / "arctic.nc", lon, lat, z)
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), "--bbox", "-180", "180", "75", "90",
                 "--h-min", "40", "--h-star", "40", "--h-max", "80", "--quiet",
                 "--format", "nc,fort14", "--out", str(out)]) == 0
    summary = capsys.readouterr().out
    assert "WGS 84 / UPS North (N,E), EPSG:32661" in summary
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        x, y = ds["mesh_node_x"][:], ds["mesh_node_y"][:]
        lonn, latn = ds["mesh_node_lon"][:], ds["mesh_node_lat"][:]
        tri = ds["mesh_face_nodes"][:]
        b = ds["mesh_boundary_nodes"][:]
        # each boundary edge's tag, from the tags on the edges (mesh.nc's boundary is edge data)
        at = {tuple(e): i for i, e in enumerate(ds["mesh_edge_nodes"][:].tolist())}
        tag = ds["mesh_edge_boundary_tag"][:][[at[tuple(sorted(e))] for e in b.tolist()]]
    # the pole (2000 km, 2000 km in UPS) lies in one of the triangles: no hole at the pole
    p = np.array([2_000_000.0, 2_000_000.0])
    a, bb, c = (np.column_stack([x, y])[tri[:, k]] for k in range(3))

    def cross(u, v, w):
        return (v[:, 0] - u[:, 0]) * (w[:, 1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (w[:, 0] - u[:, 0])

    pp = np.broadcast_to(p, a.shape)
    inside = (cross(a, bb, pp) >= 0) & (cross(bb, c, pp) >= 0) & (cross(c, a, pp) >= 0)
    assert inside.any()
    opened = tag == 2
    # on the grid's first row, or on a chord of it (the drawn ring has a vertex every 1° of
    # longitude: sagitta 1630 km × (1 − cos 0.5°) = 62 m, 0.00056°)
    assert (latn[b[opened]] >= 75.25 - 1e-7).all() and (latn[b[opened]] <= 75.25 + 6e-4).all()
    island = np.hypot((lonn - 30) * np.cos(np.radians(85)), latn - 85)
    assert (island[b[~opened]] < 1.6).all()  # every coast edge is the island's
    lines = (out / "fort.14").read_text().splitlines()
    ne, np_ = (int(v) for v in lines[1].split()[:2])
    rest = lines[2 + np_ + ne:]
    count = int(rest[2].split()[0])
    ids = [int(v.split()[0]) for v in rest[3:3 + count]]
    assert int(rest[0].split()[0]) == 1 and ids[0] == ids[-1] and count - 1 == opened.sum()


def test_a_band_round_the_earth_is_refused(tmp_path, capsys, grid):
    lon = np.arange(0.0, 360.0, 2.0)
    lat = np.arange(60.0, 80.01, 1.0)
    path = write_lonlat_grid(tmp_path / "band.nc", lon, lat, -100.0 * np.ones((lat.size, lon.size)))
    assert main(["mesh", "--bathymetry", str(path), "--bbox", "-180", "180", "62", "78",
                 "--quiet", "--out", str(tmp_path / "o")]) == 1
    line = _one_error(capsys.readouterr().err)
    assert "spans all 360° of longitude but reaches no pole" in line
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------------------ options


def test_numbers_in_any_spelling():
    p = build_parser()
    args = p.parse_args(["mesh", "--bbox", "-8e0", "-4.", "55", "58.", "--out", "x"])
    assert args.bbox == [-8.0, -4.0, 55.0, 58.0]
    assert p.parse_args(["mesh", "--bbox", "-.5", "-1E-1", "55", "58", "--out", "x"]).bbox[:2] == [-0.5, -0.1]


@pytest.mark.parametrize("argv, needle, rc", [
    (["--min-output-depth", "1e9"], "--min-output-depth 1e+09 m is deeper than any sea", 1),
    (["--min-output-depth", "-1"], "--min-output-depth must be a depth ≥ 0 m", 1),
    (["--grid-spacing", "0"], "--grid-spacing must be a positive number (km), got 0", 1),
    (["--domain-snap", "1"], "--tag-field, --open-tags and --domain-snap go with --domain", 1),
    (["--workers", "0"], "argument --workers: expected an integer ≥ 1, got '0'", 2),
    (["--tiles", "0"], "argument --tiles: expected an integer ≥ 1", 2),
    (["--max-passes", "0"], "argument --max-passes: expected an integer ≥ 1", 2),
    (["--region", "x", "10", "5", "50", "60"], "--region x: its box must have W < E, S < N, "
     "latitudes within ±90°, in degrees, got W 10° E 5° S 50° N 60°", 1),
])
def test_options_that_cannot_be_right(tmp_path, capsys, loading_forbidden, grid, argv, needle, rc):
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(grid), *argv, "--quiet", "--out", str(out)]) == rc
    line = _one_error(capsys.readouterr().err)
    assert needle in line and "(" not in line.split(needle)[0][-3:], line
    assert not re.search(r"\(\d+\.?\d*, ", line), "a Python tuple"
    assert not out.exists() or list(out.iterdir()) == []


def test_implausible_options_are_warned_and_the_run_goes_on(tmp_path, capsys, monkeypatch, grid):
    import meshviz.cli.cmd_mesh as cli_mesh

    def stop(*a, **k):
        raise KeyboardInterrupt  # the checks are done

    monkeypatch.setattr(cli_mesh, "_load_bathymetry", stop)
    assert main(["mesh", "--bathymetry", str(grid), "--dt", "86400", "--coast-snap", "500",
                 "--min-output-depth", "200", "--quiet", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err.splitlines()
    assert err[:3] == [
        "meshviz: warning: --dt 86400 s is over 3600 s, an implausible model time step (external "
        "modes step seconds to minutes): is that what you meant?",
        "meshviz: warning: --coast-snap 500 km is over 100 km, an implausible snapping distance (the "
        "default is one grid cell): is that what you meant?",
        "meshviz: warning: --min-output-depth 200 m is over 100 m, an implausible depth floor of the "
        "model formats (ADCIRC's users floor at about 1 m): is that what you meant?"]


def test_implausible_parameters_at_the_small_end(tmp_path, capsys, monkeypatch, grid):
    import meshviz.cli.cmd_mesh as cli_mesh

    monkeypatch.setattr(cli_mesh, "_load_bathymetry", lambda *a, **k: (_ for _ in ()).throw(KeyboardInterrupt))
    toml = tmp_path / "p.toml"
    toml.write_text("[metric]\nD_star = 1e-300\n")
    assert main(["mesh", "--params", str(toml), "--quiet", "--out", str(tmp_path / "o")]) == 130
    err = capsys.readouterr().err
    assert f"{toml}: D_star = 1e-300 is 1e-300 m (bare numbers in a parameter file are metres), " \
        "under 0.1 m, an implausible depth" in err


def test_a_dangling_link_as_out(tmp_path, capsys, loading_forbidden, grid):
    link = tmp_path / "out"
    link.symlink_to(tmp_path / "nowhere")
    assert main(["mesh", "--bathymetry", str(grid), "--quiet", "--out", str(link)]) == 1
    assert _one_error(capsys.readouterr().err) == (
        f"meshviz: error: --out {link} is a symbolic link to {tmp_path / 'nowhere'}, which does "
        "not exist: create that directory, or give another --out")


# ------------------------------------------------------------------------------ sizes


def test_big_grids_are_refused_before_they_are_read(tmp_path, capsys, loading_forbidden):
    big = write_unwritten_grid(tmp_path / "big.nc", 10_000, 1.0)
    assert main(["mesh", "--bathymetry", str(big), "--quiet", "--out", str(tmp_path / "o")]) == 1
    line = _one_error(capsys.readouterr().err)
    assert "holds 10,000 × 10,000 = 100,000,000 nodes" in line and "give a --bbox" in line
    fine = write_unwritten_grid(tmp_path / "fine.nc", 6000, 3.0)
    assert main(["mesh", "--bathymetry", str(fine), "--quiet", "--out", str(tmp_path / "o")]) == 1
    line = _one_error(capsys.readouterr().err)
    assert re.search(r"the projected grid of [\d,]+ × [\d,]+ nodes at 0\.0295 km spacing is too "
                     r"large .*give --grid-spacing 0\.11 \(km\) or more", line), line
    assert not (tmp_path / "o").exists()


def test_the_flag_named_fixes_it(tmp_path, capsys):
    """--grid-spacing 0.2: past the size check, the grid is read (its data were never written,
    so it is all missing: that is the next line)."""
    fine = write_unwritten_grid(tmp_path / "fine.nc", 6000, 3.0)
    assert main(["mesh", "--bathymetry", str(fine), "--grid-spacing", "0.2", "--quiet",
                 "--out", str(tmp_path / "o")]) == 1
    assert "has only missing values" in _one_error(capsys.readouterr().err)


# ------------------------------------------------------------------------------ the disk


def test_a_full_disk_is_said_to_be_full(tmp_path, grid):
    """--out on a 40 kB tmpfs: the mesh is made, the files do not fit; one line saying so,
    nothing left there (root only: the test mounts the tmpfs)."""
    mnt = tmp_path / "tiny"
    mnt.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=40k", "tmpfs",
                                            str(mnt)], capture_output=True).returncode:
        pytest.skip("cannot mount a small tmpfs here")
    try:
        r = subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--bathymetry", str(grid),
                            *FAST, "--out", str(mnt / "o")], capture_output=True, text=True,
                           env=_env(), timeout=600)
        assert r.returncode == 1
        line = _one_error(r.stderr)
        assert re.search(r"cannot write to --out .*: no space left on device \([\d.]+ MB free\)", line)
        assert list(mnt.iterdir()) == []
    finally:
        subprocess.run(["umount", str(mnt)], check=False)


# ------------------------------------------------------------------------------ stdout


@pytest.fixture(scope="module")
def runs(tmp_path_factory, grid):
    """The same small run under hostile stdouts: {name: (completed process, --out)}."""
    base = tmp_path_factory.mktemp("stdout")
    argv = [sys.executable, "-m", "meshviz", "mesh", "--bathymetry", str(grid), *FAST]
    out = {}
    for name, env, stdout in (("utf8", {}, subprocess.PIPE),
                              ("ascii", {"PYTHONIOENCODING": "ascii"}, subprocess.PIPE),
                              ("ascii-strict", {"PYTHONIOENCODING": "ascii:strict"}, subprocess.PIPE),
                              ("latin1", {"PYTHONIOENCODING": "latin-1"}, subprocess.PIPE),
                              ("full", {}, "full"), ("closed", {}, "closed")):
        d = base / name
        if stdout == "full":
            with open("/dev/full", "w") as full:
                r = subprocess.run([*argv, "--out", str(d)], stdout=full, stderr=subprocess.PIPE,
                                   env=_env(**env), timeout=600)
        elif stdout == "closed":  # the shell's >&-
            r = subprocess.run(["sh", "-c", '"$@" >&-', "sh", *argv, "--out", str(d)],
                               stderr=subprocess.PIPE, env=_env(**env), timeout=600)
        else:
            r = subprocess.run([*argv, "--out", str(d)], stdout=stdout, stderr=subprocess.PIPE,
                               env=_env(**env), timeout=600)
        out[name] = (r, d)
    return out


@pytest.mark.parametrize("name", ["utf8", "ascii", "ascii-strict", "latin1", "full", "closed"])
def test_the_summary_never_stops_a_finished_run(runs, name):
    """Whatever stdout is, the run exits 0 with every file written and no traceback."""
    r, d = runs[name]
    err = r.stderr.decode("utf-8", "replace")
    assert r.returncode == 0 and "Traceback" not in err and "Exception ignored" not in err, err
    assert sorted(p.name for p in d.iterdir()) == ["mesh.msh", "mesh.nc", "mesh.vtu", "report.json"]
    report = json.loads((d / "report.json").read_text(encoding="utf-8"))
    assert report["counts"]["elements"] == json.loads(
        (runs["utf8"][1] / "report.json").read_text(encoding="utf-8"))["counts"]["elements"]


def test_the_summary_in_ascii(runs):
    """ASCII spellings where the encoding has no letter: "beta", "gamma", "h-perp", "<="; the
    numbers the same as in UTF-8."""
    text = runs["ascii"][0].stdout.decode("ascii")
    utf8 = runs["utf8"][0].stdout.decode("utf-8")
    assert "beta (beta)" in text and "gamma (gamma)" in text and "<=" in text
    assert re.search(r"at [\d.]+W [\d.]+N \(edge", text)  # 5.04°W: 5.04W

    def numbers(s):  # the figures, not the timings nor the paths (passes, files)
        figures = s.split("  passes")[0]
        return re.findall(r"\d[\d,.]*", figures)

    assert numbers(text.replace("km^2", "km")) == numbers(utf8)
    strict = runs["ascii-strict"][0].stdout.decode("ascii")
    assert strict.split("  passes")[0] == text.split("  passes")[0]
    assert "β" not in runs["latin1"][0].stdout.decode("latin-1")  # latin-1 has no β either


def test_a_full_or_closed_stdout_is_one_warning(runs):
    for name, why in (("full", "No space left on device"), ("closed", "it is closed")):
        err = runs[name][0].stderr.decode().strip().splitlines()
        assert err == [f"meshviz: warning: the summary could not be printed on stdout ({why}); "
                       "report.json holds it"], err


def test_a_reader_that_goes_away(tmp_path, grid):
    """`meshviz mesh … | head -0`: the reader gone before the summary is written (EPIPE on
    the write, and on the interpreter's last flush unless it is silenced); exit 0, no word."""
    p = subprocess.Popen([sys.executable, "-m", "meshviz", "mesh", "--bathymetry", str(grid), *FAST,
                          "--out", str(tmp_path / "o")], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, env=_env())
    p.stdout.close()  # the read end: nobody will read the summary
    err = p.stderr.read().decode()
    assert p.wait(timeout=600) == 0 and err == "", err
    assert (tmp_path / "o" / "report.json").exists()


# ------------------------------------------------------------------------------ info, extrude


def test_info_refuses_faces_past_the_nodes(tmp_path, capsys, runs):
    import shutil

    bad = tmp_path / "bad.nc"
    shutil.copy(runs["utf8"][1] / "mesh.nc", bad)
    with netCDF4.Dataset(bad, "a") as ds:
        n = ds.dimensions[ds["mesh_node_x"].dimensions[0]].size
        ds["mesh_face_nodes"][3, 1] = n + 7
    assert main(["info", str(bad)]) == 1
    assert _one_error(capsys.readouterr().err) == (
        f"meshviz: error: {bad}: 1 of {ds_faces(bad):,} faces index vertices that do not exist "
        f"(face 3 has {face_text(bad, 3)}; the file has {n:,} nodes numbered from 0): the file is "
        "corrupt, write it again")
    assert main(["info", str(runs["utf8"][1] / "mesh.nc")]) == 0
    assert re.search(r"depth: [\d.]+ m to [\d.]+ m \(positive down\)", capsys.readouterr().out)


def ds_faces(path) -> int:
    with netCDF4.Dataset(path) as ds:
        return ds["mesh_face_nodes"].shape[0]


def face_text(path, k) -> str:
    with netCDF4.Dataset(path) as ds:
        return ", ".join(str(int(v)) for v in ds["mesh_face_nodes"][k])


def test_extrude_checks_its_out_before_working(tmp_path, capsys, monkeypatch, runs):
    import meshviz.core.extrude as ex

    def boom(*a, **k):
        raise AssertionError("the mesh was read before --out was checked")

    monkeypatch.setattr(ex, "read_surface", boom)
    mesh = str(runs["utf8"][1] / "mesh.nc")
    target = tmp_path / "no" / "such" / "dir" / "p.vtu"
    assert main(["extrude", mesh, "--levels", "200", "--out", str(target)]) == 1
    assert _one_error(capsys.readouterr().err) == (
        f"meshviz: error: cannot write --out {target}: the directory {target.parent} does not "
        "exist; create it first")
    (tmp_path / "d.vtu").mkdir()
    assert main(["extrude", mesh, "--out", str(tmp_path / "d.vtu")]) == 1
    assert "is a directory" in _one_error(capsys.readouterr().err)


# ------------------------------------------------------------------------------ Dask


@pytest.mark.slow
def test_a_lost_scheduler_is_one_line(tmp_path):
    """A real scheduler and worker; the scheduler killed once the first tiles run: exit 1 with
    one line naming it (no raw distributed log line, no "meshing cancelled"), nothing in --out."""
    import time

    from meshviz.core.executor import check_scheduler

    with dask_scheduler() as (sched, addr):
        worker = dask_worker(addr, env=_env())
        try:
            t0 = time.monotonic()
            while check_scheduler(addr) < 1:
                assert time.monotonic() - t0 < 120, "the worker did not connect"
                time.sleep(0.5)
            run = subprocess.Popen([sys.executable, "-m", "meshviz", "mesh", "--preset", "coarse",
                                    "--scheduler", addr, "--tiles", "8", "--out", str(tmp_path / "o")],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=_env(), text=True)
            lines = []
            for line in run.stderr:  # wait for the event: the tiles are running
                lines.append(line)
                if "tiles r1" in line:
                    break
            sched.send_signal(signal.SIGKILL)
            rest = run.stderr.read()
            assert run.wait(timeout=300) == 1
            errors = [ln for ln in rest.splitlines() if not ln.startswith("meshviz: tiles")]
            assert errors == [f"meshviz: error: lost the Dask scheduler {addr}: the connection dropped "
                              "and its tasks were cancelled (nothing was written); start the scheduler "
                              "again, or mesh without --scheduler"], rest
            assert not (tmp_path / "o").exists()
        finally:
            if worker.poll() is None:
                worker.kill()
            worker.wait()
