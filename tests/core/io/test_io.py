"""Round-trip and failure tests of the mesh writers and the ``read_mesh`` summary reader."""

from __future__ import annotations

import dataclasses
import json
import os

import meshio
import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.core.errors import Cancelled, ReadError, WriteError
from meshviz.core.io import msh as msh_mod
from meshviz.core.io import read_mesh, write_mesh
from meshviz.core.io import ugrid as ugrid_mod
from meshviz.core.io import vtu as vtu_mod
from meshviz.core.io.atomic import atomic_path, staged_directory
from meshviz.core.mesh import COAST, OPEN, Mesh

UTM30 = pyproj.CRS.from_epsg(32630)
FORMATS = ["nc", "msh", "vtu"]


def make_mesh(tags=None) -> Mesh:
    """3 x 3 vertices on a 10 km square in UTM 30N, 8 CCW triangles, 8 boundary edges.

    Coordinates carry decimals so that any lossy float formatting would show up.
    """
    ij = np.array([(i, j) for j in range(3) for i in range(3)], dtype=float)
    points = ij * 5000.0 + [500_000.123456789, 5_900_000.987654321] + ij[:, ::-1] * 0.1
    tri = []
    for j in range(2):
        for i in range(2):
            a = 3 * j + i
            tri += [(a, a + 1, a + 4), (a, a + 4, a + 3)]
    edges = np.array([(0, 1), (1, 2), (2, 5), (5, 8), (8, 7), (7, 6), (6, 3), (3, 0)])
    if tags is None:
        tags = [COAST, COAST, OPEN, OPEN, COAST, COAST, COAST, COAST]
    to_ll = pyproj.Transformer.from_crs(UTM30, 4326, always_xy=True)
    lonlat = np.column_stack(to_ll.transform(points[:, 0], points[:, 1]))
    return Mesh(points, np.array(tri, dtype=np.int64), edges.astype(np.int64),
                np.array(tags, dtype=np.int8), UTM30, lonlat)


@pytest.fixture
def mesh() -> Mesh:
    return make_mesh()


@pytest.fixture
def data(mesh):
    n, m = mesh.n_vertices, mesh.n_elements
    metric = np.column_stack([np.linspace(1e-8, 2e-8, n), np.linspace(-1e-9, 1e-9, n),
                              np.linspace(3e-8, 4e-8, n)])
    return {"node_data": {"metric": metric, "depth": np.linspace(10.5, 90.25, n)},
            "face_data": {"beta": np.linspace(0.0, 1.0, m)}}


def test_mesh_fixture_is_ccw(mesh):
    # The writers promise CCW triangles; make sure the fixture itself honours that.
    assert (mesh.areas() > 0).all()


# ------------------------------------------------------------------------------------ netCDF


