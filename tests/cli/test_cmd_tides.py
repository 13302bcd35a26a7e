"""``meshviz mesh --tides``: the flags reach the metric and report.json; bad input is one line."""

from __future__ import annotations

import json

import pytest

from meshviz.cli import main
from tests import synthetic_tides as syn

SMALL = ["--h-min", "4", "--h-star", "4", "--h-max", "20", "--quiet"]


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    d = tmp_path_factory.mktemp("cli_tides")
    bathy, model = syn.channel_case()
    syn.write_bathymetry(bathy, d / "bathy.nc")
    syn.write_atlas(model, d / "tpxo")
    return d


@pytest.mark.slow
def test_mesh_with_tides_reports_them(case, capsys):
    out = case / "out"
    argv = ["mesh", "--bathymetry", str(case / "bathy.nc"), "--tides", str(case / "tpxo"),
            "--tide-format", "tpxo", "--tidal-fraction", "0.5", *SMALL, "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    # the headline stays the paper's metric; the intersection MMG2D got is reported second
    assert "against the paper's metric:" in printed
    assert "against the mesher's, the paper's ∩ the tidal metric: " in printed
    assert "tides      m2 from tpxo-atlas" in printed
    r = json.loads((out / "report.json").read_text())
    assert r["gauges"]["mesher"]["beta"]["mean"] > r["gauges"]["paper"]["beta"]["mean"]
    assert r["tides"]["mesher_metric"].startswith("paper ∩ tidal")
    assert r["parameters"]["tides"]["tidal_fraction"] == 0.5
    assert r["tides"]["format"] == "tpxo-atlas"
    assert "transport" in r["tides"]["read_as"]
    assert r["tides"]["anisotropy_max"] == pytest.approx(10.0, rel=0.01)  # 0.5 · 20, the cap
    plain = case / "plain"
    assert main(["mesh", "--bathymetry", str(case / "bathy.nc"), *SMALL, "--out", str(plain)]) == 0
    assert "against the paper's metric:" in capsys.readouterr().out
    assert json.loads((plain / "report.json").read_text())["tides"] is None
    assert r["counts"]["elements"] > 1.5 * json.loads((plain / "report.json").read_text())["counts"]["elements"]


@pytest.mark.parametrize("extra, message", [
    (["--tides", "no/such/dir"], "not found"),
    (["--tides", "{tpxo}", "--tide-format", "fes"], "not a recognised tidal file"),
    (["--tides", "{tpxo}", "--constituent", "k1"], "k1"),
    (["--tides", "{tpxo}", "--tidal-fraction", "0"], "--tidal-fraction"),
    (["--tides", "{tpxo}", "--tidal-blend", "500"], "blend_width"),
])
def test_bad_tide_input_is_one_line_and_writes_nothing(case, capsys, extra, message):
    out = case / "bad"
    extra = [a.replace("{tpxo}", str(case / "tpxo")) for a in extra]
    assert main(["mesh", "--bathymetry", str(case / "bathy.nc"), *extra, *SMALL, "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("meshviz: error:") and message in err[0]
    assert not out.exists()
