"""TOML parameter files (meshviz.core.inputs.paramfile): lengths as bare metres or text with a
unit, the preset overridden table by table, unknown names and bad values refused naming the
file; a file written from a run's parameters reads back as the same parameters."""

from __future__ import annotations

import dataclasses

import pytest

from meshviz.core.errors import ParameterError, ReadError
from meshviz.core.inputs.paramfile import length, load_params, merged_dict
from meshviz.core.params import COARSE, FINE


@pytest.mark.parametrize("text, metres", [("6 km", 6000.0), ("6km", 6000.0), (" 0.5 Kilometres ", 500.0),
                                          ("250 m", 250.0), ("1e3 metres", 1000.0), ("25 meter", 25.0),
                                          (25000, 25000), (1.5, 1.5)])
def test_lengths(text, metres):
    assert length(text, "h_min") == metres


@pytest.mark.parametrize("text", ["6 miles", "km", "six km", "6 km 3 m"])
def test_a_length_with_no_known_unit_is_refused_naming_the_field(text):
    with pytest.raises(ParameterError, match="h_min must be a length such as 25000"):
        length(text, "h_min")


def _write(tmp_path, text):
    p = tmp_path / "p.toml"
    p.write_text(text, encoding="utf-8")
    return p


def test_the_preset_is_overridden_table_by_table(tmp_path):
    name, p = load_params(_write(tmp_path, 'preset = "fine"\n[metric]\nh_min = "1 km"\nh_max = "8 km"\n'
                                           '[mesher]\nhgrad = "off"\nmax_passes = 3\n'))
    assert name == "fine"
    assert p.metric == dataclasses.replace(FINE.metric, h_min=1000.0, h_max=8000.0)
    assert p.mesher == dataclasses.replace(FINE.mesher, hgrad=None, max_passes=3)
    assert p.domain == FINE.domain
    name, p = load_params(_write(tmp_path, "[metric]\ns = 0.2\n"), preset="coarse")
    assert name == "coarse" and p == dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, s=0.2))


def test_a_runs_parameters_read_back(tmp_path):
    import tomli_w

    params = dataclasses.replace(FINE, metric=dataclasses.replace(FINE.metric, s=0.07))
    d = {k: {f: v for f, v in sec.items() if v is not None} for k, sec in params.to_dict().items()}
    name, back = load_params(_write(tmp_path, tomli_w.dumps(d)), preset="fine")
    assert back == params


@pytest.mark.parametrize("text, needle", [
    ('preset = "medium"\n', r'unknown preset "medium" \(choose coarse, fine\)'),
    ("metric = 3\n", r"\[metric\] must be a table"),
    ('[metric]\nh_min = "6 leagues"\n', "h_min must be a length"),
    ("[metric]\nh_min = -6000\n", "h_min .* got -6000 m"),
    ("[metric]\nwidth = 3\n", "width"),
    ("[nonsense]\nx = 1\n", "nonsense"),
    ("[metric\n", "not valid TOML"),
])
def test_bad_files_are_refused_naming_the_file(tmp_path, text, needle):
    path = _write(tmp_path, text)
    with pytest.raises(ParameterError, match=needle) as info:
        load_params(path)
    assert str(path) in str(info.value)


def test_a_missing_file(tmp_path):
    with pytest.raises(ReadError, match="parameter file not found"):
        load_params(tmp_path / "none.toml")
    with pytest.raises(ReadError, match="not a file"):
        load_params(tmp_path)


def test_merged_dict_converts_without_validating():
    _, merged = merged_dict({"metric": {"h_min": "2 km", "s": "high"}})
    assert merged["metric"]["h_min"] == 2000.0 and merged["metric"]["s"] == "high"
