"""The docs agree with the runs (issue 27): every ``meshviz: error/warning`` line quoted in
docs/cli.md and docs/coastlines.md is produced, word for word, from inputs built here as the
pages describe them (short file names, run from their directory); the examples of
docs/timestep.md and docs/bathymetry.md are run and their quoted output checked, exactly where
it does not depend on the machine and within the spread the page states where it does.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely

from meshviz.cli import main
from tests.conftest import write_lonlat_grid, write_unwritten_grid

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
FAST = ["--h-min", "20", "--h-star", "20", "--h-max", "60", "--quiet"]


def quoted(page: str) -> list[str]:
    """The lines starting with "meshviz: " inside the fenced blocks of ``page``."""
    text = (DOCS / page).read_text(encoding="utf-8")
    blocks = re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S)
    return [ln.strip() for b in blocks for ln in b.splitlines() if ln.strip().startswith("meshviz: ")]


def _grid(path, hole=False):
    lon, lat = np.arange(-10.0, -2.0 + 1e-9, 1 / 12), np.arange(54.0, 59.0 + 1e-9, 1 / 12)
    z = np.where(lon[None, :] < -5, -100.0, 50.0) * np.ones((lat.size, 1))
    if hole:
        z[20:26, 30:37] = -9999.0
    return write_lonlat_grid(path, lon, lat, z)


def _lines(path, geoms, driver="ESRI Shapefile", tags=None):
    pyogrio = pytest.importorskip("pyogrio")
    g = np.asarray(geoms, dtype=object)
    data, fields = ([np.asarray(tags, np.int32)], ["PhysID"]) if tags else ([], [])
    pyogrio.raw.write(str(path), shapely.to_wkb(g), field_data=data, fields=fields,
                      crs="EPSG:4326", driver=driver, geometry_type="LineString")
    return path


def _gis_domain(path, north_gap: float):
    """The Minch drawn as four lines, coast south and east, open (100) north and west; the
    north line stops 0.0032° short of the east one, the west one starts ``north_gap``° above
    the north-west corner."""
    W, E, S, N = -7.5, -5.5, 56.0, 57.5
    feats = [((W, S), (E, S), 1), ((E, S), (E, N), 1), ((E - 0.0032, N), (W, N), 100),
             ((W, N + north_gap), (W, S), 100)]
    fc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"PhysID": t},
         "geometry": {"type": "LineString", "coordinates": [list(a), list(b)]}} for a, b, t in feats]}
    path.write_text(json.dumps(fc))
    return path


@pytest.fixture
def here(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _grid(Path("g.nc"))
    return tmp_path


def _said(capsys) -> list[str]:
    return capsys.readouterr().err.splitlines()


#: Each quoted line's scenario: (page, argv, setup). Every quoted error and warning line of the
#: page must be produced by one of them (see test_every_quoted_line_has_a_run).
def _setups():
    return {
        "h-min": ("cli.md", ["mesh", "--h-min", "-1", "--out", "o"], None),
        "cover": ("cli.md", ["mesh", "--bathymetry", "g.nc", "--domain", "wide.shp", "--quiet",
                             "--out", "o"],
                  lambda: _lines(Path("wide.shp"), [shapely.LinearRing(
                      [(-9.0, 55.0), (-1.0, 55.0), (-1.0, 58.0), (-9.0, 58.0)])])),
        "big": ("cli.md", ["mesh", "--bathymetry", "big.nc", "--quiet", "--out", "o"],
                lambda: write_unwritten_grid("big.nc", 10_000, 1.0)),
        "fine": ("cli.md", ["mesh", "--bathymetry", "fine.nc", "--quiet", "--out", "o"],
                 lambda: write_unwritten_grid("fine.nc", 6000, 3.0)),
        "floor": ("cli.md", ["mesh", "--min-output-depth", "1e9", "--out", "o"], None),
        "holes": ("cli.md", ["mesh", "--bathymetry", "holes.nc", *FAST, "--format", "nc",
                             "--out", "o"], lambda: _grid(Path("holes.nc"), hole=True)),
        "params": ("cli.md", ["mesh", "--params", "p.toml", "--h-max", "1e6", "--bbox", "-8", "-4",
                              "55", "58", "--quiet", "--max-elements", "1", "--out", "o"],
                   lambda: Path("p.toml").write_text("[metric]\nh_min = 6\n")),
        "gaps": ("coastlines.md", ["mesh", "--bathymetry", "g.nc", "--coastline", "coast.shp", *FAST,
                                   "--format", "nc", "--out", "o"],
                 lambda: _lines(Path("coast.shp"), [
                     shapely.LineString([(-6.0, 54.0), (-6.0, 56.0)]),
                     shapely.LineString([(-6.0, 56.3), (-6.0, 56.5)]),
                     shapely.LineString([(-6.0, 56.53), (-6.0, 59.0)])])),
        "crossing": ("coastlines.md", ["mesh", "--bathymetry", "g.nc", "--coastline",
                                       "coast.geojson", "--quiet", "--out", "o"],
                     lambda: _lines(Path("coast.geojson"), [
                         shapely.LineString([(-6.5, 54.0), (-5.5, 59.0)]),
                         shapely.LineString([(-5.5, 54.0), (-6.5, 59.0)])], driver="GeoJSON")),
        "cover-coast": ("coastlines.md", ["mesh", "--bathymetry", "g.nc", "--domain", "wide.shp",
                                          "--quiet", "--out", "o"],
                        lambda: _lines(Path("wide.shp"), [shapely.LinearRing(
                            [(-9.0, 55.0), (-1.0, 55.0), (-1.0, 58.0), (-9.0, 58.0)])])),
        "snap": ("coastlines.md", ["mesh", "--domain", "sea.geojson", "--tag-field", "PhysID",
                                   "--open-tags", "100", "--bathymetry", "g.nc", *FAST, "--format",
                                   "nc", "--out", "o"],
                 lambda: _gis_domain(Path("sea.geojson"), 0.0018)),
        "wide-gap": ("coastlines.md", ["mesh", "--domain", "gappy.geojson", "--tag-field", "PhysID",
                                       "--open-tags", "100", "--bathymetry", "g.nc", "--quiet",
                                       "--out", "o"],
                     lambda: _gis_domain(Path("gappy.geojson"), 0.1)),
    }


SCENARIOS = _setups()


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_a_quoted_line_is_what_the_run_says(here, capsys, name):
    page, argv, setup = SCENARIOS[name]
    if setup is not None:
        setup()
    main(argv)
    said = [ln for ln in _said(capsys) if not ln.startswith("meshviz: warning: g.nc: the bbox")]
    page_lines = quoted(page)
    assert said and all(ln in page_lines for ln in said), (said, page)


def test_the_lock_line(here, capsys):

    out = Path("out")
    out.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from meshviz.core.io.lock import output_lock\n"
         "with output_lock(sys.argv[1]):\n    print('held', flush=True); time.sleep(120)",
         str(out)], stdout=subprocess.PIPE, text=True,
        env=dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")))
    try:
        assert holder.stdout.readline() == "held\n"
        assert main(["mesh", "--quiet", "--out", "out"]) == 1
        (line,) = _said(capsys)
    finally:
        holder.kill()
        holder.wait()
    doc = [ln for ln in quoted("cli.md") if "being written by another" in ln]
    assert [re.sub(r"pid \d+", "pid N", line)] == [re.sub(r"pid \d+", "pid N", d) for d in doc]


def test_every_quoted_line_has_a_run():
    """No error or warning line quoted on these pages without a scenario above (a new quote
    needs its run here)."""
    for page in ("cli.md", "coastlines.md"):
        lines = [ln for ln in quoted(page) if ": error: " in ln or ": warning: " in ln]
        runs = sum(1 for p, _, _ in SCENARIOS.values() if p == page)
        extra = sum(1 for ln in lines if "being written by another" in ln)  # test_the_lock_line
        two = {"params": 3}  # the parameter file's run says three quoted lines
        assert len(lines) == runs + extra + sum(n - 1 for k, n in two.items()
                                                if SCENARIOS[k][0] == page), page


# ------------------------------------------------------------------ machine-dependent examples


def _numbers(line: str) -> list[float]:
    return [float(v.replace(",", "")) for v in re.findall(r"\d[\d,]*\.?\d*", line)]


@pytest.mark.slow
def test_the_timestep_example_within_its_spread(tmp_path):
    """docs/timestep.md's --dt 60 run: the same two lines, their figures within the spread the
    page states (widened by a tenth)."""
    r = subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--bbox", "-8", "-4", "55", "58",
                        "--dt", "60", "--quiet", "--out", str(tmp_path / "small")],
                       capture_output=True, text=True, timeout=600,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert r.returncode == 0, r.stderr
    run = {ln.split()[0] + ln.split()[1]: ln for ln in r.stdout.splitlines()
           if ln.startswith(("  time step", "  at Δt"))}
    text = (DOCS / "timestep.md").read_text(encoding="utf-8")
    doc = {ln.split()[0] + ln.split()[1]: ln for ln in text.splitlines()
           if ln.startswith(("  time step", "  at Δt"))}
    shape = re.compile(r"[\d,.]+")
    assert {k: shape.sub("#", v) for k, v in run.items()} == {k: shape.sub("#", v)
                                                             for k, v in doc.items()}
    spread = {"dt": (39.4, 56.6), "p1": (68.4, 77.7), "p5": (94.0, 100.1)}
    dt, p1, p5 = (float(re.search(pat, run["timestep"]).group(1)) for pat in
                  (r"Δt ≤ ([\d.]+) s", r"p1 ([\d.]+) s", r"p5 ([\d.]+) s"))
    for name, v in (("dt", dt), ("p1", p1), ("p5", p5)):
        lo, hi = spread[name]
        assert 0.9 * lo <= v <= 1.1 * hi, (name, v)
    share, count, cmax = (float(re.search(pat, run["atΔt"]).group(1)) for pat in
                          (r"([\d.]+) % of elements", r"\((\d+)\) have", r"max ([\d.]+)"))
    assert 0.0 <= share <= 1.1 * 0.68 and 0 <= count <= 1.1 * 21 and 1.0 <= cmax <= 1.1 * 2.01
    elements = int(re.search(r"  elements\s+([\d,]+)", r.stdout).group(1).replace(",", ""))
    assert 0.9 * 3057 <= elements <= 1.1 * 3111


@pytest.mark.slow
def test_the_blend_example(tmp_path):
    """docs/bathymetry.md's blend: its sea area and its sources line exactly (they come from the
    grids and the blend, not from MMG2D); its vertex counts within the spread stated."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    survey = tmp_path / "survey.nc"
    subprocess.run([sys.executable, str(DOCS / "make_survey.py"), str(survey)], check=True,
                   env=env, timeout=600, capture_output=True)
    asset = ROOT / "meshviz" / "data" / "etopo5_nw_europe.nc"
    r = subprocess.run([sys.executable, "-m", "meshviz", "mesh", "--bbox", "-8", "-4", "55", "58",
                        "--bathymetry", str(asset), "--bathymetry", str(survey), "--blend", "10",
                        "--quiet", "--out", str(tmp_path / "two")],
                       capture_output=True, text=True, timeout=600, env=env)
    assert r.returncode == 0, r.stderr
    text = (DOCS / "bathymetry.md").read_text(encoding="utf-8")
    for key in ("  sea area", "  sources"):
        (ran,) = [ln for ln in r.stdout.splitlines() if ln.startswith(key)]
        assert ran in text.splitlines(), ran
    first = r.stdout.splitlines()[0]
    assert "the bundled ETOPO-5 grid is blended with survey.nc" in first
    vertices = int(re.search(r"  vertices\s+([\d,]+)", r.stdout).group(1).replace(",", ""))
    lo, hi = (int(re.sub(r"[ ,]", "", v)) for v in re.search(
        r"with the survey ([\d ,]+)–([\d ,]+) vertices", text).groups())
    assert 0.95 * lo <= vertices <= 1.05 * hi
