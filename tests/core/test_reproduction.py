"""The paper's coarse mesh (Table 1) from the bundled ETOPO-5 asset, and its sea (section 4)."""

import numpy as np
import pytest

from meshviz.core.mesh import OPEN
from meshviz.core.params import COARSE, FINE, TABLE1
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


@pytest.fixture(scope="module")
def prepared(asset):
    return prepare(asset, COARSE)


@pytest.fixture(scope="module")
def coarse(prepared):
    return drain(iter_run(prepared, COARSE))


def test_sea_area_islands_and_open_boundary(prepared):
    sea = prepared.sea
    assert 3.1e12 <= sea.area <= 3.2e12  # m²; the paper: 3.1·10⁶ km²
    assert sea.dropped_bodies >= 1  # the Mediterranean corner at 43°N (and lakes)
    assert sea.dropped_bodies_area > 2e10
    # Euler on Table 1 gives 26 holes (coarse) and 45 (fine); islands ≥ h_min² reproduce both
    assert len(prepared.domain(COARSE.metric).islands) == 26
    assert len(prepared.domain(FINE.metric).islands) == 45
    lonlat = sea.exterior.lonlat[sea.exterior.tags == OPEN]
    assert np.isclose(lonlat[:, 0].min(), prepared.bathymetry.bbox[0])  # open along 20°W
    assert np.isclose(lonlat[:, 1].max(), prepared.bathymetry.bbox[3])  # and 63°N


def test_coarse_column_of_table1(coarse):
    m = coarse.mesh
    ref = TABLE1["coarse"]
    assert abs(m.n_vertices / ref["vertices"] - 1) <= 0.15
    s = coarse.quality.summary()
    assert s["beta"]["mean"] >= ref["beta"]
    assert s["gamma"]["mean"] >= ref["gamma"]
    # Euler: V − E + F = 1 − holes for a connected planar mesh
    holes = len(coarse.domain.islands)
    assert m.n_vertices - len(m.edges()) + m.n_elements == 1 - holes


def test_coarse_mesh_is_valid(coarse):
    m = coarse.mesh
    assert m.areas().min() > 0
    assert coarse.meshed.boundary.max_deviation <= COARSE.mesher.hausdorff
