"""fort.14 and hgrid.gr3 / hgrid.ll read by the modelling ecosystem's own readers: adcircpy and
ocsmesh (ADCIRC fort.14), pyschism (SCHISM).

They do not install into the main test environment: adcircpy 1.2.7 needs pandas < 3 and
matplotlib's removed ``cm.get_cmap``; pyschism 0.1.15 needs the udunits2 C library and brings
about 140 packages; ocsmesh 2.2.0 is 1.2 GB with its GDAL/rasterio stack.
``scripts/check_model_readers.sh`` builds a separate environment with all three and runs this
file; in the main suite these tests are skipped.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from conftest import make_island_mesh  # noqa: E402

from meshviz.core.io import write_mesh  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore")


@pytest.fixture
def written(tmp_path):
    mesh, depth = make_island_mesh()
    for name in ("fort.14", "hgrid.gr3", "hgrid.ll"):
        write_mesh(tmp_path / name, mesh, node_data={"depth": depth})
    return tmp_path, mesh, depth


def test_adcircpy_reads_fort14(written):
    pytest.importorskip("pandas")
    import matplotlib
    import matplotlib.cm

    if not hasattr(matplotlib.cm, "get_cmap"):  # removed in matplotlib 3.9; adcircpy imports it
        matplotlib.cm.get_cmap = matplotlib.colormaps.get_cmap
    adcircpy = pytest.importorskip("adcircpy")
    path, mesh, depth = written
    m = adcircpy.AdcircMesh.open(path / "fort.14", crs="EPSG:4326")
    np.testing.assert_allclose(m.coords, mesh.lonlat, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.asarray(m.values).ravel(), -depth)  # adcircpy: -DP
    bnd = m.boundaries.to_dict()
    assert [int(v) for v in bnd[None][0]["node_id"]] == [31, 25, 19, 13, 7, 1]
    assert [int(v) for v in bnd["20"][0]["node_id"]] == \
        [1, 2, 3, 4, 5, 6, 12, 18, 24, 30, 36, 35, 34, 33, 32, 31]
    island = [int(v) for v in bnd["21"][0]["node_id"]]
    assert island[0] == island[-1] and set(island) == {15, 16, 21, 22}


@pytest.mark.parametrize("name, lonlat", [("hgrid.gr3", False), ("hgrid.ll", True)])
def test_pyschism_reads_hgrid(written, name, lonlat):
    pytest.importorskip("pyschism")
    from pyschism.mesh import Hgrid

    path, mesh, depth = written
    h = Hgrid.open(path / name, crs="EPSG:4326" if lonlat else "EPSG:32630")
    np.testing.assert_allclose(h.coords, mesh.lonlat if lonlat else mesh.points, rtol=0,
                               atol=1e-12)
    np.testing.assert_array_equal(np.asarray(h.values).ravel(), -depth)  # pyschism: -depth
    opens = h.boundaries.open  # pyschism gives 0-based node indexes
    assert len(opens) == 1
    assert [int(v) for v in opens.iloc[0]["indexes"]] == [30, 24, 18, 12, 6, 0]
    land = h.boundaries.land
    assert len(land) == 1
    assert [int(v) for v in land.iloc[0]["indexes"]] == \
        [0, 1, 2, 3, 4, 5, 11, 17, 23, 29, 35, 34, 33, 32, 31, 30]
    islands = h.boundaries.interior
    assert len(islands) == 1 and {int(v) for v in islands.iloc[0]["indexes"]} == {14, 15, 20, 21}


def test_ocsmesh_reads_fort14(written):
    ocsmesh = pytest.importorskip("ocsmesh")
    path, mesh, depth = written
    m = ocsmesh.Mesh.open(str(path / "fort.14"), crs="EPSG:4326")
    np.testing.assert_allclose(m.msh_t.coords, mesh.lonlat, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(np.asarray(m.msh_t.values).ravel(), -depth)
    np.testing.assert_array_equal(m.msh_t.tria, mesh.triangles)
    opens = m.boundaries.open()  # 0-based node indexes
    assert len(opens) == 1 and list(opens.iloc[0]["indexes"]) == [30, 24, 18, 12, 6, 0]
    assert len(m.boundaries.land()) >= 1