def test_ugrid_round_trip(tmp_path, mesh, data):
    path = tmp_path / "mesh.nc"
    params = {"h_min": 500.0, "h_max": 20000.0}
    out = write_mesh(path, mesh, **data, attrs={"global": {"parameters": json.dumps(params)}})
    assert out == path
    with netCDF4.Dataset(path) as ds:
        assert ds.Conventions == "CF-1.8 UGRID-1.0"
        assert json.loads(ds.parameters) == params
        assert ds.title and ds.history
        topo = ds["mesh"]
        assert topo.cf_role == "mesh_topology" and topo.topology_dimension == 2
        # lon/lat are the UGRID node coordinates (uxarray reads them as such), x/y auxiliary
        assert topo.node_coordinates == "mesh_node_lon mesh_node_lat"
        assert "node_dimension" not in topo.ncattrs()  # not a UGRID term (ugrid-checks A106)
        assert topo.face_node_connectivity == "mesh_face_nodes"
        assert topo.edge_node_connectivity == "mesh_edge_nodes"
        assert topo.face_dimension == "face"

        np.testing.assert_array_equal(ds["mesh_node_x"][:], mesh.points[:, 0])
        np.testing.assert_array_equal(ds["mesh_node_y"][:], mesh.points[:, 1])
        np.testing.assert_array_equal(ds["mesh_node_lon"][:], mesh.lonlat[:, 0])
        np.testing.assert_array_equal(ds["mesh_node_lat"][:], mesh.lonlat[:, 1])
        assert ds["mesh_node_x"].standard_name == "projection_x_coordinate"
        assert ds["mesh_node_x"].units == "m" and "grid_mapping" not in ds["mesh_node_x"].ncattrs()
        assert ds["mesh_node_lat"].standard_name == "latitude"
        assert ds["mesh_node_lat"].grid_mapping == "crs"

        faces = ds["mesh_face_nodes"]
        assert faces.dtype == np.int32 and faces.start_index == 0
        assert faces.dimensions == ("face", "three")
        np.testing.assert_array_equal(faces[:], mesh.triangles)
        # Every edge (Euler, one face: V - E + F = 1, so E = 9 + 8 - 1 = 16), sorted, each once
        edges = ds["mesh_edge_nodes"][:]
        assert edges.shape == (16, 2) and (edges[:, 0] < edges[:, 1]).all()
        assert len({tuple(e) for e in edges.tolist()}) == 16
        sides = {tuple(sorted(t[[i, (i + 1) % 3]])) for t in mesh.triangles for i in range(3)}
        assert sides == {tuple(e) for e in edges.tolist()}
        # The boundary in UGRID's boundary_node_connectivity, with its tags
        assert topo.boundary_node_connectivity == "mesh_boundary_nodes"
        np.testing.assert_array_equal(ds["mesh_boundary_nodes"][:], mesh.boundary_edges)
        # the tags as data on the edges: each boundary edge's own, 0 on the interior ones
        tag = ds["mesh_edge_boundary_tag"]
        assert tag.dtype == np.int8 and tag.location == "edge" and tag.dimensions == ("edge",)
        assert list(tag.flag_values) == [0, 1, 2] and tag.flag_meanings == "interior coast open"
        by_edge = {tuple(e): t for e, t in zip(edges.tolist(), tag[:].tolist())}
        want = {tuple(sorted(e)): t for e, t in zip(mesh.boundary_edges.tolist(),
                                                    mesh.boundary_tags.tolist())}
        assert {e: t for e, t in by_edge.items() if t} == want

        crs = ds["crs"]  # of the node coordinates
        assert pyproj.CRS.from_wkt(crs.crs_wkt) == pyproj.CRS.from_epsg(4326)
        assert crs.grid_mapping_name == "latitude_longitude"
        projected = ds["projected_crs"]  # of mesh_node_x / y
        assert pyproj.CRS.from_wkt(projected.crs_wkt) == UTM30
        assert projected.spatial_ref == projected.crs_wkt
        assert projected.grid_mapping_name == "transverse_mercator"
        assert projected.epsg_code == "EPSG:32630"

        metric = ds["mesh_node_metric"]
        assert metric.dimensions == ("node", "three")
        assert metric.units == "m-2" and metric.long_name.startswith("metric tensor [m11, m12, m22]")
        assert metric.location == "node" and metric.mesh == "mesh" and metric.grid_mapping == "crs"
        assert "mesh_node_lon mesh_node_lat" in metric.coordinates
        np.testing.assert_array_equal(metric[:], data["node_data"]["metric"])
        np.testing.assert_array_equal(ds["mesh_node_depth"][:], data["node_data"]["depth"])
        beta = ds["mesh_face_beta"]
        assert beta.location == "face" and beta.dimensions == ("face",)
        assert beta.grid_mapping == "crs"
        np.testing.assert_array_equal(beta[:], data["face_data"]["beta"])
        # Compressed, as promised.
        assert faces.filters()["zlib"] and metric.filters()["zlib"]


