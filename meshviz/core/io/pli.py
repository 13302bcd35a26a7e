"""D-Flow FM polyline files (``mesh_bnd.pli``): the open boundaries, beside the net file.

Layout (Deltares' .pli: one block per polyline)::

    * meshviz open boundary 1 of 6, WGS 84 / UTM zone 30N (EPSG:32630), metres
    open-west                    the block's name: the segment's (open-west, open-south.2 ...)
    27 2                         rows, columns
    x y                          the string's nodes, metres of the mesh CRS

One block per open string of :func:`~meshviz.core.geo.nodestrings.node_strings`, in the stated
order, both end nodes included, so that D-Flow FM finds every open boundary link of the net
next to a polyline. A ``[Boundary]`` of the external-forcings file takes a polyline file as
its ``locationFile``: split the blocks into files of their own where each boundary gets its
own forcing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.geo.nodestrings import node_strings, string_names
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.grd import crs_token
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows


def write(p: Payload) -> Path:
    """Write the open strings of a Mesh payload as a .pli polyline file."""
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    names = string_names(strings, p)[0]
    token = crs_token(p.crs)
    crs = f"{p.crs.name}" + (f" ({token})" if token else "")
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            for k, (s, name) in enumerate(zip(strings.open, names), 1):
                xy = p.points[np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes]  # a ring closed
                f.write(f"* meshviz open boundary {k} of {len(names)}, {crs}, metres\n"
                        f"{name}\n{len(xy)} 2\n".encode())
                write_rows(f, [xy[:, 0], xy[:, 1]])
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a .pli for :func:`meshviz.core.io.read_mesh`: its polylines, their names and
    points (a polyline file holds no mesh: the counts are None)."""
    lines = [ln for ln in path.read_text(encoding="utf-8").splitlines()
             if ln.strip() and not ln.startswith("*")]
    strings, i = [], 0
    while i < len(lines):
        name, rows = lines[i].strip(), int(lines[i + 1].split()[0])
        strings.append({"kind": "open", "name": name, "nodes": rows, "type": None})
        i += 2 + rows
    if i != len(lines):
        raise ValueError("the last polyline is short")
    return {"n_vertices": None, "n_elements": None, "n_edges": None, "n_boundary_edges": None,
            "tag_counts": {}, "segment_counts": {}, "bbox": None, "lonlat_bbox": None,
            "crs": None, "node_data": [], "face_data": [], "global_attrs": {},
            "strings": strings, "n_boundary_nodes": int(np.sum([s["nodes"] for s in strings]))}
