"""The inputs a new user tripped on (issue 8, part 5): each checked before meshing, one line,
nothing left behind."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from meshviz.cli import main
from tests.conftest import write_lonlat_grid
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--bbox", "-8", "-4", "55", "58"]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _grid(path: Path, name="elevation", values=None, **attrs) -> Path:
    """A 1/12° grid over 10°W–2°W, 54°–59°N: sea west of 5°W (100 m deep), land east."""
    lon = np.arange(-10.0, -2.0 + 1e-9, 1 / 12)
    lat = np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    z = np.where(lon[None, :] < -5, -100.0, 50.0) * np.ones((lat.size, 1))
    return write_lonlat_grid(path, lon, lat, z if values is None else values, name, **attrs)


def _one_error(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("meshviz: error: "), err
    assert "Traceback" not in err and "None" not in err
    assert not re.search(r"\d\.\d{7,}", err), f"raw float in {err!r}"
    return lines[0]


# ------------------------------------------------------------------------- unwritable --out


def test_unwritable_out_is_found_before_meshing(tmp_path, capsys):
    # /proc/self exists and is a directory, and nobody (root included) can create files in it
    rc = main(["mesh", *SMALL, "--out", "/proc/self"])
    line = _one_error(capsys)
    assert rc == 1 and line.startswith("meshviz: error: cannot write to --out /proc/self: ")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories")
def test_read_only_out_directory(tmp_path, capsys):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o500)
    try:
        assert main(["mesh", *SMALL, "--out", str(out)]) == 1
        assert "cannot write to --out" in _one_error(capsys) and list(out.iterdir()) == []
    finally:
        out.chmod(0o700)


@pytest.fixture
def loading_forbidden(monkeypatch):
    """Any load of the bathymetry fails the test: the flags must be checked before it."""
    import meshviz.cli.cmd_mesh as cli_mesh

    def boom(*a, **k):
        raise AssertionError("the bathymetry was loaded before the flags were checked")

    monkeypatch.setattr(cli_mesh, "_load_bathymetry", boom)


def test_bad_out_check_comes_before_loading(capsys, loading_forbidden):
    assert main(["mesh", *SMALL, "--out", "/proc/self/nothing/here"]) == 1
    assert "--out /proc/self/nothing/here" in _one_error(capsys)


def test_bad_crs_is_found_before_loading(tmp_path, capsys, loading_forbidden):
    assert main(["mesh", *SMALL, "--crs", "EPSG:999999", "--out", str(tmp_path / "o")]) == 1
    assert "unknown CRS 'EPSG:999999'" in _one_error(capsys)
    assert not (tmp_path / "o").exists()


# -------------------------------------------------------------------------------- Ctrl-C


INTERRUPT_DURING_WRITE = """
import os, signal, sys
import meshviz.core.io.msh as msh
real = msh.write_rows
main_pid = os.getpid()
def write_rows(f, columns):
    real(f, columns)
    # Ctrl-C in the middle of mesh.msh, after MMG2D ran: the terminal sends SIGINT to the
    # whole foreground process group, meshviz's (its writers have groups of their own)
    os.killpg(os.getpgid(main_pid), signal.SIGINT)
msh.write_rows = write_rows
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_during_writing_leaves_nothing(tmp_path, workers):
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    env = {**_env(), "MESHVIZ_WRITERS": workers}
    proc = subprocess.run([sys.executable, "-c", INTERRUPT_DURING_WRITE, "mesh", *SMALL,
                           "--quiet", "--out", str(out)], start_new_session=True,
                          capture_output=True, text=True, env=env, timeout=scaled(300))
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "meshviz: interrupted\n" and proc.stdout == ""
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]  # no .meshviz-*, no mesh.*