def test_ugrid_caller_attrs_override_defaults(tmp_path, mesh, data):
    path = tmp_path / "mesh.nc"
    attrs = {"global": {"title": "NW shelf", "n_iter": 3, "bbox": [-12.0, 48.0, 10.0, 62.0],
                        "options": {"smooth": True}},
             "beta": {"units": "1", "long_name": "custom beta"},
             "depth": {"units": "m", "positive": "down"}}
    write_mesh(path, mesh, **data, attrs=attrs)
    with netCDF4.Dataset(path) as ds:
        assert ds.title == "NW shelf" and ds.n_iter == 3
        np.testing.assert_array_equal(ds.bbox, [-12.0, 48.0, 10.0, 62.0])
        assert json.loads(ds.options) == {"smooth": True}
        assert ds["mesh_face_beta"].long_name == "custom beta"
        assert ds["mesh_node_depth"].positive == "down"
        assert ds["mesh_node_metric"].units == "m-2"  # default kept


def test_ugrid_crs_with_list_valued_cf_attribute(tmp_path, mesh):
    # LCC Europe: to_cf() gives standard_parallel as a tuple, which must not be dropped.
    lcc = pyproj.CRS.from_epsg(3034)
    path = tmp_path / "mesh.nc"
    write_mesh(path, dataclasses.replace(mesh, crs=lcc))
    with netCDF4.Dataset(path) as ds:
        gm = ds["projected_crs"]
        np.testing.assert_array_equal(gm.standard_parallel, [35.0, 65.0])
        assert gm.grid_mapping_name == "lambert_conformal_conic"
        assert pyproj.CRS.from_wkt(gm.crs_wkt) == lcc
    assert read_mesh(path)["crs"] == lcc.name


def test_attrs_for_unknown_name_rejected(tmp_path, mesh, data):
    with pytest.raises(WriteError, match="betta"):
        write_mesh(tmp_path / "mesh.nc", mesh, **data, attrs={"betta": {"units": "1"}})
    assert list(tmp_path.iterdir()) == []


# --------------------------------------------------------------------------------------- MSH


def test_msh_round_trip_meshio(tmp_path, mesh, data):
    path = tmp_path / "mesh.msh"
    write_mesh(path, mesh, **data)  # data is accepted and ignored by MSH
    text = path.read_text()
    assert text.startswith("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
    m = meshio.read(path)
    np.testing.assert_array_equal(m.points[:, :2], mesh.points)  # exact: repr formatting
    assert (m.points[:, 2] == 0).all()

    blocks = [(c.type, c.data) for c in m.cells]
    assert [t for t, _ in blocks] == ["triangle", "line", "line"]
    np.testing.assert_array_equal(blocks[0][1], mesh.triangles)
    coast = mesh.boundary_tags == COAST
    np.testing.assert_array_equal(blocks[1][1], mesh.boundary_edges[coast])
    np.testing.assert_array_equal(blocks[2][1], mesh.boundary_edges[~coast])

    phys = [np.unique(a).tolist() for a in m.cell_data["gmsh:physical"]]
    assert phys == [[3], [COAST], [OPEN]]
    assert {k: v.tolist() for k, v in m.field_data.items()} == {
        "coast": [1, 1], "open": [2, 1], "sea": [3, 2]}
    assert "$MeshvizCRS" in text


def test_msh_closed_basin_has_no_open_curve(tmp_path):
    mesh = make_mesh(tags=[COAST] * 8)
    path = tmp_path / "mesh.msh"
    write_mesh(path, mesh)
    m = meshio.read(path)
    assert [c.type for c in m.cells] == ["triangle", "line"]
    assert set(m.field_data) == {"coast", "sea"}
    assert read_mesh(path)["tag_counts"] == {"coast": 8, "open": 0}


# --------------------------------------------------------------------------------------- VTU


def test_vtu_round_trip_meshio(tmp_path, mesh, data):
    path = tmp_path / "mesh.vtu"
    write_mesh(path, mesh, **data)
    m = meshio.read(path)
    np.testing.assert_array_equal(m.points[:, :2], mesh.points)
    assert (m.points[:, 2] == 0).all()
    assert [c.type for c in m.cells] == ["triangle", "line"]
    np.testing.assert_array_equal(m.cells[0].data, mesh.triangles)
    np.testing.assert_array_equal(m.cells[1].data, mesh.boundary_edges)

    tri_tag, line_tag = m.cell_data["boundary_tag"]
    assert (tri_tag == 0).all()
    np.testing.assert_array_equal(line_tag, mesh.boundary_tags)
    beta_tri, beta_line = m.cell_data["beta"]
    np.testing.assert_array_equal(beta_tri, data["face_data"]["beta"])
    assert np.isnan(beta_line).all()

    np.testing.assert_array_equal(m.point_data["metric"], data["node_data"]["metric"])
    np.testing.assert_array_equal(m.point_data["depth"], data["node_data"]["depth"])
    np.testing.assert_array_equal(m.point_data["lon"], mesh.lonlat[:, 0])
    np.testing.assert_array_equal(m.point_data["lat"], mesh.lonlat[:, 1])


def test_vtu_readable_by_vtk(tmp_path, mesh, data):
    vtk = pytest.importorskip("vtk")  # what ParaView uses; optional in the test environment
    from vtk.util.numpy_support import vtk_to_numpy

    path = tmp_path / "mesh.vtu"
    write_mesh(path, mesh, **data)
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0
    grid = reader.GetOutput()
    assert grid.GetNumberOfPoints() == mesh.n_vertices
    types = [grid.GetCellType(i) for i in range(grid.GetNumberOfCells())]
    assert types == [5] * mesh.n_elements + [3] * len(mesh.boundary_edges)
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPointData().GetArray("metric")),
                                  data["node_data"]["metric"])


