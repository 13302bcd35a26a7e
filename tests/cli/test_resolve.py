"""The parameters of a run (meshviz.cli.resolve): the preset, then ``--params``, then the flags,
later winning; flags in km are metres in the core; a bad value is refused naming the flag and
the unit the user typed; an implausible one warned about in the user's own words."""

from __future__ import annotations

import pytest

from meshviz.cli import build_parser
from meshviz.cli.resolve import resolve_params
from meshviz.core.errors import MeshvizWarning, ParameterError
from meshviz.core.params import COARSE, FINE


def _args(*argv):
    return build_parser().parse_args(["mesh", *argv, "--out", "x"])


def test_preset_then_file_then_flags(tmp_path):
    toml = tmp_path / "p.toml"
    toml.write_text('preset = "fine"\n[metric]\nh_min = "2 km"\nh_max = 20000\ns = 0.2\n')
    name, p = resolve_params(_args("--params", str(toml), "--s", "0.1"))
    assert name == "fine"
    assert p.metric.h_min == 2000.0 and p.metric.h_max == 20000.0  # the file's, in metres
    assert p.metric.s == 0.1  # the flag wins over the file
    assert p.metric.D_star == FINE.metric.D_star  # the preset's where nothing else says
    name, p = resolve_params(_args("--preset", "coarse", "--params", str(toml)))
    assert name == "coarse" and p.metric.D_star == COARSE.metric.D_star and p.metric.h_min == 2000.0


def test_flags_in_km_and_m_reach_the_core_in_metres():
    _, p = resolve_params(_args("--h-star", "7", "--h-min", "5.5", "--h-max", "40", "--D-star", "30",
                                "--depth-min", "12", "--max-passes", "2", "--fixed-coast", "--no-optimise",
                                "--hgrad", "1.5", "--crs", "EPSG:32630"))
    m = p.metric
    assert (m.h_star, m.h_min, m.h_max, m.D_star, m.depth_min) == (7000.0, 5500.0, 40000.0, 30.0, 12.0)
    assert p.mesher.max_passes == 2 and p.mesher.move_coast is False and p.mesher.optimise is False
    assert p.mesher.hgrad == 1.5 and p.domain.crs == "EPSG:32630"
    _, p = resolve_params(_args())
    assert p == COARSE


@pytest.mark.parametrize("argv, message", [
    (["--h-min", "-2"], "--h-min must be a positive number (km), got -2"),
    (["--h-min", "50", "--h-max", "40"], "h_min (50 km) must not exceed h_max (40 km)"),
    (["--max-passes", "30"], "--max-passes"),
])
def test_a_bad_flag_is_named_with_its_unit(argv, message):
    with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        resolve_params(_args(*argv))


def test_a_bad_value_in_the_file_names_the_file(tmp_path):
    toml = tmp_path / "bad.toml"
    toml.write_text("[metric]\ns = -1\n")
    with pytest.raises(ParameterError, match="bad.toml"):
        resolve_params(_args("--params", str(toml)))


def test_implausible_values_are_warned_about_as_written(tmp_path):
    with pytest.warns(MeshvizWarning, match=r"--h-min 0\.006 km is under 10 m, an implausible element size"):
        resolve_params(_args("--h-min", "0.006", "--h-star", "6"))
    toml = tmp_path / "p.toml"
    toml.write_text("[metric]\nh_min = 6\n")
    with pytest.warns(MeshvizWarning, match=r'p\.toml: h_min = 6 is 6 m \(bare numbers in a parameter '
                                            r'file are metres\), under 10 m.*write h_min = "6 km"'):
        resolve_params(_args("--params", str(toml)))
