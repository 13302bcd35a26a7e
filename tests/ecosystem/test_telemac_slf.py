"""mesh.slf read by xarray-selafin (the SELAFIN engine for xarray), and mesh.cli by the layout
TELEMAC reads (13 columns, LIHBOR ... K), against the mesh's boundary."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest

from tests.ecosystem.conftest import edge_set, land_edges, open_edges

pytestmark = pytest.mark.filterwarnings("ignore")


def test_xarray_selafin_reads_geometry_bottom_and_boundary_numbering(written):
    pytest.importorskip("xarray_selafin")
    import xarray as xr

    mesh = written.mesh
    ds = xr.open_dataset(written.path("telemac"), engine="selafin")
    assert ds.attrs["float_size"] == 8  # SERAFIND: metres of UTM kept exactly
    np.testing.assert_array_equal(ds["x"].values, mesh.points[:, 0])
    np.testing.assert_array_equal(ds["y"].values, mesh.points[:, 1])
    np.testing.assert_array_equal(np.asarray(ds.attrs["ikle2"]) - 1, mesh.triangles)
    assert ds.attrs["variables"]["B"] == ("BOTTOM", "M")
    np.testing.assert_array_equal(ds["B"].values[0], -written.model_depth)  # elevation, up
    assert pyproj.CRS.from_user_input(ds.attrs["title"].split()[0]) == mesh.crs
    # IPOBO numbers the boundary nodes 1..q in the .cli's order
    cli = np.loadtxt(written.path("cli"), dtype=float, ndmin=2)
    ipobo = np.asarray(ds.attrs["ipobo"])
    np.testing.assert_array_equal(np.flatnonzero(ipobo)[np.argsort(ipobo[ipobo > 0])],
                                  cli[:, 11].astype(int) - 1)


def test_cli_codes_land_and_open_nodes_along_the_boundary(written):
    mesh = written.mesh
    cli = np.loadtxt(written.path("cli"), dtype=float, ndmin=2)
    assert cli.shape[1] == 13
    node, rank = cli[:, 11].astype(int) - 1, cli[:, 12].astype(int)
    np.testing.assert_array_equal(rank, np.arange(1, len(cli) + 1))
    assert sorted(node.tolist()) == sorted(np.unique(mesh.boundary_edges).tolist())
    codes = {tuple(r) for r in cli[:, [0, 1, 2, 7]].astype(int).tolist()}
    assert codes <= {(2, 2, 2, 2), (5, 4, 4, 4)}
    liquid = dict(zip(node.tolist(), (cli[:, 0] == 5).tolist()))
    # open edges have both nodes liquid; land edges are walls (not both liquid, unless both
    # ends are open-string ends)
    assert all(liquid[a] and liquid[b] for a, b in open_edges(mesh))
    # consecutive lines walk the boundary: each step is a boundary edge, except the jumps
    # from one ring to the next (one per ring)
    steps = edge_set(zip(node[:-1], node[1:]))
    rings = 1 + sum(r["island"] and r["start"] == r["end"] for r in written.segments) \
        if written.segments else 1
    assert len(steps - edge_set(mesh.boundary_edges)) <= rings
    assert edge_set(mesh.boundary_edges) == open_edges(mesh) | land_edges(mesh)