# ------------------------------------------------------------------------- atomicity, errors


# Per format: a writer internal that runs after the temporary file exists, and the data that
# makes the writer reach it.
MID_WRITE = {"nc": (ugrid_mod, "_data_var"), "msh": (msh_mod, "write_rows"),
             "vtu": (vtu_mod, "quoteattr")}


@pytest.mark.parametrize("fmt", FORMATS)
def test_failure_mid_write_leaves_no_file(tmp_path, monkeypatch, mesh, data, fmt):
    module, name = MID_WRITE[fmt]
    seen = []

    def boom(*args, **kwargs):
        seen.extend(os.listdir(tmp_path))
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(module, name, boom)
    path = tmp_path / f"mesh.{fmt}"
    with pytest.raises(WriteError, match="disk on fire") as info:
        write_mesh(path, mesh, **data)
    assert str(path) in str(info.value)
    # The failure really happened mid-write: the temporary file existed at that moment.
    assert len(seen) == 1 and seen[0].startswith(f".mesh.{fmt}.") and seen[0].endswith(".tmp")
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("fmt", FORMATS)
def test_failed_write_keeps_existing_file(tmp_path, monkeypatch, mesh, data, fmt):
    path = tmp_path / f"mesh.{fmt}"
    path.write_text("previous run")
    module, name = MID_WRITE[fmt]

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(module, name, full_disk)
    with pytest.raises(WriteError, match="No space"):
        write_mesh(path, mesh, **data)
    assert path.read_text() == "previous run"
    assert os.listdir(tmp_path) == [path.name]


