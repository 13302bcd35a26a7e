"""Several formats at once (meshviz.core.io.many): what the forked writers write is what one
process writes, byte for byte for the text formats and array for array for the others; the
paths come back in the order asked; a writer that fails stops the others and is the error."""

from __future__ import annotations

import netCDF4
import numpy as np
import pytest

from meshviz.core.errors import WriteError
from meshviz.core.io import FORMATS
from meshviz.core.io.many import write_many
from meshviz.core.outputs import Outputs

FORMATS_ASKED = ["vtu", "fort14", "nc", "2dm", "msh", "gr3"]


def test_forked_writers_write_what_one_process_writes(tmp_path, island_mesh):
    mesh, depth = island_mesh
    one, two = tmp_path / "one", tmp_path / "two"
    one.mkdir()
    two.mkdir()
    a = write_many(one, Outputs(mesh, {"depth": depth}), FORMATS_ASKED, workers=1)
    ticks = []
    b = write_many(two, Outputs(mesh, {"depth": depth}), FORMATS_ASKED, workers=3, on_tick=ticks.append)
    assert list(a) == list(b) == FORMATS_ASKED
    assert all(p.parent == one and p.name == FORMATS[n].filename for n, p in a.items())
    for name in FORMATS_ASKED:
        if name == "nc":  # its history attribute holds the time of writing
            with netCDF4.Dataset(a[name]) as x, netCDF4.Dataset(b[name]) as y:
                for v in x.variables:
                    np.testing.assert_array_equal(x[v][:], y[v][:])
        else:
            assert a[name].read_bytes() == b[name].read_bytes(), name
    assert sorted(p.name for p in two.iterdir()) == sorted(FORMATS[n].filename for n in FORMATS_ASKED)


def test_a_failing_writer_is_the_error_and_nothing_is_left(tmp_path, island_mesh):
    mesh, _ = island_mesh  # no depth: fort.14 cannot be written
    with pytest.raises(WriteError, match="depth"):
        write_many(tmp_path, Outputs(mesh), ["nc", "fort14", "msh"], workers=2)
    assert not list(tmp_path.glob(".*.tmp")) and not (tmp_path / "fort.14").exists()


def test_one_worker_or_one_format_writes_in_this_process(tmp_path, island_mesh, monkeypatch):
    """No child process then: a write_mesh patched here sees every call."""
    import meshviz.core.io as io

    mesh, depth = island_mesh
    real, calls = io.write_mesh, []

    def recording(path, *a, **k):
        calls.append(k.get("fmt"))
        return real(path, *a, **k)

    monkeypatch.setattr(io, "write_mesh", recording)
    write_many(tmp_path, Outputs(mesh, {"depth": depth}), ["nc", "msh"], workers=1)
    write_many(tmp_path, Outputs(mesh, {"depth": depth}), ["vtu"], workers=4)
    assert calls == ["nc", "msh", "vtu"]
