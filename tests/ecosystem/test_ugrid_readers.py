"""mesh.nc read by the UGRID tools: ugrid-checks (conformance), xugrid and uxarray (geometry,
CRS, depth, boundary), each against the mesh that was written."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pyproj
import pytest

from tests.ecosystem.conftest import edge_set

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore:numba is not installed")


def test_ugrid_checks_finds_no_problem(written):
    pytest.importorskip("ugrid_checks")
    out = subprocess.run([sys.executable, "-m", "ugrid_checks", str(written.path("nc"))],
                         capture_output=True, text=True, check=True).stdout
    assert "No problems found" in out and "FAIL" not in out and "WARN" not in out, out


def test_xugrid_reads_lonlat_wgs84_depth_and_boundary(written):
    xugrid = pytest.importorskip("xugrid")
    mesh = written.mesh
    uds = xugrid.open_dataset(written.path("nc"))
    grid = uds.ugrid.grid
    assert (grid.n_node, grid.n_face, grid.n_edge) == (mesh.n_vertices, mesh.n_elements,
                                                      len(mesh.edges()))
    assert pyproj.CRS.from_user_input(grid.crs) == pyproj.CRS.from_epsg(4326)
    assert not grid.is_projected  # degrees, and xugrid knows it
    np.testing.assert_array_equal(grid.node_x, mesh.lonlat[:, 0])
    np.testing.assert_array_equal(grid.node_y, mesh.lonlat[:, 1])
    np.testing.assert_array_equal(uds["mesh_node_x"].values, mesh.points[:, 0])  # metres, exact
    np.testing.assert_array_equal(uds["mesh_node_depth"].values, written.depth)
    assert uds["mesh_node_depth"].attrs["units"] == "m" and uds["mesh_node_depth"].attrs["positive"] == "down"
    # the boundary: the edges the file tags are the edges xugrid finds with one face
    seg = uds["mesh_edge_boundary_segment"]
    tagged = grid.edge_node_connectivity[seg.values > 0]
    assert edge_set(tagged) == edge_set(grid.boundary_node_connectivity) == edge_set(mesh.boundary_edges)
    # per segment, as many edges as the report's strings of that segment have
    names = dict(zip(seg.attrs["flag_values"].tolist(), seg.attrs["flag_meanings"].split()))
    per_segment = {}
    for row in written.segments:
        edges = row["nodes"] if row["start"] == row["end"] else row["nodes"] - 1  # closed or not
        per_segment[row["segment"]] = per_segment.get(row["segment"], 0) + edges
    counted = {names[v]: int(np.count_nonzero(seg.values == v)) for v in names if v}
    assert counted == per_segment


@pytest.mark.slow  # uxarray's first import compiles its numba kernels
def test_uxarray_reads_lonlat_and_true_areas(written):
    """uxarray takes the node coordinates as lon/lat on a sphere: its face areas (unit sphere,
    times R²) must match the ellipsoidal areas pyproj's Geod computes, to well under 1 %."""
    ux = pytest.importorskip("uxarray")
    import warnings

    mesh = written.mesh
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)  # e.g. "Projected coordinates detected"
        uxds = ux.open_dataset(written.path("nc"), written.path("nc"))
        grid = uxds.uxgrid
        np.testing.assert_allclose(grid.node_lon.values, mesh.lonlat[:, 0], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(grid.node_lat.values, mesh.lonlat[:, 1])
        assert (grid.n_node, grid.n_face, grid.n_edge) == (mesh.n_vertices, mesh.n_elements,
                                                          len(mesh.edges()))
        areas = grid.face_areas.values * 6_371_008.8 ** 2
    geod = pyproj.Geod(ellps="WGS84")
    ll = mesh.lonlat[mesh.triangles]
    truth = np.array([abs(geod.polygon_area_perimeter(t[:, 0], t[:, 1])[0]) for t in ll])
    assert np.median(np.abs(areas / truth - 1)) < 0.005
    np.testing.assert_array_equal(uxds["mesh_node_depth"].values, written.depth)
