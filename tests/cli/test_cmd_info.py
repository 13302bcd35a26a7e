"""``meshviz info`` reads every format ``meshviz mesh`` writes (issue 18, item 6), against the
run's report and independent readers; anything else is "unsupported format"."""

from __future__ import annotations

import json

import netCDF4
import numpy as np
import pytest

from meshviz.cli import main

SMALL = ["--bbox", "-8", "-4", "55", "58"]
EVERY = "all"


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("info") / "out"
    assert main(["mesh", *SMALL, "--quiet", "--max-passes", "2", "--format", EVERY,
                 "--out", str(out)]) == 0
    return out, json.loads((out / "report.json").read_text())


def _info(capsys, path, *extra) -> dict:
    assert main(["info", str(path), "--json", *extra]) == 0
    return json.loads(capsys.readouterr().out)


def _edges_of(tri: np.ndarray) -> tuple[int, int]:
    """(all, boundary) edges of triangles, counted here independently of meshviz."""
    count: dict = {}
    for a, b, c in tri.tolist():
        for e in ((a, b), (b, c), (c, a)):
            k = tuple(sorted(e))
            count[k] = count.get(k, 0) + 1
    return len(count), sum(1 for v in count.values() if v == 1)


@pytest.mark.parametrize("name", ["mesh.nc", "mesh.msh", "mesh.vtu", "fort.14", "hgrid.gr3",
                                  "hgrid.ll", "mesh.2dm"])
def test_info_reads_every_mesh_format(written, capsys, name):
    out, r = written
    c = r["counts"]
    info = _info(capsys, out / name)
    assert info["kind"] == "mesh"
    assert (info["n_vertices"], info["n_elements"]) == (c["vertices"], c["elements"])
    assert info["n_boundary_edges"] == c["boundary_edges"]
    if info["n_edges"] is not None:
        assert info["n_edges"] == c["edges"]
    assert info["tag_counts"]["open"] == c["boundary_edges_open"]
    assert info["tag_counts"]["coast"] == c["boundary_edges_coast"]
    # the open segments by name, as the report lists them (edges = nodes - 1 per string)
    opens = {o["name"]: o["nodes"] - o["strings"] for o in r["open_segments"]}
    assert {k: v for k, v in info["segment_counts"].items() if k.startswith("open")} == opens


def test_format_all_writes_every_format(written):
    from meshviz.core.io import FORMATS

    out, r = written
    every = {f.filename for f in FORMATS.values()}  # msh-bin shares mesh.msh
    assert sorted(p.name for p in out.iterdir()) == sorted(every | {"report.json"})
    assert set(r["files"]) == {n for n in FORMATS if n != "msh-bin"} | {"report"}


@pytest.mark.parametrize("name", ["mesh_net.nc", "mesh.mesh", "mesh.slf", "mesh_grd.dat",
                                  "mesh_dep.dat"])
def test_info_reads_the_new_model_grids(written, capsys, name):
    """Counts, extents, CRS and depth range of the D-Flow FM, MIKE, TELEMAC and FVCOM grids,
    against the report and mesh.nc read with bare netCDF4."""
    out, r = written
    c = r["counts"]
    info = _info(capsys, out / name)
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        x, y = ds["mesh_node_x"][:], ds["mesh_node_y"][:]
        depth = np.maximum(ds["mesh_node_depth"][:], r["model_depths"]["min_output_depth_m"])
    assert info["n_vertices"] == c["vertices"]
    assert info["n_elements"] in (None, c["elements"])  # mesh_dep.dat has no cells
    assert info["n_boundary_edges"] in (None, c["boundary_edges"])
    assert info["bbox"] == [float(x.min()), float(x.max()), float(y.min()), float(y.max())]
    assert info["crs"] in (None, r["input"]["crs"])  # FVCOM files hold no CRS
    np.testing.assert_allclose(info["depth_range"], [depth.min(), depth.max()], rtol=1e-6)


