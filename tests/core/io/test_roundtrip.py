"""Every format written and read back (``meshviz info``'s reader), parametrised over shared
meshes as meshio's tests do: the counts, the extents, the CRS, the depths (floored in the model
grids), the boundary segments, each against the mesh written (hand-made, so the expected values
come from its construction, not from the writers)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.io import FORMATS, read_mesh, write_mesh
from meshviz.core.mesh import COAST, OPEN
from tests.conftest import make_island_mesh

#: The model grids' floor in these tests, m: above the shallowest vertex (10 m), so it shows.
FLOOR = 12.0


def _island():
    """One open side (west, 5 edges), a coast of 15 edges, an island of 4 (hand-made)."""
    mesh, depth = make_island_mesh()
    return mesh, depth, {"open": 5, "coast": 19}, 1


def _two_sides():
    """The west and south sides open as two segments (labels 11, 12), sharing the SW corner."""
    mesh, depth = make_island_mesh()
    p, e = mesh.points, mesh.boundary_edges
    west = (p[e, 0] == 500_000).all(axis=1)
    south = (p[e, 1] == 6_000_000).all(axis=1)
    labels = np.where(west, 11, np.where(south, 12, 1)).astype(np.int32)
    mesh = dataclasses.replace(mesh, boundary_tags=np.where(labels > 1, OPEN, COAST).astype(np.int8),
                               boundary_labels=labels,
                               label_names={1: "coast", 11: "open-west", 12: "open-south"})
    return mesh, depth, {"open": 10, "coast": 14}, 2


def _basin():
    """No open boundary: the outer ring (20 edges) and the island (4) are coast."""
    mesh, depth = make_island_mesh()
    mesh = dataclasses.replace(mesh, boundary_tags=np.full(len(mesh.boundary_tags), COAST, np.int8))
    return mesh, depth, {"open": 0, "coast": 24}, 0


MESHES = {"island": _island, "two-sides": _two_sides, "basin": _basin}
WRITTEN = [name for name in FORMATS]


@pytest.mark.parametrize("fmt", WRITTEN)
@pytest.mark.parametrize("which", list(MESHES))
def test_write_read(tmp_path, which, fmt):
    mesh, depth, edges, n_open = MESHES[which]()
    f = FORMATS[fmt]
    path = write_mesh(tmp_path / f.filename, mesh, node_data={"depth": depth}, fmt=fmt,
                      min_depth=FLOOR)
    assert [p.name for p in tmp_path.iterdir()] == [f.filename]  # no temporary left
    s = read_mesh(path)
    assert s["format"] == ("msh" if fmt == "msh-bin" else fmt)
    for key, want in (("n_vertices", 36), ("n_elements", 48), ("n_edges", 84),
                      ("n_boundary_edges", 24)):
        assert s[key] in (None, want), key
    if s["bbox"] is not None:
        assert s["bbox"] == (500_000.0, 505_000.0, 6_000_000.0, 6_005_000.0)
    if s["lonlat_bbox"] is not None:
        lon, lat = mesh.lonlat.T
        assert s["lonlat_bbox"] == (lon.min(), lon.max(), lat.min(), lat.max())
    if s["crs"] is not None:
        assert s["crs"] == ("WGS 84 (lon/lat)" if fmt in ("fort14", "ll") else "WGS 84 / UTM zone 30N")
    if s.get("depth_range") is not None:
        assert s["depth_range"] == ((FLOOR if f.model else 10.0), 45.0)
    if s["tag_counts"]:
        assert {k: v for k, v in s["tag_counts"].items() if v} == \
            {k: v for k, v in edges.items() if v}
    if s.get("strings") is not None:
        # one entry per open string, per MIKE code; the .cli and _obc.dat group by code / type
        grouped = fmt in ("cli", "fvcom-obc")
        assert [b["kind"] for b in s["strings"]].count("open") == (min(n_open, 1) if grouped else n_open)


@pytest.mark.parametrize("fmt", [n for n in FORMATS if FORMATS[n].model])
def test_model_grids_need_depth_and_leave_nothing(tmp_path, fmt):
    from meshviz.core.errors import WriteError

    mesh, _, _, _ = _island()
    with pytest.raises(WriteError, match=r"cannot write .*needs node_data\['depth'\]"):
        write_mesh(tmp_path / FORMATS[fmt].filename, mesh, fmt=fmt)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name, fmt", [("fort.14", "fort14"), ("hgrid.ll", "ll"),
                                       ("x_net.nc", "dflowfm"), ("x.nc", "nc"),
                                       ("a_grd.dat", "fvcom"), ("a_obc.dat", "fvcom-obc"),
                                       ("m.mesh", "mike"), ("m.slf", "telemac"), ("m.cli", "cli"),
                                       ("MESH_NET.NC", "dflowfm"), ("_net.nc", "nc")])
def test_the_file_name_selects_the_format(name, fmt):
    from meshviz.core.io import format_for_path

    assert format_for_path(name).name == fmt
