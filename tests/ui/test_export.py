"""File > Export writes what ``meshviz mesh`` writes: the explorer's mesh.nc of Table 1's coarse
mesh against the CLI's mesh.nc of the same run (the session's ``meshviz mesh --preset coarse``),
variable by variable, and a model grid with its boundary segments."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from tests.ui.conftest import wait_mesh

pytestmark = pytest.mark.gui

#: Attributes that say when and by whom a file was written, not what it holds.
_WHEN = {"history"}


def _contents(path) -> dict:
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        out = {"global": {k: ds.getncattr(k) for k in ds.ncattrs() if k not in _WHEN}}
        for name, v in ds.variables.items():
            out[name] = ({k: v.getncattr(k) for k in v.ncattrs()}, np.asarray(v[...]))
    return out


def test_export_writes_the_clis_data_and_segments(win, qtbot, tmp_path, coarse_job):
    from meshviz.core.io import read_mesh

    wait_mesh(qtbot, win)
    out, _, report = coarse_job
    mesh = win.result.mesh
    assert (mesh.n_vertices, mesh.n_elements) == (report["counts"]["vertices"], report["counts"]["elements"])
    assert win.export_mesh(tmp_path / "mesh.nc")
    ours, cli = _contents(tmp_path / "mesh.nc"), _contents(out / "mesh.nc")
    assert ours.keys() == cli.keys()
    assert {"mesh_node_depth", "mesh_node_h_par", "mesh_node_h_perp", "mesh_node_metric",
            "mesh_face_beta", "mesh_edge_boundary_segment"} <= ours.keys()
    for name in cli:
        if name == "global":
            assert ours[name] == cli[name]
            continue
        attrs, values = ours[name]
        assert attrs.keys() == cli[name][0].keys(), name
        np.testing.assert_array_equal(values, cli[name][1], err_msg=name)
    # a model grid from the explorer: its strings are the report's segments
    assert win.export_mesh(tmp_path / "fort.14")
    strings = read_mesh(tmp_path / "fort.14")["strings"]
    assert [s["name"] for s in strings if s["kind"] == "open"] == \
        [r["name"] for r in report["segments"] if r["kind"] == "open"]
