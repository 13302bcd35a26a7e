"""TPXO OTIS binaries (meshviz.core.metric.tides.otis): big-endian Fortran records written by
tests/synthetic_tides.py; transports on the C-grid faces divided by the mean depth of the two
cells, a uniform current read back as itself over a depth that varies across every cell."""

from __future__ import annotations

import pytest

from meshviz.core.errors import ReadError
from meshviz.core.metric.tides import otis
from tests import synthetic_tides as syn
from tests.core.metric import _uniform_tide as tide


@pytest.fixture(scope="module")
def path(tmp_path_factory):
    return syn.write_otis(tide.model(), tmp_path_factory.mktemp("otis"))


def test_a_uniform_current_over_varying_depths(path):
    assert otis.detect(path)
    tide.check(otis.read(path, "m2"))
    tide.check(otis.read(path, "s2"), scale=0.5)


def test_a_bbox_reads_its_part(path):
    c = otis.read(path, "m2", bbox=(-7.0, -6.0, 54.0, 55.0))
    assert c.lon.min() >= -7.5 - 1e-9 and c.lon.max() <= -5.5 + 1e-9
    assert c.lat.min() >= 53.5 - 1e-9 and c.lat.max() <= 55.5 + 1e-9
    assert c.valid.all()


def test_a_constituent_the_model_has_not_is_refused(path):
    with pytest.raises(ReadError, match="k1"):
        otis.read(path, "k1")
