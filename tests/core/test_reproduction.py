"""The paper's coarse mesh (Table 1, Fig. 4) from the bundled ETOPO-5 asset, judged against the
paper's metric; and its sea (section 4)."""

import numpy as np
import pytest

from meshviz.core.mesh import OPEN
from meshviz.core.params import COARSE, FINE, TABLE1


@pytest.fixture(scope="module")
def report(coarse_job):
    return coarse_job[2]


def test_sea_area_islands_and_open_boundary(coarse_prepared):
    prepared = coarse_prepared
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


def test_coarse_counts_of_table1(report):
    c = report["counts"]
    for key in ("vertices", "elements", "edges"):
        # measured +2.5 % in elements (Table 1's 55 209; 55 791–56 765 over last-bit changes)
        assert abs(c[key] / TABLE1["coarse"][key] - 1) <= 0.05, key
    # Euler: V − E + F = 1 − holes for a connected planar mesh
    assert c["vertices"] - c["edges"] + c["elements"] == 1 - c["islands_kept"]


def test_coarse_gauges_against_the_paper_metric(report):
    g = report["gauges"]["paper"]
    assert g["beta"]["mean"] >= TABLE1["coarse"]["beta"]  # 0.83; measured 0.864
    # Table 1's γ = 0.87: 0.8673–0.8723 over last-bit changes (test_tail_and_timestep's
    # test_gamma holds it from outside at 0.866)
    assert g["gamma"]["mean"] >= 0.85
    assert g["edges_in_unit_band"] >= 0.935  # measured 0.955
    # measured 36–77 (0.06–0.14 %) over ten last-bit changes of the metric; MMG2D's mesh
    # alone has ≈ 1 200 (2.2 %); with the optimiser's guard at the centroid alone (an older
    # optimiser) 246–329: the corners' metric in the guard (meshviz.core.meshing.guards) counts
    assert g["beta"]["below_0.5"] < 0.005 * report["counts"]["elements"]
    assert report["optimised"]["flips"] > 100 and report["optimised"]["moves"] > 500


def test_coarse_keeps_the_shelf_break_and_seamount_anisotropy(report):
    """Section 4: "the minimal transverse element size h⊥ is about 3 km at the shelf break",
    r "about 10" at most; Fig. 4's Hebridean shelf and Anton Dohrn seamount."""
    a = {r["name"]: r for r in report["anisotropy"]}
    heb = a["hebridean-slope"]["mesh"]
    assert heb["h_perp_min_km"] <= 3.5 and heb["r_p99"] >= 6
    assert a["anton-dohrn"]["mesh"]["h_perp_min_km"] <= 4.5
    for name in ("rockall", "biscay-slope"):
        assert a[name]["mesh"]["r_p99"] >= 6, name


def test_coarse_hydrostatic_consistency(report):
    h = report["hydrostatic"]
    assert h["share_le_2s"] >= 0.95  # eq. 4 with twice eq. 5's s; measured 97.5 %
    assert h["share_le_s"] >= 0.75  # measured 81.8 %
