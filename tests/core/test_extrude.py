"""σ-level extrusion, sections and the UGRID surface reader (core/extrude.py)."""

import numpy as np
import pytest

from meshviz.core.errors import ParameterError, ReadError
from meshviz.core.extrude import ExtrudeParams, extrude, read_surface, section, sigma_levels


def test_sigma_levels():
    assert sigma_levels(4).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    s = sigma_levels(2, 2.0)  # sinh(θ k/N)/sinh θ
    assert s == pytest.approx([0.0, np.sinh(1.0) / np.sinh(2.0), 1.0])
    assert s[1] < 0.5  # refined towards the seabed (σ = 0)


def test_the_documented_bounds_of_the_params_are_accepted():
    ExtrudeParams(levels=1)
    ExtrudeParams(levels=200, stretch=20.0)
    ExtrudeParams(min_depth=1e-6)


@pytest.mark.parametrize("bad", [{"levels": 0}, {"levels": 201}, {"levels": True}, {"levels": 2.5},
                                 {"stretch": 20.5},
                                 {"stretch": -1.0}, {"min_depth": 0.0}, {"min_depth": float("nan")}])
def test_params_refused(bad):
    with pytest.raises(ParameterError):
        ExtrudeParams(**bad)


def test_extrude_one_triangle():
    pts = np.array([[0.0, 0.0], [1000.0, 0.0], [0.0, 1000.0]])
    p = extrude(pts, np.array([[0, 1, 2]]), np.array([100.0, 200.0, 0.0]), ExtrudeParams(levels=2, min_depth=10.0))
    assert p.points.shape == (9, 3) and p.wedges.shape == (2, 6)
    # level 0 = seabed z = −D (D floored at 10 m), level 2 = surface
    assert p.points[:3, 2].tolist() == [-100.0, -200.0, -10.0]
    assert p.points[3:6, 2].tolist() == [-50.0, -100.0, -5.0]
    assert p.points[6:, 2].tolist() == [0.0, 0.0, 0.0]
    assert p.wedges.tolist() == [[0, 1, 2, 3, 4, 5], [3, 4, 5, 6, 7, 8]]
    assert p.layer.tolist() == [0, 1]
    assert p.thickness.tolist() == pytest.approx([(50 + 100 + 5) / 3] * 2)
    with pytest.raises(ParameterError):
        extrude(pts, np.array([[0, 1, 3]]), np.zeros(3))


def test_wedges_have_positive_volume_in_vtk():
    pv = pytest.importorskip("pyvista")
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    p = extrude(pts, np.array([[0, 1, 2], [1, 3, 2]]), np.full(4, 3.0), ExtrudeParams(levels=3))
    cells = np.column_stack([np.full(len(p.wedges), 6), p.wedges]).ravel()
    grid = pv.UnstructuredGrid(cells, np.full(len(p.wedges), 13, np.uint8), p.points)
    vol = grid.compute_cell_sizes(length=False, area=False)["Volume"]
    assert vol == pytest.approx(np.full(6, 0.5))  # half a unit square × 1 m


def test_the_prisms_file_holds_each_nodes_own_sigma_and_depth(tmp_path):
    """Read back by meshio (not meshviz): at every node σ = 1 + z/D of that node's column, the
    depth is the column's, and every wedge's HC/s is its column's; four columns of different
    depths and five layers, so a column-major layout of any array shows."""
    meshio = pytest.importorskip("meshio")
    from meshviz.core.extrude import write_prisms

    pts = np.array([[0.0, 0.0], [1000.0, 0.0], [0.0, 1000.0], [1000.0, 1000.0]])
    tri = np.array([[0, 1, 2], [1, 3, 2]])
    depth = np.array([10.0, 40.0, 90.0, 160.0])
    prisms = extrude(pts, tri, depth, ExtrudeParams(levels=5, stretch=2.0))
    hc = np.array([0.7, 3.0])  # per column (surface triangle)
    path = write_prisms(tmp_path / "p.vtu", prisms, hc)
    m = meshio.read(path)
    z = m.points[:, 2]
    D = m.point_data["depth"]
    column_depth = np.tile(depth, 6)  # node k·n + i is vertex i at level k
    np.testing.assert_allclose(D, column_depth)
    np.testing.assert_allclose(m.point_data["sigma"], 1.0 + z / D, atol=1e-12)
    np.testing.assert_allclose(m.point_data["sigma"][::4], sigma_levels(5, 2.0))
    wedge = m.cells_dict["wedge"]
    assert wedge.shape == (10, 6)
    col = m.cell_data_dict["column"]["wedge"]
    np.testing.assert_allclose(m.cell_data_dict["hc_over_s"]["wedge"], hc[col])
    # each wedge's thickness: the mean over its three columns of the layer's extent
    top, bottom = m.points[wedge[:, 3:], 2], m.points[wedge[:, :3], 2]
    np.testing.assert_allclose(m.cell_data_dict["thickness"]["wedge"], (top - bottom).mean(axis=1))
    assert (top > bottom).all()  # level k + 1 above level k: σ = 0 at the seabed
    np.testing.assert_array_equal(m.cell_data_dict["layer"]["wedge"], np.repeat(np.arange(5), 2))


def test_stretched_levels_run_from_the_seabed_to_the_surface():
    for theta in (0.5, 3.0, 8.0):
        s = sigma_levels(6, theta)
        assert s[0] == 0.0 and s[-1] == pytest.approx(1.0, abs=1e-15)
        assert np.all(np.diff(s) > 0) and np.all(np.diff(np.diff(s)) > 0)  # thinnest at the seabed
        # the bed layer δσ_bed = sinh(θ/N) / sinh(θ) of the docstring
        assert s[1] == pytest.approx(np.sinh(theta / 6) / np.sinh(theta))