INTERRUPT_DURING_START_UP = """
import sys
class CtrlC:  # the user presses Ctrl-C while netCDF4 is being imported
    def find_spec(self, name, path=None, target=None):
        if name == "netCDF4":
            raise KeyboardInterrupt
sys.meta_path.insert(0, CtrlC())
from meshviz.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_ctrl_c_during_start_up(tmp_path):
    proc = subprocess.run([sys.executable, "-c", INTERRUPT_DURING_START_UP, "mesh", "--out",
                           str(tmp_path / "o")],
                          capture_output=True, text=True, env=_env(), timeout=scaled(120))
    assert proc.returncode == 130
    assert proc.stderr == "meshviz: interrupted\n"
    assert not (tmp_path / "o").exists()


def test_stale_stage_of_a_killed_run_is_removed(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True).stdout.strip()
    stale = out / f".meshviz-{dead}-0123abcd"
    stale.mkdir()
    (stale / "mesh.nc").write_text("half")
    assert main(["mesh", *SMALL, "--quiet", "--max-passes", "1", "--format", "nc",
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["mesh.nc", "report.json"]


# ------------------------------------------------------------------------------ bathymetry


def test_positive_down_on_a_positive_up_file_is_refused(tmp_path, capsys):
    path = _grid(tmp_path / "up.nc", positive="up")
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), "--positive", "down", "--quiet",
                 "--out", str(out)]) == 1
    line = _one_error(capsys)
    assert '--positive down contradicts variable \'elevation\', whose positive = "up"' in line
    assert not out.exists()


def test_temperature_and_sst_are_not_bathymetry(tmp_path, capsys):
    path = tmp_path / "sst.nc"
    _grid(path, name="temperature", values=np.full((61, 97), 12.0), units="degC")
    with netCDF4.Dataset(path, "a") as ds:
        v = ds.createVariable("sst", "f4", ("lat", "lon"))
        v.units = "K"
        v[:] = 285.0
    assert main(["mesh", "--bathymetry", str(path), "--quiet", "--out", str(tmp_path / "o")]) == 1
    line = _one_error(capsys)
    assert "--variable NAME" in line and "temperature is in 'degC'" in line


def test_variable_flag_picks_among_grids(tmp_path, capsys):
    path = _grid(tmp_path / "two.nc", name="depth_a", positive="up")
    with netCDF4.Dataset(path, "a") as ds:
        v = ds.createVariable("depth_b", "f4", ("lat", "lon"))
        v.units = "m"
        v[:] = ds["depth_a"][:]
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), "--variable", "depth_b", "--quiet",
                 "--max-passes", "1", "--format", "nc", "--out", str(out)]) == 0
    assert json.loads((out / "report.json").read_text())["input"]["variable"] == "depth_b"


def test_bbox_partly_outside_the_data_is_warned(tmp_path, capsys):
    path = _grid(tmp_path / "g.nc")
    out = tmp_path / "o"
    rc = main(["mesh", "--bathymetry", str(path), "--bbox", "-12", "-3", "55", "58",
               "--quiet", "--max-passes", "1", "--format", "nc", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert err == (f"meshviz: warning: {path}: the bbox W -12° E -3° S 55° N 58° reaches "
                   "beyond the grid (west); using the grid inside it: W -10° E -3° S 55° N 58°\n")


# ------------------------------------------------------------------------------ parameters


def test_toml_unit_strings(tmp_path, capsys):
    toml = tmp_path / "p.toml"
    toml.write_text('[metric]\nh_min = "7 km"\nh_max = "30km"\nD_star = "25 m"\n')
    out = tmp_path / "o"
    assert main(["mesh", *SMALL, "--params", str(toml), "--quiet", "--max-passes", "1",
                 "--format", "nc", "--out", str(out)]) == 0
    p = json.loads((out / "report.json").read_text())["parameters"]["metric"]
    assert (p["h_min"], p["h_max"], p["D_star"]) == (7000.0, 30000.0, 25.0)


def test_km_written_as_bare_numbers_is_explained(tmp_path, capsys):
    toml = tmp_path / "km.toml"
    toml.write_text("[metric]\nh_min = 6\nh_star = 6\n")  # meant km, read as metres
    assert main(["mesh", "--params", str(toml), "--quiet", "--out", str(tmp_path / "o")]) == 1
    *warned, line = capsys.readouterr().err.splitlines()
    assert "over the budget" in line and line.startswith("meshviz: error: ")
    assert 'bare numbers in a parameter file are metres: write h_min = "6 km"' in line
    # and before the budget was even computed, each length said what it was read as
    assert warned == [
        f"meshviz: warning: {toml}: h_star = 6 is 6 m (bare numbers in a parameter file are "
        'metres), under 10 m, an implausible element size: write h_star = "6 km" for kilometres',
        f"meshviz: warning: {toml}: h_min = 6 is 6 m (bare numbers in a parameter file are "
        'metres), under 10 m, an implausible element size: write h_min = "6 km" for kilometres']


def test_implausible_values_are_warned_naming_the_unit(tmp_path, capsys, monkeypatch):
    """Valid but implausible: a warning each, worded as typed (flag in km, file in m), the run
    goes on; the presets' own values and plausible ones are never warned about."""
    import meshviz.cli.cmd_mesh as cli_mesh

    def stop(*a, **k):
        raise KeyboardInterrupt  # the checks are done: no need to mesh

    monkeypatch.setattr(cli_mesh, "_load_bathymetry", stop)
    toml = tmp_path / "p.toml"
    toml.write_text('[metric]\ns = 1e6\nD_star = "20 km"\nh_max = "20 km"\n')
    rc = main(["mesh", "--params", str(toml), "--h-max", "1e6", "--max-anisotropy", "500",
               "--h-min", "0.005", "--quiet", "--out", str(tmp_path / "o")])
    assert rc == 130
    err = capsys.readouterr().err.splitlines()
    assert err == [
        "meshviz: warning: --h-min 0.005 km is under 10 m, an implausible element size: is that "
        "what you meant?",
        "meshviz: warning: --h-max 1e+06 km is over 1000 km, an implausible element size: is "
        "that what you meant?",
        f'meshviz: warning: {toml}: D_star = "20 km" is over 11 km, an implausible depth (the '
        "paper's are 10 and 25 m; the deepest ocean is 11 km): is that what you meant?",
        f"meshviz: warning: {toml}: s = 1e+06 is over 1, an implausible hydrostatic-consistency "
        "factor (the paper's are 0.05 and 0.3): is that what you meant?",
        "meshviz: warning: --max-anisotropy 500 is over 100, an implausible anisotropy cap (the "
        "paper's largest factor is about 10): is that what you meant?",
        "meshviz: interrupted"]
    assert main(["mesh", "--preset", "fine", "--quiet", "--out", str(tmp_path / "p")]) == 130
    assert capsys.readouterr().err == "meshviz: interrupted\n"  # the presets: not a word