@pytest.mark.parametrize("fmt", FORMATS)
def test_overwrites_existing_file(tmp_path, mesh, fmt):
    path = tmp_path / f"mesh.{fmt}"
    path.write_text("previous run")
    write_mesh(path, mesh)
    assert read_mesh(path)["n_elements"] == mesh.n_elements
    assert os.listdir(tmp_path) == [path.name]


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("bad, match", [
    ({"node_data": {"metric": np.zeros((9, 2))}}, r"metric.*\(9, 3\)"),
    ({"node_data": {"depth": np.zeros(8)}}, r"depth.*shape \(8,\)"),
    ({"face_data": {"beta": np.zeros(9)}}, r"beta.*m=8"),
    ({"face_data": {"beta": np.array(["a"] * 8)}}, r"beta.*dtype"),
    ({"node_data": {"x": np.zeros(9)}}, r"'x' is reserved"),
    ({"node_data": {"bad name": np.zeros(9)}}, r"not an identifier"),
    ({"node_data": {"beta": np.zeros(9)}, "face_data": {"beta": np.zeros(8)}}, r"both"),
])
def test_bad_data_raises_and_writes_nothing(tmp_path, mesh, fmt, bad, match):
    path = tmp_path / f"mesh.{fmt}"
    with pytest.raises(WriteError, match=match) as info:
        write_mesh(path, mesh, **bad)
    assert str(path) in str(info.value)
    assert os.listdir(tmp_path) == []


@pytest.mark.parametrize("field, value, match", [
    ("triangles", np.array([[0, 1, 9]]), r"triangles.*\[0, 8\]"),
    ("triangles", np.array([[0, 1]]), r"triangles.*shape"),
    ("boundary_edges", np.array([[0, -1]]), r"boundary_edges.*indices"),
    ("boundary_tags", np.array([1, 1, 2, 2, 1, 1, 1, 3], dtype=np.int8), r"boundary_tags.*\[3\]"),
    ("points", np.full((9, 2), np.nan), r"points.*NaN"),
    ("lonlat", np.zeros((8, 2)), r"lonlat.*shape"),
])
def test_invalid_mesh_raises(tmp_path, mesh, field, value, match):
    fields = {k: getattr(mesh, k) for k in
              ("points", "triangles", "boundary_edges", "boundary_tags", "crs", "lonlat")}
    if field == "boundary_edges":
        fields["boundary_tags"] = np.array([COAST], dtype=np.int8)
    fields[field] = value
    with pytest.raises(WriteError, match=match):
        write_mesh(tmp_path / "mesh.nc", Mesh(**fields))
    assert os.listdir(tmp_path) == []


def test_missing_directory_raises(tmp_path, mesh):
    path = tmp_path / "nope" / "mesh.nc"
    with pytest.raises(WriteError, match="does not exist"):
        write_mesh(path, mesh)
    assert not path.parent.exists()


def test_unknown_suffix(tmp_path, mesh):
    with pytest.raises(WriteError, match=r"\.stl"):
        write_mesh(tmp_path / "mesh.stl", mesh)
    (tmp_path / "mesh.stl").write_text("solid")
    with pytest.raises(ReadError, match=r"\.stl"):
        read_mesh(tmp_path / "mesh.stl")


def test_atomic_path_contract(tmp_path):
    target = tmp_path / "out.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and not tmp.exists()
        tmp.write_text("ok")
    assert target.read_text() == "ok" and os.listdir(tmp_path) == ["out.txt"]

    # A meshviz error (e.g. a cancel) passes through unchanged; a foreign one becomes WriteError.
    with pytest.raises(Cancelled):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise Cancelled("stop")
    with pytest.raises(WriteError, match="out.txt.*ValueError"):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise ValueError("bad")
    assert target.read_text() == "ok" and os.listdir(tmp_path) == ["out.txt"]
    with pytest.raises(WriteError, match="is a directory"):
        with atomic_path(tmp_path):
            pass


def test_a_failed_rename_puts_the_old_files_back(tmp_path, monkeypatch):
    """A rerun into a full --out whose second rename fails leaves the first run's files intact."""
    import meshviz.core.io.atomic as atomic

    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("old a")
    (out / "b.txt").write_text("old b")
    real = os.replace

    def replace(src, dst):
        if str(dst).endswith("b.txt") and ".meshviz-" in str(src):
            raise OSError("disk gone")
        return real(src, dst)

    monkeypatch.setattr(atomic.os, "replace", replace)
    with pytest.raises(WriteError):
        with staged_directory(out) as stage:
            (stage / "a.txt").write_text("new a")
            (stage / "b.txt").write_text("new b")
    assert (out / "a.txt").read_text() == "old a" and (out / "b.txt").read_text() == "old b"
    assert sorted(os.listdir(out)) == ["a.txt", "b.txt"]
    monkeypatch.setattr(atomic.os, "replace", real)
    with staged_directory(out) as stage:
        (stage / "a.txt").write_text("new a")
        (stage / "c.txt").write_text("new c")
    assert [(out / n).read_text() for n in ("a.txt", "b.txt", "c.txt")] == ["new a", "old b", "new c"]
    assert sorted(os.listdir(out)) == ["a.txt", "b.txt", "c.txt"]


