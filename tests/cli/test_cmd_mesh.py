"""The ``meshviz`` command line: one full coarse run (subprocess) and fast in-process checks."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest

from meshviz.cli import main
from meshviz.core.params import PRESETS, TABLE1
from tests.machine import scaled

ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--bbox", "-8", "-4", "55", "58"]
MESH_FILES = ("mesh.nc", "mesh.msh", "mesh.vtu", "report.json")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


# --------------------------------------------------------------------------------------------
# the full coarse job, once


@pytest.fixture(scope="module")
def coarse(coarse_job):
    return coarse_job


def test_coarse_files_and_output(coarse):
    out, proc, report = coarse
    for name in MESH_FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "temporary files left"
    assert "Traceback" not in proc.stderr
    # not a TTY: plain progress lines, with passes, vertices, elements, seconds
    lines = proc.stderr.splitlines()
    assert "\r" not in proc.stderr
    assert any("pass 1/" in ln and "vertices" in ln and "elements" in ln and ln.endswith(" s")
               for ln in lines)
    # summary on stdout
    assert "Table 1" in proc.stdout and "mesh.nc" in proc.stdout and "β" in proc.stdout
    assert f"{report['counts']['vertices']:,}" in proc.stdout


def test_coarse_report_structure(coarse):
    out, _, r = coarse
    assert set(r) >= {"report_version", "versions", "command", "parameters", "input", "counts",
                      "gauges", "anisotropy", "hydrostatic", "table1", "boundary", "passes",
                      "timings", "files"}
    v = r["versions"]
    for key in ("meshviz", "python", "numpy", "mmgpy", "mmg", "pyproj"):
        assert key in v
    assert r["command"]["argv"][:3] == ["mesh", "--preset", "coarse"]
    assert r["parameters"] == json.loads(json.dumps(PRESETS["coarse"].to_dict()))
    assert r["preset"] == "coarse"
    inp = r["input"]
    assert inp["bathymetry"].endswith("etopo5_nw_europe.nc")
    assert inp["bbox_requested"] is None and len(inp["bbox"]) == 4
    assert inp["grid_shape"] == [241, 396]
    assert inp["crs_epsg"] == 32630 and "UTM" in inp["crs"]
    c = r["counts"]
    assert c["boundary_edges"] == c["boundary_edges_coast"] + c["boundary_edges_open"]
    assert c["boundary_edges_open"] > 0 and c["boundary_edges_coast"] > 0
    assert c["islands_kept"] >= 1 and c["islands_dropped"] >= 0 and c["water_bodies_dropped"] >= 0
    assert 1e6 < c["sea_area_km2"] < 1e7
    assert c["uniform_grid_squares"] == round(c["sea_area_km2"] / 36.0)
    assert 0.5 < c["elements"] / c["predicted_elements"] < 2
    # Euler: V - E + F = 1 - (holes) for a planar triangulation with islands as holes
    assert c["vertices"] - c["edges"] + c["elements"] == 1 - c["islands_kept"]
    g = r["gauges"]["paper"]
    for key in ("beta", "gamma"):
        assert {"mean", "min", "p1", "p5", "p50", "histogram"} <= set(g[key])
        assert len(g[key]["histogram"]) == 50
    assert 0.7 < g["beta"]["mean"] <= 1
    assert r["gauges"]["mesher"] is None  # MMG2D is handed the paper's metric itself
    names = [a["name"] for a in r["anisotropy"]]
    assert names[:5] == ["hebridean-slope", "anton-dohrn", "rockall", "porcupine-bank", "biscay-slope"]
    for a in r["anisotropy"]:
        assert {"h_perp_min_km", "h_perp_p5_km", "r_p90", "r_p99"} <= set(a["mesh"]) <= set(a["metric"]) | {"count"}
    h = r["hydrostatic"]
    assert 0 <= h["share_le_s"] <= h["share_le_2s"] <= 1 and h["s"] == 0.3 and len(h["bands"]) == 7
    t1 = r["table1"]
    assert t1["preset"] == "coarse" and t1["parameters_match_preset"] and t1["whole_grid"]
    for key in ("vertices", "elements", "edges", "beta", "gamma"):
        row = t1["rows"][key]
        assert row["paper"] == TABLE1["coarse"][key]
        assert math.isclose(row["rel_diff"], (row["ours"] - row["paper"]) / row["paper"])
    assert abs(t1["rows"]["elements"]["rel_diff"]) < 0.5
    b = r["boundary"]
    assert b["hausdorff"] == 0.25 and 0 <= b["first_discretisation_max_deviation"] <= 0.25 + 1e-9
    assert {"split", "refused", "max_deviation", "off_isobath"} <= set(b["coast_fit"])
    assert r["passes"] and all({"pass", "vertices", "elements"} <= set(p) for p in r["passes"])
    # after the last pass the coast fit inserts isobath vertices and merges pins; then the
    # optimiser adds and removes interior vertices only, each changing the triangles by two
    # (Euler), and the patches meshed again change both by what they say
    fit, opt = b["coast_fit"], r["optimised"]
    rw = opt["rework"]
    assert opt["region_elements"] == fit["elements"]
    dv = opt["vertices_added"] - opt["vertices_removed"]
    assert c["vertices"] == fit["vertices"] + dv + rw["vertices_added"]
    assert c["elements"] == fit["elements"] + 2 * dv + rw["elements_added"]
    # a patch with its coast held is a disc meshed again inside a fixed rim: two triangles a vertex
    assert rw["coast_free"] or rw["elements_added"] == 2 * rw["vertices_added"]
    assert b["within_bound"]
    assert r["timings"]["total"] > 0 and "load" in r["timings"] and "write" in r["timings"]
    assert {Path(p).name for p in r["files"].values()} == set(MESH_FILES)


def test_coarse_netcdf_counts_match_report(coarse):
    out, _, r = coarse
    c = r["counts"]
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        assert len(ds.dimensions["node"]) == c["vertices"]
        assert len(ds.dimensions["face"]) == c["elements"]
        assert len(ds.dimensions["edge"]) == c["edges"]
        assert len(ds.dimensions["boundary"]) == c["boundary_edges"]
        for name in ("node_metric", "node_depth", "node_h_par", "node_h_perp", "face_beta"):
            assert f"mesh_{name}" in ds.variables, name
        assert ds.variables["mesh_node_metric"].shape[0] == c["vertices"]
        beta = ds.variables["mesh_face_beta"][:]
        assert beta.shape == (c["elements"],)
        assert math.isclose(float(np.mean(beta)), r["gauges"]["paper"]["beta"]["mean"], rel_tol=1e-6)
        assert json.loads(ds.getncattr("parameters")) == r["parameters"]


def test_coarse_msh_physical_groups(coarse):
    meshio = pytest.importorskip("meshio")
    out, _, r = coarse
    m = meshio.read(out / "mesh.msh")
    # the coast, and the open boundary by side of the bbox (the paper's box is open on all four)
    assert {k: v.tolist() for k, v in m.field_data.items()} == {
        "coast": [1, 1], "open-west": [11, 1], "open-south": [12, 1], "open-east": [13, 1],
        "open-north": [14, 1], "sea": [3, 2]}
    assert len(m.points) == r["counts"]["vertices"]
    tri = sum(len(b.data) for b in m.cells if b.type == "triangle")
    lines = sum(len(b.data) for b in m.cells if b.type == "line")
    assert tri == r["counts"]["elements"]
    assert lines == r["counts"]["boundary_edges"]
    # each open side's lines lie on that side (lon/lat of their nodes, from mesh.nc)
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon, lat = ds["mesh_node_lon"][:], ds["mesh_node_lat"][:]
    w, e, s, n = r["input"]["bbox"]
    on = {11: lambda x, y: np.abs(x - w) < 0.1, 12: lambda x, y: np.abs(y - s) < 0.1,
          13: lambda x, y: np.abs(x - e) < 0.1, 14: lambda x, y: np.abs(y - n) < 0.1}
    for block, phys in zip(m.cells, m.cell_data["gmsh:physical"]):
        if block.type == "line" and phys[0] in on:
            x, y = lon[block.data].mean(axis=1), lat[block.data].mean(axis=1)
            assert on[phys[0]](x, y).all(), phys[0]
    # the report's open segments add up to its open boundary
    opens = r["open_segments"]
    assert [o["name"] for o in opens] == ["open-west", "open-south", "open-east", "open-north"]
    assert sum(o["nodes"] - o["strings"] for o in opens) == r["counts"]["boundary_edges_open"]


def test_info_on_outputs_and_asset(coarse, capsys):
    out, _, r = coarse
    assert main(["info", str(out / "mesh.nc"), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["kind"] == "mesh" and info["n_vertices"] == r["counts"]["vertices"]
    assert info["tag_counts"]["open"] == r["counts"]["boundary_edges_open"]
    assert main(["info", str(out / "mesh.msh")]) == 0
    text = capsys.readouterr().out
    assert "kind: mesh" in text and f"elements: {r['counts']['elements']:,} triangles" in text
    assert main(["info", r["input"]["bathymetry"]]) == 0
    text = capsys.readouterr().out
    assert "kind: bathymetry" in text and "shape: 241 × 396 (lat × lon)" in text
    assert "bbox (W E S N): W -19.9969° E 12.9168° S 43° N 63°" in text


# --------------------------------------------------------------------------------------------
# fast in-process runs on a small bbox


def test_small_run_in_process_and_overrides(tmp_path, capsys):
    toml = tmp_path / "p.toml"
    toml.write_text('[metric]\nh_min = 5000.0\n[mesher]\nhgrad = "off"\nmax_passes = 3\n')
    out = tmp_path / "o"
    rc = main(["mesh", *SMALL, "--params", str(toml), "--h-max", "30", "--max-passes", "2",
               "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    r = json.loads((out / "report.json").read_text())
    p = r["parameters"]
    assert p["metric"]["h_min"] == 5000.0           # from the TOML
    assert p["metric"]["h_max"] == 30_000.0         # flag, km -> m
    assert p["mesher"]["max_passes"] == 2           # flag beats TOML
    assert p["metric"]["h_star"] == 6000.0          # preset
    assert r["table1"]["parameters_match_preset"] is False
    assert r["table1"]["whole_grid"] is False
    assert r["input"]["bbox_requested"] == [-8.0, -4.0, 55.0, 58.0]
    assert "sub-region" in cap.out and "vertices" in cap.out


def test_toml_preset_key_and_quiet(tmp_path, capsys):
    toml = tmp_path / "p.toml"
    # the fine preset's s = 0.05, with sizes that keep the run small (was 18 s under load)
    toml.write_text('preset = "fine"\n[metric]\nh_min = 8000.0\nh_star = 8000.0\nh_max = 30000.0\n'
                    'max_anisotropy = 3.0\n')
    out = tmp_path / "o"
    rc = main(["mesh", *SMALL, "--params", str(toml), "--max-passes", "1", "--quiet",
               "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0 and cap.err == ""
    r = json.loads((out / "report.json").read_text())
    assert r["preset"] == "fine" and r["parameters"]["metric"]["s"] == 0.05


def test_write_failure_leaves_no_files(tmp_path, capsys, monkeypatch):
    import meshviz.core.io as io
    from meshviz.core.errors import WriteError

    real = io.write_mesh

    def failing(path, mesh, **kw):
        if Path(path).suffix == ".vtu":
            raise WriteError(f"cannot write {path}: disk full (simulated)")
        return real(path, mesh, **kw)

    monkeypatch.setattr(io, "write_mesh", failing)
    out = tmp_path / "o"
    out.mkdir()
    rc = main(["mesh", *SMALL, "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1
    assert err.count("\n") == 1 and err.startswith("meshviz: error: ") and "disk full" in err
    assert list(out.iterdir()) == []


def test_interrupt_exit_130(tmp_path, capsys, monkeypatch):
    import meshviz.core.pipeline as pipeline

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "prepare", interrupted)
    out = tmp_path / "o"
    rc = main(["mesh", *SMALL, "--quiet", "--out", str(out)])
    assert rc == 130
    assert capsys.readouterr().err == "meshviz: interrupted\n"
    assert not out.exists() or not any(out.iterdir())


# --------------------------------------------------------------------------------------------
# bad inputs: exit 1, one line, no traceback, no mesh files


def _nc(path: Path, *, variable="elevation", values=None, two_d=True):
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lon", 5)
        ds.createDimension("lat", 4)
        lon = ds.createVariable("lon", "f8", ("lon",))
        lon.units = "degrees_east"
        lon[:] = np.linspace(-8, -4, 5)
        lat = ds.createVariable("lat", "f8", ("lat",))
        lat.units = "degrees_north"
        lat[:] = np.linspace(55, 58, 4)
        if two_d:
            v = ds.createVariable(variable, "f4", ("lat", "lon"), fill_value=-9999.0)
            v.units = "m"
            v[:] = np.full((4, 5), -50.0) if values is None else values
        else:
            ds.createVariable("station", "f4", ("lon",))[:] = np.arange(5.0)
    return path


def _bad_cases(tmp: Path):
    text = tmp / "text.nc"
    text.write_text("this is not netCDF\n")
    novar = _nc(tmp / "novar.nc", two_d=False)
    nan = _nc(tmp / "nan.nc", values=np.ma.masked_all((4, 5)))
    return {
        "missing file": (["--bathymetry", str(tmp / "nope.nc")], "not found"),
        "not netcdf": (["--bathymetry", str(text)], "not a readable netcdf"),
        "no depth variable": (["--bathymetry", str(novar)], "no elevation/depth variable"),
        "bbox outside grid": (["--bbox", "100", "110", "0", "10"], "bbox"),
        "all land": (["--bbox", "8", "12", "45.5", "47.5"], "no sea"),
        "nan only": (["--bathymetry", str(nan)], "missing values"),
        "h_min > h_max": (["--h-min", "40", "--h-max", "20", *SMALL], "h_min (40 km) must not exceed h_max"),
        "zero h*": (["--h-star", "0", *SMALL], "--h-star must be a positive number (km), got 0"),
        "negative h_min": (["--h-min", "-1", *SMALL], "--h-min must be a positive number (km), got -1"),
        "zero s": (["--s", "0", *SMALL], "--s must be a positive"),
        "negative s": (["--s", "-0.1", *SMALL], "--s must be a positive"),
        "nan D*": (["--D-star", "nan", *SMALL], "--d-star must be a positive"),
        "hgrad <= 1": (["--hgrad", "0.5", *SMALL], '--hgrad must be a number > 1 or "off", got 0.5'),
        "max anisotropy < 1": (["--max-anisotropy", "0.5", *SMALL],
                               "--max-anisotropy must be a number ≥ 1, got 0.5"),
        "bad crs": (["--crs", "EPSG:4326", *SMALL], "not projected"),
        "unknown crs": (["--crs", "EPSG:999999", *SMALL], "unknown crs"),
        "budget": (["--preset", "fine", "--max-elements", "100000"], "budget of 100,000"),
        "missing params file": (["--params", str(tmp / "nope.toml"), *SMALL], "parameter file not found"),
    }


NAMES = ["missing file", "not netcdf", "no depth variable", "bbox outside grid", "all land",
         "nan only", "h_min > h_max", "zero h*", "negative h_min", "zero s", "negative s",
         "nan D*", "hgrad <= 1", "max anisotropy < 1", "bad crs", "unknown crs", "budget",
         "missing params file"]


@pytest.mark.parametrize("name", NAMES)
def test_bad_input(name, tmp_path, capsys):
    args, needle = _bad_cases(tmp_path)[name]
    out = tmp_path / "out"
    rc = main(["mesh", *args, "--quiet", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1, err
    assert err.count("\n") == 1 and err.startswith("meshviz: error: "), err
    assert needle.lower() in err.lower(), err
    assert "Traceback" not in err
    assert not out.exists() or not [p for p in out.iterdir() if p.name in MESH_FILES]


def test_budget_fails_fast_with_progress(tmp_path, capsys):
    # "fast" is checked by what ran (no remeshing line), not by a clock: no timing assertions.
    out = tmp_path / "out"
    rc = main(["mesh", "--preset", "fine", "--max-elements", "100000", "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 1
    lines = err.splitlines()
    assert [ln for ln in lines if "error" in ln] == [lines[-1]]
    assert "budget" in lines[-1] and "predict" in lines[-1]
    assert not any("remesh" in ln for ln in lines)  # refused before meshing
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.parametrize("content, needle", [
    ("[metric\nh_min = 1", "not valid toml"),
    ("[metric]\nh_minimum = 1.0\n", "unknown metric parameter"),
    ("[mesh]\nx = 1\n", "unknown parameter section"),
    # booleans are not numbers; units must be lengths; sections must be tables
    ("[metric]\nh_min = true\n", "h_min must be a positive number, got true"),
    ("[mesher]\nmax_passes = true\n", "max_passes must be an integer in 1..20, got true"),
    ("[metric]\nh_min = \"6 furlongs\"\n", 'got "6 furlongs"'),
    ("metric = 5\n", "[metric] must be a table, got 5"),
])
def test_bad_params_file(tmp_path, capsys, content, needle):
    toml = tmp_path / "p.toml"
    toml.write_text(content)
    rc = main(["mesh", *SMALL, "--params", str(toml), "--quiet", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 1 and err.count("\n") == 1 and needle in err.lower(), err


def test_out_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    rc = main(["mesh", *SMALL, "--quiet", "--out", str(f)])
    err = capsys.readouterr().err
    assert rc == 1 and err.count("\n") == 1 and "not a directory" in err


def test_usage_errors_exit_2_with_one_line(capsys):
    for argv, needle in ((["mesh", "--preset", "medium", "--out", "x"], "invalid choice: 'medium'"),
                         (["mesh"], "--out"),  # --out is required
                         ([], "COMMAND"),
                         (["mesh", "--h-min", "abc", "--out", "x"], "--h-min")):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "error: " in err and needle in err, err
        assert "usage:" not in err and err.rstrip().endswith("--help)")


def test_help_gives_units_and_defaults(capsys):
    assert main(["mesh", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for needle in ("km", "--h-star KM", "6 coarse / 0.5 fine", "38 coarse / 5 fine",
                   "0.3 coarse / 0.05 fine", "25 coarse / 10 fine", "off"):
        assert needle in text, needle


def test_info_errors(tmp_path, capsys):
    assert main(["info", str(tmp_path / "nope.nc")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such file" in err
    bad = tmp_path / "bad.msh"
    bad.write_text("garbage\n")
    assert main(["info", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("meshviz: error: ")


def test_gui_without_gui_extra(capsys, monkeypatch):
    # Make the GUI package unimportable whatever is installed.
    monkeypatch.setitem(sys.modules, "meshviz.ui.launch", None)
    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    assert main(["gui", "--preset", "fine"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "pip install 'meshviz[gui]'" in err


def test_gui_passes_options(capsys, monkeypatch):
    import types

    seen = {}
    mod = types.ModuleType("meshviz.ui.launch")
    mod.LaunchOptions = lambda **kw: kw  # the options as given, not validated here
    mod.launch = lambda options: seen.update(options) or 0
    monkeypatch.setitem(sys.modules, "meshviz.ui.launch", mod)
    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    rc = main(["gui", "--preset", "fine", "--bbox", "-8", "-4", "55", "58", "--crs", "EPSG:32630",
               "--layers", "metric,mesh", "--camera", "north", "--screenshot", "a.png",
               "--scale", "2", "--caption", "--view-bbox", "-6", "-5", "56", "57"])
    assert rc == 0
    assert seen == {"preset": "fine", "bathymetry": None, "bbox": [-8.0, -4.0, 55.0, 58.0],
                    "params_file": None, "layers": ["metric", "mesh"], "camera": "north",
                    "screenshot": "a.png", "scale": 2, "crs": "EPSG:32630", "coastline": None,
                    "caption": True, "view_bbox": [-6.0, -5.0, 56.0, 57.0], "tides": None,
                    "blend_km": None, "grid_spacing_km": None}
    # several bathymetries, blended as meshviz mesh blends them, and the grid's spacing (issue 27)
    a, b = Path(__file__), Path(__file__).with_name("test_cmd_info.py")  # files that exist
    assert main(["gui", "--bathymetry", str(a), "--bathymetry", str(b), "--blend", "5",
                 "--grid-spacing", "2", "--screenshot", "a.png"]) == 0
    assert seen["bathymetry"] == [str(a), str(b)] and seen["blend_km"] == 5.0
    assert seen["grid_spacing_km"] == 2.0
    assert main(["gui", "--bathymetry", str(a), "--blend", "5"]) == 1
    assert capsys.readouterr().err == "meshviz: error: --blend needs two or more --bathymetry files\n"


def test_mesh_does_not_import_qt(tmp_path):
    code = ("import sys; from meshviz.cli import main; "
            f"rc = main(['mesh', '--bbox', '-8', '-4', '55', '58', '--quiet', "
            f"'--out', {str(tmp_path / 'o')!r}]); "
            "assert rc == 0, rc; "
            "bad = [m for m in sys.modules if m.startswith(('PySide6', 'PyQt', 'meshviz.ui'))]; "
            "assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=_env(),
                          cwd=str(ROOT), timeout=scaled(120))
    assert proc.returncode == 0, proc.stderr


def test_progress_line_tty_and_plain():
    import io

    from meshviz.cli import ProgressLine
    from meshviz.core.meshing.mesher import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    s = Tty()
    p = ProgressLine(s)
    p.progress(Progress("remesh", 2, 4, 30_000, 57_000, 6.5, ""))
    p.progress(Progress("quality", 6.5, 0, 30_000, 57_000, 7.0, ""))  # float step, total 0
    p.close()
    text = s.getvalue()
    assert text.startswith("\rmeshviz: remesh") and "pass 2/4" in text and "30,000 vertices" in text
    assert text.count("\r") == 2 and text.endswith("\n") and text.count("\n") == 1
    plain = io.StringIO()
    q = ProgressLine(plain)
    q.progress(Progress("remesh", 1, 4, 10, 12, 1.0, ""))
    q.close()
    assert "\r" not in plain.getvalue() and plain.getvalue().count("\n") == 1


def test_gui_screenshot_must_be_png(capsys):
    # refused before Qt is touched: a .jpg would hold PNG bytes
    assert main(["gui", "--screenshot", "map.jpg"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--screenshot must name a .png file, got map.jpg" in err