def test_section_through_a_triangle():
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    tri = np.array([[0, 1, 2]])
    depth = np.array([100.0, 200.0, 100.0])  # D = 100 + 10 x
    sec = section(pts, tri, depth, sigma_levels(2), (-5.0, 2.0), (20.0, 2.0))
    assert sec.length == 25.0
    assert len(sec.quads) == 2 and sec.layer.tolist() == [0, 1]
    q = sec.quads[0]  # the bottom layer: from x = 0 (s = 5) to x = 8 (s = 13)
    assert q[:, 0].tolist() == pytest.approx([5.0, 13.0, 13.0, 5.0])
    # top of layer 0 is σ = ½: z = −D/2; its bottom the seabed
    assert q[:, 1].tolist() == pytest.approx([-50.0, -90.0, -180.0, -100.0])
    assert len(section(pts, tri, depth, sigma_levels(2), (20.0, 20.0), (30.0, 30.0)).quads) == 0


def test_a_section_lists_its_quads_along_the_line():
    """Three triangles in a row, numbered against the direction of the section: the quads
    come in the order the line meets them (s increasing), each triangle's span by hand."""
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [30.0, 0.0],
                    [0.0, 10.0], [10.0, 10.0], [20.0, 10.0], [30.0, 10.0]])
    tri = np.array([[2, 3, 7], [1, 2, 6], [0, 1, 5]])  # lower-right halves of the three squares
    depth = np.full(8, 50.0)
    sec = section(pts, tri, depth, sigma_levels(1), (-5.0, 1.0), (35.0, 1.0))
    assert sec.column.tolist() == [2, 1, 0]
    # at y = 1 each half spans x = 1 … 10 past its square's west side (in at the hypotenuse)
    np.testing.assert_allclose(sec.quads[:, 0, 0], [6.0, 16.0, 26.0])
    np.testing.assert_allclose(sec.quads[:, 1, 0], [15.0, 25.0, 35.0])


def test_depth_from_the_bathymetry_and_the_columns_hc():
    from meshviz.core.extrude import column_hc, depth_from_bathymetry
    from meshviz.core.inputs.bathymetry import Bathymetry

    b = Bathymetry(np.array([0.0, 1.0]), np.array([0.0, 1.0]), np.array([[-100.0, -300.0], [-100.0, 50.0]]),
                   "g", "elevation")
    d = depth_from_bathymetry(b, np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0], [1.0, 1.0], [5.0, 0.0]]))
    # bilinear, positive down, land 0 m, outside the grid its nearest edge
    np.testing.assert_allclose(d, [100.0, 300.0, 200.0, 0.0, 300.0])
    # HC at the seabed with the depths floored at depth_min (eq. 5): 10, 40, 0 m → 25, 40, 25
    hc = column_hc(np.array([[0, 1, 2]]), np.array([10.0, 40.0, 0.0]), 25.0)
    assert hc[0] == pytest.approx((40 - 25) / 30.0)


def test_a_one_based_ugrid_surface(tmp_path):
    """A surface written by another tool with start_index = 1 (netCDF4 by hand)."""
    import netCDF4

    path = tmp_path / "one.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("node", 4)
        ds.createDimension("face", 2)
        ds.createDimension("three", 3)
        topo = ds.createVariable("mesh2d", "i4")
        topo.cf_role, topo.topology_dimension = "mesh_topology", 2
        topo.node_coordinates, topo.face_node_connectivity = "mesh2d_node_x mesh2d_node_y", "mesh2d_face_nodes"
        for name, v in (("mesh2d_node_x", [0.0, 1.0, 0.0, 1.0]), ("mesh2d_node_y", [0.0, 0.0, 1.0, 1.0]),
                        ("mesh2d_node_depth", [5.0, 6.0, 7.0, 8.0])):
            ds.createVariable(name, "f8", ("node",))[:] = v
        f = ds.createVariable("mesh2d_face_nodes", "i4", ("face", "three"))
        f.start_index = 1
        f[:] = [[1, 2, 3], [2, 4, 3]]
    s = read_surface(path)
    assert s.triangles.tolist() == [[0, 1, 2], [1, 3, 2]] and s.depth.tolist() == [5.0, 6.0, 7.0, 8.0]


def test_read_surface_round_trip(tmp_path):
    import json

    import pyproj

    from meshviz.core.io import write_mesh
    from meshviz.core.mesh import Mesh

    pts = np.array([[500000.0, 6e6], [501000.0, 6e6], [500000.0, 6.001e6], [501000.0, 6.001e6]])
    tri = np.array([[0, 1, 2], [1, 3, 2]])
    crs = pyproj.CRS.from_epsg(32630)
    edges = np.array([[0, 1], [1, 3], [3, 2], [2, 0]])
    mesh = Mesh(pts, tri, edges, np.array([1, 2, 1, 1], np.int8), crs, np.zeros((4, 2)))
    path = tmp_path / "m.nc"
    write_mesh(path, mesh, node_data={"depth": np.array([5.0, 6.0, 7.0, 8.0])},
               attrs={"global": {"parameters": json.dumps({"metric": {"s": 0.05}})}})
    s = read_surface(path)
    assert s.points.tolist() == pts.tolist() and s.triangles.tolist() == tri.tolist()
    assert s.depth.tolist() == [5.0, 6.0, 7.0, 8.0]
    assert s.crs.to_epsg() == 32630 and s.s == 0.05
    bad = tmp_path / "bad.nc"
    bad.write_text("no")
    with pytest.raises(ReadError):
        read_surface(bad)
    with pytest.raises(ReadError):
        read_surface(tmp_path / "missing.nc")
