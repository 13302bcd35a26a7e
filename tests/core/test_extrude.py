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


@pytest.mark.parametrize("bad", [{"levels": 0}, {"levels": True}, {"levels": 2.5},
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