# ------------------------------------------------------------------------------- Table 1


def test_table1_only_for_table1s_run(tmp_path, capsys):
    path = _grid(tmp_path / "mab.nc")  # not the bundled asset, whole grid, preset unchanged
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), "--preset", "coarse", "--quiet",
                 "--format", "nc", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "Table 1:" not in text
    assert not re.search(r"\([+-]\d+\.\d %\)", text)  # no "(−71.5 %)" against Table 1
    assert "not Table 1's run: bathymetry is not the bundled ETOPO-5 asset" in text
    t1 = json.loads((out / "report.json").read_text())["table1"]
    assert t1["comparable"] is False and t1["bundled_asset"] is False


# -------------------------------------------------------------------------------- formats


def test_format_list(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["mesh", *SMALL, "--quiet", "--max-passes", "1", "--format", "fort14,gr3,2dm",
                 "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == [
        "fort.14", "hgrid.gr3", "hgrid.ll", "mesh.2dm", "report.json"]
    files = json.loads((out / "report.json").read_text())["files"]
    assert list(files) == ["fort14", "gr3", "ll", "2dm", "report"]


@pytest.mark.parametrize("value, needle", [("nc,stl", "unknown format stl"),
                                           ("msh,msh-bin", "would both write mesh.msh")])
def test_bad_format_list_is_a_usage_error(tmp_path, capsys, value, needle):
    assert main(["mesh", "--format", value, "--out", str(tmp_path / "o")]) == 2
    assert needle in capsys.readouterr().err


# ------------------------------------------------------------- real-world inputs (issue 18)


def _pacific(path: Path) -> Path:
    """A 0..360 grid at 1/12° over 20°S–10°S: an island (200 m) at 180°, 1° across, in a sea
    deepening to 4000 m; the longitudes stored 0 ... 359.92 as global grids store them."""
    lon = np.arange(0.0, 360.0, 1 / 12)
    lat = np.arange(-20.0, -10.0 + 1e-9, 1 / 12)
    LON, LAT = np.meshgrid(lon, lat)
    d = np.hypot((LON - 180.0) * np.cos(np.radians(15.0)), LAT + 15.0)
    elev = np.where(d < 1.0, 200.0, -np.minimum(4000.0, 50.0 + 3000.0 * (d - 1.0)))
    return write_lonlat_grid(path, lon, lat, elev)


@pytest.mark.parametrize("east", ["-175", "185"])
def test_a_bbox_across_the_antimeridian_gives_continuous_longitudes(tmp_path, capsys, east):
    path = _pacific(tmp_path / "pacific.nc")
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(path), "--bbox", "175", east, "-18", "-12",
                 "--h-min", "5", "--h-max", "20", "--max-passes", "2", "--quiet",
                 "--format", "nc,fort14,gr3,2dm,vtu", "--out", str(out)]) == 0
    r = json.loads((out / "report.json").read_text())
    # the projection of the real centre (180°): UTM zone 1 or 60, south
    assert r["input"]["crs_epsg"] in (32701, 32760)
    assert r["input"]["bbox"][:2] == pytest.approx([175.0, 185.0], abs=1e-6)
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon = ds["mesh_node_lon"][:]
        tri = ds["mesh_face_nodes"][:]
    assert lon.min() >= 175.0 - 1e-6 and lon.max() <= 185.0 + 1e-6  # 175..185, no wrap
    assert np.ptp(lon[tri], axis=1).max() < 1.0  # no element spans the globe
    # fort.14 and hgrid.ll in the same convention, read by the published layout
    for name in ("fort.14", "hgrid.ll"):
        rows = (out / name).read_text().splitlines()
        ne, np_ = (int(v) for v in rows[1].split()[:2])
        x = np.array([float(v.split()[1]) for v in rows[2:2 + np_]])
        np.testing.assert_array_equal(x, lon)
    vtu_lon = meshio_lon(out / "mesh.vtu")
    np.testing.assert_array_equal(vtu_lon, lon)