# ------------------------------------------------------------------------------ read_mesh


@pytest.mark.parametrize("fmt", FORMATS)
def test_read_mesh_summary(tmp_path, mesh, data, fmt):
    path = tmp_path / f"mesh.{fmt}"
    write_mesh(path, mesh, **data)
    s = read_mesh(path)
    assert s["format"] == fmt
    assert s["path"] == str(path)
    assert (s["n_vertices"], s["n_elements"], s["n_boundary_edges"]) == (9, 8, 8)
    assert s["tag_counts"] == {"coast": 6, "open": 2}
    lo, hi = mesh.points.min(axis=0), mesh.points.max(axis=0)
    assert s["bbox"] == (lo[0], hi[0], lo[1], hi[1])  # W E S N
    assert s["crs"] == "WGS 84 / UTM zone 30N"
    if fmt == "msh":
        assert s["node_data"] == ["depth"] and s["face_data"] == [] and s["lonlat_bbox"] is None
    else:
        assert s["node_data"] == ["metric", "depth"] and s["face_data"] == ["beta"]
        ll_lo, ll_hi = mesh.lonlat.min(axis=0), mesh.lonlat.max(axis=0)
        assert s["lonlat_bbox"] == (ll_lo[0], ll_hi[0], ll_lo[1], ll_hi[1])
    assert s["n_edges"] == (16 if fmt == "nc" else None)
    if fmt == "nc":
        assert s["global_attrs"]["Conventions"] == "CF-1.8 UGRID-1.0"


def test_read_missing_file(tmp_path):
    path = tmp_path / "absent.nc"
    with pytest.raises(ReadError, match="absent.nc.*no such file"):
        read_mesh(path)


@pytest.mark.parametrize("fmt", FORMATS)
def test_read_text_file(tmp_path, fmt):
    path = tmp_path / f"notes.{fmt}"
    path.write_text("this is not a mesh\n<oops & so on\n")
    with pytest.raises(ReadError) as info:
        read_mesh(path)
    msg = str(info.value)
    assert str(path) in msg and "\n" not in msg


