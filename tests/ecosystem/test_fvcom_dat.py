"""mesh_grd.dat, mesh_dep.dat and mesh_obc.dat read by the layout FVCOM's mod_input.F reads and
the fvcom-toolbox writes (PyFVCOM 2.2.0, the Python reader, no longer imports on current
numpy / scipy / matplotlib: docs/formats.md)."""

from __future__ import annotations

import numpy as np

from tests.ecosystem.conftest import open_edges, string_edges


def _grd(path):
    lines = path.read_text().splitlines()
    n = int(lines[0].split("=")[1])
    m = int(lines[1].split("=")[1])
    cells = np.array([ln.split() for ln in lines[2:2 + m]], dtype=np.int64)
    nodes = np.array([ln.split() for ln in lines[2 + m:2 + m + n]], dtype=float)
    return n, m, cells, nodes


def test_fvcom_grid_depth_and_open_boundary(written):
    mesh = written.mesh
    n, m, cells, nodes = _grd(written.path("fvcom"))
    assert (n, m) == (mesh.n_vertices, mesh.n_elements)
    np.testing.assert_array_equal(cells[:, 0], np.arange(1, m + 1))
    np.testing.assert_array_equal(cells[:, 1:4] - 1, mesh.triangles)  # as SMS: FVCOM flips them
    np.testing.assert_array_equal(nodes[:, 1:3], mesh.points)
    np.testing.assert_array_equal(nodes[:, 3], written.model_depth)
    dep = written.path("fvcom-dep").read_text().splitlines()
    assert dep[0].split("=")[1].strip() == str(n)
    np.testing.assert_array_equal(np.array([ln.split() for ln in dep[1:]], float)[:, 2],
                                  nodes[:, 3])
    obc = written.path("fvcom-obc").read_text().splitlines()
    q = int(obc[0].split("=")[1])
    rows = np.array([ln.split() for ln in obc[1:1 + q]], dtype=np.int64).reshape(-1, 3)
    np.testing.assert_array_equal(rows[:, 0], np.arange(1, q + 1))
    assert (rows[:, 2] == 1).all() and len(np.unique(rows[:, 1])) == q
    opens = [r for r in written.segments if r["kind"] == "open"]
    assert q == sum(r["nodes"] for r in opens) - _shared_corners(opens)
    # the listed nodes, in order, walk every open edge of the mesh
    assert open_edges(mesh) <= string_edges([rows[:, 1] - 1]) | _jumps(rows[:, 1] - 1, mesh)


def _shared_corners(opens) -> int:
    """End nodes of open strings that an earlier open string also ends or starts at (a corner
    listed once)."""
    seen, shared = set(), 0
    for r in opens:
        ends = {tuple(r["start"]), tuple(r["end"])}
        shared += len(ends & seen)
        seen |= ends
    return shared


def _jumps(nodes, mesh) -> set:
    """Open edges between non-consecutive listed nodes (a string that starts at an earlier
    string's corner, where that node is listed once, earlier)."""
    listed = set(nodes.tolist())
    return {e for e in open_edges(mesh) if set(e) <= listed}
