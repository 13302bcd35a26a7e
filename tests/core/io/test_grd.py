"""The layout fort.14 and hgrid.gr3 share (meshviz.core.io.grd), read from files another tool
wrote by hand: counts from the published layout, boundary edges counted from the triangles
(so they do not depend on how a tool closes its strings), unnamed strings numbered, a
truncated file refused."""

from __future__ import annotations

import pytest

from meshviz.core.io.grd import summarize

#: Two triangles of a unit square in lon/lat, its south side an open boundary, the other three
#: sides one land boundary (IBTYPE 20), written without names, the land string not closed.
FORT14 = """other tool's grid
2 4
1 -5.0 55.0 10.0
2 -4.9 55.0 12.5
3 -4.9 55.1 30.0
4 -5.0 55.1 7.0
1 3 1 2 3
2 3 1 3 4
1 = NOPE
2 = NETA
2 0
1
2
1 = NBOU
4 = NVEL
4 20
2
3
4
1
"""


def test_another_tools_fort14(tmp_path):
    path = tmp_path / "fort.14"
    path.write_text(FORT14)
    s = summarize(path, True, "fort.14")
    assert (s["n_vertices"], s["n_elements"], s["n_edges"], s["n_boundary_edges"]) == (4, 2, 5, 4)
    assert s["depth_range"] == (7.0, 30.0)
    assert s["lonlat_bbox"] == (-5.0, -4.9, 55.0, 55.1) and s["bbox"] is None
    assert s["tag_counts"] == {"open": 1, "coast": 3}
    assert [(x["kind"], x["name"], x["nodes"], x["type"]) for x in s["strings"]] == [
        ("open", "open 1", 2, 0), ("land", "land 1", 4, 20)]
    assert s["global_attrs"]["title"] == "other tool's grid"


@pytest.mark.parametrize("cut, needle", [(1, "fewer than two lines"), (4, "announces 4 nodes and 2 elements"),
                                         (2, "announces")])
def test_a_truncated_file_is_refused(tmp_path, cut, needle):
    path = tmp_path / "fort.14"
    path.write_text("\n".join(FORT14.splitlines()[:cut]) + "\n")
    with pytest.raises(ValueError, match=needle):
        summarize(path, True, "fort.14")
