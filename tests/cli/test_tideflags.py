"""The tide flags (meshviz.cli.tideflags): what the help says the defaults are is TideParams',
values reach the core in metres and m/s, bad ones are refused naming the flag and unit."""

from __future__ import annotations

import dataclasses

import pytest

from meshviz.cli import build_parser
from meshviz.cli.tideflags import NUMBERS, apply, tide_params
from meshviz.core.errors import ParameterError
from meshviz.core.params import TideParams


def _args(*argv):
    return build_parser().parse_args(["mesh", *argv, "--out", "x"])


def test_the_flags_reach_the_tide_parameters():
    args = _args("--tides", "m.nc", "--tide-format", "fes", "--constituent", "S2", "--tidal-fraction", "0.3",
                 "--tidal-depth", "150", "--tidal-blend", "0", "--tidal-isotropy", "1.5",
                 "--tidal-min-speed", "0.05")
    t = tide_params(args)
    assert t == TideParams(path="m.nc", format="fes", constituent="S2", tidal_depth=150.0, blend_width=0.0,
                           tidal_fraction=0.3, isotropy_threshold=1.5, min_speed=0.05)
    merged = {}
    apply(_args(), merged)
    assert merged == {"tides": {}}  # nothing given, nothing set
    base = TideParams(path="old", tidal_fraction=0.4)
    assert tide_params(_args("--tidal-depth", "120"), base) == dataclasses.replace(base, tidal_depth=120.0)


@pytest.mark.parametrize("flag, value, words", [
    ("--tidal-fraction", "0", "--tidal-fraction must be a number > 0, got 0"),
    ("--tidal-depth", "-5", "--tidal-depth must be a number > 0 (m), got -5"),
    ("--tidal-blend", "-1", "--tidal-blend must be a number ≥ 0 (m), got -1"),
    ("--tidal-min-speed", "inf", "--tidal-min-speed must be a number ≥ 0 (m/s), got inf"),
])
def test_bad_values_name_the_flag_and_unit(flag, value, words):
    with pytest.raises(ParameterError, match=words.replace("(", r"\(").replace(")", r"\)")):
        tide_params(_args(flag, value))


def test_the_help_gives_the_dataclass_defaults():
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        try:
            build_parser().parse_args(["mesh", "--help"])
        except SystemExit:
            pass
    text = " ".join(out.getvalue().split())
    d = TideParams()
    for key, flag, _unit, _positive in NUMBERS.values():
        start = text.index(flag + " ", text.index("tides (section 5"))
        assert f"(default: {getattr(d, key):g})" in text[start:start + 300], flag
    assert f"(default: {d.constituent})" in text
