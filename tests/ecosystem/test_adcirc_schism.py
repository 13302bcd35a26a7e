"""fort.14 and hgrid.gr3 / hgrid.ll read by the modelling ecosystem's own readers: pyschism
(SCHISM; in the ``models`` extra, so in the main test environment), adcircpy and ocsmesh
(ADCIRC fort.14).

adcircpy 1.2.7 needs pandas < 3 and matplotlib's removed ``cm.get_cmap``; ocsmesh 2.2.0 is
1.2 GB with its GDAL/rasterio stack: ``scripts/check_model_readers.sh`` builds a separate
environment with both and runs this file; in the main suite their tests are skipped.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from conftest import make_island_mesh  # noqa: E402

from meshviz.core.io import write_mesh  # noqa: E402
from meshviz.core.mesh import OPEN  # noqa: E402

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


@pytest.mark.parametrize("fmt, epsg", [("gr3", 32630), ("ll", 4326), ("fort14", 4326)])
@pytest.mark.parametrize("which", ["island", "hebrides"])
def test_pyschism_reads_grid_crs_depth_and_boundaries(request, which, fmt, epsg):
    """pyschism with no crs given: the CRS from the title; the open strings and the land and
    island strings cover the mesh's open and land edges, one string per report segment."""
    pytest.importorskip("pyschism")
    import pyproj
    from pyschism.mesh import Hgrid

    from tests.ecosystem.conftest import edge_set, string_edges

    w = request.getfixturevalue(which)
    h = Hgrid.open(w.path(fmt))
    assert pyproj.CRS.from_user_input(h.crs) == pyproj.CRS.from_epsg(epsg)
    mesh = w.mesh
    np.testing.assert_allclose(h.coords, mesh.lonlat if epsg == 4326 else mesh.points, rtol=0,
                               atol=1e-12 if epsg == 4326 else 0)
    np.testing.assert_array_equal(np.asarray(h.values).ravel(), -w.model_depth)  # -depth, m
    opens = [list(r) for r in h.boundaries.open["indexes"]]  # 0-based
    lands = [list(r) for r in h.boundaries.land["indexes"]]
    islands = [list(r) for r in h.boundaries.interior["indexes"]]
    rows = w.segments
    assert [len(s) for s in opens] == [r["nodes"] for r in rows if r["kind"] == "open"]
    assert len(lands) + len(islands) == sum(r["kind"] == "coast" for r in rows)
    assert len(islands) == sum(r["island"] for r in rows)
    assert string_edges(opens) == edge_set(mesh.boundary_edges[mesh.boundary_tags == OPEN])
    assert string_edges(lands + islands, closed=[False] * len(lands) + [True] * len(islands)) == \
        edge_set(mesh.boundary_edges[mesh.boundary_tags != OPEN])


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