@pytest.mark.parametrize("name", ["mesh.cli", "mesh_obc.dat", "mesh.mesh"])
def test_info_reads_the_boundary_files(written, capsys, name):
    """The boundary nodes of the TELEMAC .cli, the FVCOM open nodes and the MIKE codes, against
    the report's segments."""
    out, r = written
    info = _info(capsys, out / name)
    opens = [s for s in r["segments"] if s["kind"] == "open"]
    strings = info["strings"]
    open_nodes = sum(b["nodes"] for b in strings if b["kind"] == "open")
    # each open string's nodes, a node shared by two open strings (a corner) once
    corners = len(opens) - len({tuple(s["start"]) for s in opens} - {tuple(s["end"]) for s in opens}) \
        if opens else 0
    assert sum(s["nodes"] for s in opens) - open_nodes in range(0, corners + 1)
    if name == "mesh.mesh":
        assert [b["type"] for b in strings if b["kind"] == "open"] == list(range(2, 2 + len(opens)))
    if name == "mesh.cli":
        boundary_nodes = r["counts"]["boundary_edges"]  # one node per boundary edge on rings
        assert info["n_boundary_nodes"] == boundary_nodes


def test_info_of_the_model_formats_against_the_files_themselves(written, capsys):
    out, r = written
    # fort.14 read by hand: its own triangles give the edge counts
    lines = (out / "fort.14").read_text().splitlines()
    ne, np_ = (int(v) for v in lines[1].split()[:2])
    tri = np.array([[int(v) for v in ln.split()[2:5]] for ln in lines[2 + np_:2 + np_ + ne]])
    depth = np.array([float(ln.split()[3]) for ln in lines[2:2 + np_]])
    info = _info(capsys, out / "fort.14")
    assert (info["n_edges"], info["n_boundary_edges"]) == _edges_of(tri)
    assert info["depth_range"] == [depth.min(), depth.max()]
    assert depth.min() >= 1.0  # --min-output-depth's default
    assert [s["name"] for s in info["strings"] if s["kind"] == "open"] == [
        s["name"] for s in r["segments"] if s["kind"] == "open"]
    assert info["lonlat_bbox"] is not None and info["crs"] == "WGS 84 (lon/lat)"
    # hgrid.gr3 names its CRS in the title
    assert _info(capsys, out / "hgrid.gr3")["crs"] == r["input"]["crs"]
    # 2DM through py2dm
    py2dm = pytest.importorskip("py2dm")
    with py2dm.Reader(str(out / "mesh.2dm")) as m:
        strings = [s.name for s in m.iter_node_strings()]
        n_nodes, n_elements = m.num_nodes, m.num_elements
    info = _info(capsys, out / "mesh.2dm")
    assert (info["n_vertices"], info["n_elements"]) == (n_nodes, n_elements)
    assert [s["name"] for s in info["strings"]] == strings


def test_info_reads_a_report(written, capsys):
    out, r = written
    info = _info(capsys, out / "report.json")
    assert info["kind"] == "report" and info["report"]["counts"] == r["counts"]
    assert main(["info", str(out / "report.json")]) == 0
    text = capsys.readouterr().out
    assert f"vertices: {r['counts']['vertices']:,}" in text
    assert "open segment open-west:" in text


def test_info_finds_a_netcdf_grid_by_its_bytes_and_takes_variable(tmp_path, capsys):
    path = tmp_path / "relief.grd"  # a GMT-style name for a netCDF grid
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("x", 5)
        ds.createDimension("y", 4)
        ds.createVariable("x", "f8", ("x",))[:] = np.linspace(-8, -4, 5)
        ds.createVariable("y", "f8", ("y",))[:] = np.linspace(55, 58, 4)
        for name, value in (("z1", -50.0), ("z2", -80.0)):
            v = ds.createVariable(name, "f4", ("y", "x"))
            v.units = "m"
            v[:] = np.full((4, 5), value)
    assert main(["info", str(path)]) == 1
    err = capsys.readouterr().err
    assert "--variable NAME" in err  # advice that works: info has --variable
    info = _info(capsys, path, "--variable", "z2")
    assert info["kind"] == "bathymetry" and info["variable"] == "z2"
    assert info["elevation_min"] == -80.0


@pytest.mark.parametrize("name, content", [("notes.txt", "hello\n"), ("data.json", "[1, 2]"),
                                           ("empty.nc", "")])
def test_info_says_unsupported_format(tmp_path, capsys, name, content):
    path = tmp_path / name
    path.write_text(content)
    assert main(["info", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"meshviz: error: cannot read {path}: ")
    assert "unsupported format" in err or "not a" in err
    assert "--positive" not in err
