"""What every writer receives (meshviz.core.io.payload): the same input refused with the same
message by every format, nothing written then; the model formats' depth floor; and the data
names and attributes as the files hold them, read back with netCDF4 and meshio (not meshviz)."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import WriteError
from meshviz.core.io import FORMATS, write_mesh

meshio = pytest.importorskip("meshio")


def _grd_depths(path) -> np.ndarray:
    """Column 4 of the node block of a fort.14 / hgrid.gr3 by its published layout."""
    lines = path.read_text().splitlines()
    n = int(lines[1].split()[1])
    return np.array([float(ln.split()[3]) for ln in lines[2:2 + n]])


def _2dm_z(path) -> np.ndarray:
    return np.array([float(ln.split()[4]) for ln in path.read_text().splitlines() if ln.startswith("ND ")])


def test_model_formats_raise_shallow_depths_to_min_depth(tmp_path, island_mesh):
    mesh, depth = island_mesh  # 10 m … 45 m
    floor = 20.0
    want = np.maximum(depth, floor)
    assert (depth < floor).sum() == 10 and (depth > floor).sum() == 25
    for fmt in ("fort14", "gr3", "ll"):
        path = write_mesh(tmp_path / FORMATS[fmt].filename, mesh, fmt=fmt, node_data={"depth": depth},
                          min_depth=floor)
        np.testing.assert_allclose(_grd_depths(path), want)
    path = write_mesh(tmp_path / "mesh.2dm", mesh, node_data={"depth": depth}, min_depth=floor)
    np.testing.assert_allclose(_2dm_z(path), -want)  # bed elevation, positive up
    # the other formats keep the depth as it is
    path = write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth}, min_depth=floor)
    with netCDF4.Dataset(path) as ds:
        np.testing.assert_allclose(ds["mesh_node_depth"][:], depth)
    # without a floor, as given
    path = write_mesh(tmp_path / "plain.14", mesh, fmt="fort14", node_data={"depth": depth})
    np.testing.assert_allclose(_grd_depths(path), depth)


@pytest.mark.parametrize("fmt", ["fort14", "gr3", "2dm"])
def test_model_formats_need_a_depth_and_say_so(tmp_path, island_mesh, fmt):
    mesh, _ = island_mesh
    target = tmp_path / FORMATS[fmt].filename
    with pytest.raises(WriteError, match="depth"):
        write_mesh(target, mesh, fmt=fmt)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("node_data, face_data, needle", [
    ({"depth": np.ones(5)}, None, r"depth.*\(36,\)|36"),
    ({"metric": np.ones((36, 2))}, None, "metric"),
    ({"bad name": np.ones(36)}, None, "bad name"),
    ({"x": np.ones(36)}, None, "x"),
    (None, {"beta": np.ones(3)}, "beta"),
    ({"a": np.ones(36)}, {"a": np.ones(50)}, "a"),
])
def test_every_format_refuses_the_same_bad_data_and_writes_nothing(tmp_path, island_mesh,
                                                                    node_data, face_data, needle):
    mesh, _ = island_mesh
    messages = set()
    for name in ("nc", "msh", "vtu"):
        with pytest.raises(WriteError, match=needle) as info:
            write_mesh(tmp_path / FORMATS[name].filename, mesh, fmt=name, node_data=node_data,
                       face_data=face_data)
        messages.add(str(info.value).split(": ", 1)[1])  # after "cannot write <path>"
    assert len(messages) == 1, messages
    assert list(tmp_path.iterdir()) == []


def test_data_and_attributes_reach_the_files(tmp_path, island_mesh):
    mesh, depth = island_mesh
    beta = np.linspace(0.0, 1.0, mesh.n_elements).astype(np.float32)
    attrs = {"global": {"title": "a test", "parameters": {"s": 0.05}}, "beta": {"units": "one"}}
    nc = write_mesh(tmp_path / "mesh.nc", mesh, node_data={"depth": depth}, face_data={"beta": beta},
                    attrs=attrs)
    with netCDF4.Dataset(nc) as ds:
        # the lon/lat written are the points' own, by pyproj (not the mesh's stored copy)
        import pyproj

        lon, lat = pyproj.Transformer.from_crs(mesh.crs, 4326, always_xy=True).transform(
            ds["mesh_node_x"][:], ds["mesh_node_y"][:])
        np.testing.assert_allclose(ds["mesh_node_lon"][:], lon, atol=1e-9)
        np.testing.assert_allclose(ds["mesh_node_lat"][:], lat, atol=1e-9)
        assert ds["mesh_node_lon"].units == "degrees_east" and ds["mesh_node_lat"].units == "degrees_north"
        assert ds.title == "a test" and ds.parameters == '{"s": 0.05}'  # a dict stored as JSON
        assert ds["mesh_face_beta"].units == "one"  # the caller's key overrides the default
        assert ds["mesh_face_beta"].long_name.startswith("shape gauge beta")  # the rest stays
        assert ds["mesh_face_beta"].dtype == np.float32
        assert ds["mesh_node_depth"].positive == "down" and ds["mesh_node_depth"].units == "m"
    m = meshio.read(write_mesh(tmp_path / "mesh.vtu", mesh, node_data={"depth": depth},
                               face_data={"beta": beta}))
    np.testing.assert_allclose(m.point_data["depth"], depth)
    np.testing.assert_allclose(m.cell_data_dict["beta"]["triangle"], beta)
