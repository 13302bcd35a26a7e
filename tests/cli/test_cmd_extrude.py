"""``meshviz extrude``: a UGRID surface mesh to a VTU of wedges that VTK reads."""

import json

import numpy as np
import pyproj
import pytest

from meshviz.cli import main
from meshviz.core.io import write_mesh
from meshviz.core.mesh import Mesh


def _surface(path, depth=True):
    # 3 × 3 vertices, 8 triangles, 1 km spacing in UTM 30N; depth 10 m to 90 m
    x, y = np.meshgrid(500_000.0 + 1000.0 * np.arange(3), 6_200_000.0 + 1000.0 * np.arange(3))
    pts = np.column_stack([x.ravel(), y.ravel()])
    tri = []
    for j in range(2):
        for i in range(2):
            a = 3 * j + i
            tri += [[a, a + 1, a + 4], [a, a + 4, a + 3]]
    tri = np.array(tri)
    ring = [0, 1, 2, 5, 8, 7, 6, 3]
    edges = np.array([[ring[k], ring[(k + 1) % 8]] for k in range(8)])
    crs = pyproj.CRS.from_epsg(32630)
    lon, lat = pyproj.Transformer.from_crs(crs, 4326, always_xy=True).transform(pts[:, 0], pts[:, 1])
    mesh = Mesh(pts, tri, edges, np.ones(8, np.int8), crs, np.column_stack([lon, lat]))
    d = 10.0 * (1 + np.arange(9.0))
    write_mesh(path, mesh, node_data={"depth": d} if depth else None,
               attrs={"global": {"parameters": json.dumps({"metric": {"s": 0.05, "depth_min": 10.0}})}})
    return pts, tri, d


def _read_vtu(path):
    vtk = pytest.importorskip("vtkmodules.vtkIOXML")
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def test_extrude_writes_wedges_vtk_reads(tmp_path, capsys):
    from vtkmodules.util.numpy_support import vtk_to_numpy

    pts, tri, d = _surface(tmp_path / "m.nc")
    out = tmp_path / "prisms.vtu"
    assert main(["extrude", str(tmp_path / "m.nc"), "--levels", "4", "--out", str(out)]) == 0
    line = capsys.readouterr().out
    assert "8 columns × 4 σ-layers = 32 wedges" in line and "s = 0.05" in line
    ug = _read_vtu(out)
    assert ug.GetNumberOfCells() == 32 and ug.GetNumberOfPoints() == 9 * 5
    types = {ug.GetCellType(i) for i in range(ug.GetNumberOfCells())}
    assert types == {13}  # VTK_WEDGE, as ParaView reads them
    z = vtk_to_numpy(ug.GetPoints().GetData())[:, 2]
    assert z.min() == pytest.approx(-90.0) and z.max() == 0.0
    cd = ug.GetCellData()
    layer = vtk_to_numpy(cd.GetArray("layer"))
    assert sorted(set(layer.tolist())) == [0, 1, 2, 3]
    hc = vtk_to_numpy(cd.GetArray("hc_over_s"))
    # triangle 0 = vertices 0, 1, 4: depths 10, 20, 50 → HC = (50 − 10)/(80/3) = 1.5, / s = 30
    assert hc[0] == pytest.approx(1.5 / 0.05)
    from vtkmodules.vtkFiltersVerdict import vtkCellSizeFilter

    f = vtkCellSizeFilter()
    f.SetInputData(ug)
    f.Update()
    vol = vtk_to_numpy(f.GetOutput().GetCellData().GetArray("Volume"))
    assert (vol > 0).all()  # the wedges are ordered the way VTK expects
    assert vol.sum() == pytest.approx(4e6 * d.mean(), rel=0.2)


def test_extrude_depth_from_the_bathymetry(tmp_path, capsys):
    _surface(tmp_path / "m.nc", depth=False)
    out = tmp_path / "p.vtu"
    assert main(["extrude", str(tmp_path / "m.nc"), "--levels", "2", "--out", str(out)]) == 0
    assert "depth from" in capsys.readouterr().out and out.exists()


@pytest.mark.parametrize("args,msg,rc", [
    (["--levels", "0"], "argument --levels: expected an integer ≥ 1", 2),  # a usage error
    (["--levels", "201"], "--levels must be an integer in 1..200", 1),
    (["--out", "prisms.txt"], ".vtu", 1),
    (["--min-depth", "-1"], "--min-depth must be a positive number", 1),
    (["--min-depth", "1e9"], "--min-depth 1e+09 m is deeper than any sea", 1),
    (["--depth-floor", "2e4"], "--depth-floor 20000 m is deeper than any sea", 1),
    (["--stretch", "50"], "--stretch must be a number in [0, 20]", 1),
])
def test_extrude_refuses_bad_input(tmp_path, capsys, monkeypatch, args, msg, rc):
    monkeypatch.chdir(tmp_path)
    _surface(tmp_path / "m.nc")
    argv = ["extrude", "m.nc", "--out", "p.vtu", *args]
    assert main(argv) == rc
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and msg in err and err.startswith("meshviz")
    assert ": error: " in err
    assert not (tmp_path / "p.vtu").exists() and not list(tmp_path.glob(".*tmp"))


def test_extrude_missing_or_not_a_mesh(tmp_path, capsys):
    assert main(["extrude", str(tmp_path / "nope.nc"), "--out", str(tmp_path / "p.vtu")]) == 1
    assert "not found" in capsys.readouterr().err
    (tmp_path / "bad.nc").write_text("x")
    assert main(["extrude", str(tmp_path / "bad.nc"), "--out", str(tmp_path / "p.vtu")]) == 1
    assert capsys.readouterr().err.count("\n") == 1