@pytest.mark.parametrize("fmt", FORMATS)
def test_read_truncated_file(tmp_path, mesh, data, fmt):
    path = tmp_path / f"mesh.{fmt}"
    write_mesh(path, mesh, **data)
    blob = path.read_bytes()
    path.write_bytes(blob[: len(blob) // 2])
    with pytest.raises(ReadError) as info:
        read_mesh(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_read_netcdf_without_mesh(tmp_path):
    path = tmp_path / "bathy.nc"
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("lon", 2)
        ds.createVariable("elevation", "f4", ("lon",))[:] = [1.0, 2.0]
    with pytest.raises(ReadError, match="bathy.nc.*mesh_topology"):
        read_mesh(path)


# ------------------------------------------------------------------- formats added for modellers


def test_vtu_is_zlib_compressed_raw_appended(tmp_path, mesh, data):
    path = write_mesh(tmp_path / "mesh.vtu", mesh, **data)
    head = path.read_bytes()[:4000]
    assert b'compressor="vtkZLibDataCompressor"' in head
    assert b'<AppendedData encoding="raw">' in path.read_bytes()
    assert b'format="binary"' not in head and b'format="appended"' in head


def test_write_vtu_prisms_read_by_vtk_and_meshio(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    from meshviz.core.io.vtu import write_vtu

    # one prism on a right triangle, 0..2 below 3..5, and its top face as a triangle
    pts = np.array([[0, 0, -10], [1000, 0, -10], [0, 1000, -10],
                    [0, 0, 0], [1000, 0, 0], [0, 1000, 0]], float)
    cells = {"wedge": np.array([[0, 2, 1, 3, 5, 4]]), "triangle": np.array([[3, 4, 5]])}
    path = write_vtu(tmp_path / "prisms.vtu", pts, cells, {"z": pts[:, 2]},
                     {"layer": [np.array([1]), np.array([0])]}, attrs={"z": {"units": "m"}},
                     crs="EPSG:32630")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    assert reader.GetErrorCode() == 0
    assert [grid.GetCellType(i) for i in range(2)] == [13, 5]  # VTK_WEDGE, VTK_TRIANGLE
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetCellData().GetArray("layer")), [1, 0])
    np.testing.assert_array_equal(vtk_to_numpy(grid.GetPointData().GetArray("z")), pts[:, 2])
    m = meshio.read(path)
    assert [c.type for c in m.cells] == ["wedge", "triangle"]
    # meshio's wedge numbers the triangles the other way round from VTK's
    np.testing.assert_array_equal(m.cells[0].data, cells["wedge"][:, [0, 2, 1, 3, 5, 4]])
    assert read_mesh(path)["crs"] == "WGS 84 / UTM zone 30N"


def test_write_vtu_rejects_bad_blocks(tmp_path):
    from meshviz.core.io.vtu import write_vtu

    pts = np.zeros((6, 3))
    with pytest.raises(WriteError, match=r"cells\['wedge'\] has shape \(1, 5\)"):
        write_vtu(tmp_path / "a.vtu", pts, {"wedge": np.array([[0, 1, 2, 3, 4]])})
    with pytest.raises(WriteError, match="unknown cell block 'prism'"):
        write_vtu(tmp_path / "a.vtu", pts, {"prism": np.array([[0, 1, 2, 3, 4, 5]])})
    with pytest.raises(WriteError, match=r"cell_data\['layer'\] has 1 blocks, expected 2"):
        write_vtu(tmp_path / "a.vtu", pts, {"wedge": np.array([[0, 1, 2, 3, 4, 5]]),
                                            "triangle": np.array([[0, 1, 2]])},
                  cell_data={"layer": [np.array([1])]})
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("fmt", ["msh", "msh-bin"])
def test_msh_node_depth_and_binary(tmp_path, mesh, data, fmt):
    path = write_mesh(tmp_path / "mesh.msh", mesh, **data, fmt=fmt)
    assert path.read_bytes().startswith(b"$MeshFormat\n4.1 " + (b"1" if fmt == "msh-bin" else b"0"))
    m = meshio.read(path)
    np.testing.assert_array_equal(m.points[:, :2], mesh.points)
    np.testing.assert_array_equal(m.cells_dict["triangle"], mesh.triangles)
    np.testing.assert_array_equal(m.point_data["depth"], data["node_data"]["depth"])
    s = read_mesh(path)
    assert (s["n_vertices"], s["n_elements"], s["n_boundary_edges"]) == (9, 8, 8)
    assert s["tag_counts"] == {"coast": 6, "open": 2} and s["node_data"] == ["depth"]
    assert s["crs"] == "WGS 84 / UTM zone 30N"


def test_registry_by_name_and_suffix():
    from meshviz.core.io import FORMATS, format_for_path, format_named

    assert format_for_path("out/fort.14").name == "fort14"
    assert format_for_path("hgrid.ll").name == "ll"
    assert format_for_path("mesh.MSH").name == "msh"  # ASCII unless msh-bin is asked for
    assert format_named("msh-bin").options == {"binary": True}
    assert FORMATS["gr3"].companions == ("ll",)
    with pytest.raises(WriteError, match="unknown mesh format 'stl'"):
        format_named("stl")