def meshio_lon(path):
    meshio = pytest.importorskip("meshio")
    return meshio.read(path).point_data["lon"]


def test_undeclared_fill_values_are_missing_data_not_depths(tmp_path, capsys):
    """-1e30 in the sea and +1e30 on land, no _FillValue: warned once, never a depth."""
    grid = _grid(tmp_path / "fills.nc")
    with netCDF4.Dataset(grid, "a") as ds:
        z = ds["elevation"]
        z[30:34, 20:24] = -1e30   # in the sea (west of 5°W): 16 nodes
        z[30:34, 70:74] = 1e30    # on land
    out = tmp_path / "o"
    rc = main(["mesh", "--bathymetry", str(grid), "--quiet", "--max-passes", "2",
               "--format", "nc,fort14", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 0, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(
        f"meshviz: warning: {grid}: 32 nodes of 'elevation' hold implausible values, taken as "
        "missing data")
    assert "32 of magnitude ≥ 1e20 (-1e+30, 1e+30" in lines[0]
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        depth = ds["mesh_node_depth"][:]
    assert depth.max() <= 100.0  # the grid's only depth
    rows = (out / "fort.14").read_text().splitlines()
    np_ = int(rows[1].split()[1])
    assert max(float(v.split()[3]) for v in rows[2:2 + np_]) <= 100.0


def test_model_formats_floor_depths_and_the_report_counts_them(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["mesh", *SMALL, "--quiet", "--max-passes", "2", "--format", "nc,fort14,2dm",
                 "--min-output-depth", "5", "--out", str(out)]) == 0
    summary = capsys.readouterr().out
    r = json.loads((out / "report.json").read_text())
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        depth = ds["mesh_node_depth"][:]  # mesh.nc: the depths as they are
    expected = int(np.count_nonzero(depth < 5.0))
    assert depth.min() < 5.0 and expected > 0
    md = r["model_depths"]
    assert md == {"min_output_depth_m": 5.0, "formats": ["fort14", "2dm"],
                  "nodes_raised": expected, "shallowest_before_m": pytest.approx(float(depth.min())),
                  "nodes_at_zero": int(np.count_nonzero(depth == 0))}
    assert f"fort14, 2dm: {expected:,} nodes raised to 5 m (--min-output-depth;" in summary
    rows = (out / "fort.14").read_text().splitlines()
    np_ = int(rows[1].split()[1])
    written = np.array([float(v.split()[3]) for v in rows[2:2 + np_]])
    np.testing.assert_allclose(written, np.maximum(depth, 5.0), rtol=1e-6)
    bed = [float(ln.split()[4]) for ln in (out / "mesh.2dm").read_text().splitlines()
           if ln.startswith("ND ")]
    np.testing.assert_allclose(-np.array(bed), np.maximum(depth, 5.0), rtol=1e-6)
    assert main(["mesh", *SMALL, "--min-output-depth", "-1", "--out", str(tmp_path / "p")]) == 1
    assert "--min-output-depth must be a depth ≥ 0 m, got -1" in capsys.readouterr().err


def test_a_coastline_with_a_gap_is_meshed_and_the_gap_named(tmp_path, capsys):
    pytest.importorskip("pyogrio")
    import pyogrio
    import shapely

    grid = _grid(tmp_path / "g.nc")
    # the file's coast at 6°W, cut for 20 km at 56.5°N (a fjord mouth): 1/12° cells are 9.3 km
    pieces = [shapely.LineString([(-6.0, 54.0), (-6.0, 56.5)]),
              shapely.LineString([(-6.0, 56.68), (-6.0, 59.0)])]
    coast = tmp_path / "coast.geojson"
    pyogrio.raw.write(str(coast), shapely.to_wkb(np.array(pieces, dtype=object)), field_data=[],
                      fields=[], crs="EPSG:4326", driver="GeoJSON", geometry_type="LineString")
    for snap, how in (("30", "joined straight (within --coast-snap 30 km)"),
                      (None, "crossed by the bathymetry's 0 m isobath")):
        out = tmp_path / f"o{snap}"
        extra = ["--coast-snap", snap] if snap else []
        rc = main(["mesh", "--bathymetry", str(grid), "--coastline", str(coast), *extra,
                   "--quiet", "--max-passes", "1", "--format", "nc", "--out", str(out)])
        err = capsys.readouterr().err
        assert rc == 0, err
        assert len(err.splitlines()) == 1 and how in err and "20.0 km at -6.0000°E" in err
        gaps = json.loads((out / "report.json").read_text())["input"]["coastline_gaps"]
        assert len(gaps) == 1 and gaps[0]["km"] == pytest.approx(20.0, rel=1e-3)


def test_the_bundled_gshhg_cut_by_name(tmp_path, capsys, monkeypatch):
    import meshviz.cli.cmd_mesh as cli_mesh

    seen = {}

    def stop(path, bathy, snap_km=None):
        seen["path"] = path
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_mesh, "_load_coastline", stop)
    assert main(["mesh", *SMALL, "--coastline", "gshhg", "--quiet",
                 "--out", str(tmp_path / "o")]) == 130
    assert seen["path"].name == "gshhg_h_nw_europe.gmt" and seen["path"].is_file()
    assert seen["path"].parent.name == "data"  # package data, in the wheel


def test_a_missing_coastline_is_found_before_loading(tmp_path, capsys, loading_forbidden):
    assert main(["mesh", *SMALL, "--coastline", str(tmp_path / "none.shp"), "--quiet",
                 "--out", str(tmp_path / "o")]) == 1
    assert f"coastline file not found: {tmp_path / 'none.shp'}" in _one_error(capsys)
