"""The table of tidal readers (meshviz.core.metric.tides.formats): each written layout is
detected as its own reader, a family restricts the search, and what cannot be read is named."""

from __future__ import annotations

import pytest

from meshviz.core.errors import ParameterError, ReadError
from meshviz.core.metric.tides.formats import FAMILIES, detect_format, read_currents
from meshviz.core.params import TIDE_FORMATS
from tests import synthetic_tides as syn
from tests.core.metric import _uniform_tide as tide


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    d = tmp_path_factory.mktemp("formats")
    m = tide.model(step=0.25)
    return {"tpxo-otis": syn.write_otis(m, d / "otis"), "tpxo-atlas": syn.write_atlas(m, d / "atlas"),
            "fes": syn.write_fes(m, d / "fes"), "ellipse": syn.write_ellipses(m, d / "e.nc")}


def test_each_layout_is_its_own_reader(written):
    assert FAMILIES == TIDE_FORMATS
    for name, path in written.items():
        f = detect_format(path)
        assert f.name == name
        assert detect_format(path, f.family).name == name
        c = read_currents(path, "m2", bbox=(-8.0, -5.0, 53.5, 55.0))
        assert c.format.startswith(f.family) and c.valid.any()


def test_a_family_restricts_the_search_and_failures_are_named(written, tmp_path):
    with pytest.raises(ReadError, match="not a recognised tidal file.*FES2014"):
        detect_format(written["tpxo-otis"], "fes")
    with pytest.raises(ParameterError, match=r"unknown tide format 'hamtide' \(choose tpxo, fes, ellipse\)"):
        detect_format(written["fes"], "hamtide")
    with pytest.raises(ReadError, match="tidal file or directory not found"):
        detect_format(tmp_path / "nothing")
