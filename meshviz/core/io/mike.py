"""MIKE 21/3 FM mesh files (``mesh.mesh``), as MIKE and mikeio read them.

Layout (DHI's ASCII .mesh)::

    100079 1000 n PROJECTION          item type (bathymetry), unit (metre), nodes, projection
    i x y z code                       n lines: 1-based node, metres of the CRS, bed elevation
                                       z = -depth (m, positive up), boundary code
    m 3 21                             elements, nodes per element, 21 = triangles
    j n1 n2 n3                         m lines: counter-clockwise triangles

The codes: 0 in the water, 1 on land (coast and islands), 2, 3, ... on the open strings of
:func:`~meshviz.core.geo.nodestrings.node_strings` in their stated order (the first open
string is code 2: open-west on a bbox). A node where an open string meets land carries the
open code, so both ends of every open edge are coded open; a corner shared by two open
strings carries the code of the first. The projection is the mesh CRS as ESRI WKT, the form
MIKE's projection files (.prj) use. Depths are raised to the payload's ``min_depth`` first.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.errors import ReadError
from meshviz.core.geo.nodestrings import node_strings, string_names
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows

#: DHI's EUM item type "Bathymetry" and unit "meter".
ITEM_BATHYMETRY, UNIT_METRE = 100079, 1000
#: Element-table type of a triangles-only mesh.
TRIANGLES = 21
LAND, FIRST_OPEN = 1, 2


def node_codes(p: Payload) -> tuple[np.ndarray, list[str]]:
    """(n,) int boundary code per node (0 water, 1 land, 2 + k the k-th open string) and the
    open strings' names, code 2 first."""
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    codes = np.zeros(p.n, np.int64)
    for s in strings.land:
        codes[s.nodes] = LAND
    for k in reversed(range(len(strings.open))):  # reversed: the first string wins a corner
        codes[strings.open[k].nodes] = FIRST_OPEN + k
    return codes, string_names(strings, p)[0]


def write(p: Payload) -> Path:
    """Write a Mesh payload as a MIKE FM .mesh; ``node_data["depth"]`` (m, positive down) is
    required."""
    depth = p.model_depth("the MIKE mesh")
    codes, _ = node_codes(p)
    projection = p.crs.to_wkt("WKT1_ESRI")
    tri = p.triangles
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            f.write(f"{ITEM_BATHYMETRY} {UNIT_METRE} {p.n} {projection}\n".encode())
            write_rows(f, [np.arange(1, p.n + 1), p.points[:, 0], p.points[:, 1], -depth + 0.0,
                           codes])
            f.write(f"{len(tri)} 3 {TRIANGLES}\n".encode())
            write_rows(f, [np.arange(1, len(tri) + 1), *(tri + 1).T])
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a MIKE .mesh for :func:`meshviz.core.io.read_mesh`: counts, extents, the
    projection, depths (from z, positive up), the nodes of each boundary code."""
    import io

    import pyproj

    from meshviz.core.io.grd import _edge_counts

    with open(path, "rb") as fh:
        head = fh.readline().decode("utf-8", "replace").split(None, 3)
        data = fh.read()
    try:
        n = int(head[2])
    except (IndexError, ValueError):
        raise ReadError(f"cannot read {path}: line 1 is not 'type unit nodes projection' "
                        "(not a MIKE mesh?)") from None
    lines = data.split(b"\n", n + 1)
    nodes = np.loadtxt(io.BytesIO(b"\n".join(lines[:n])), ndmin=2)
    m = int(lines[n].split()[0])
    tri = np.loadtxt(io.BytesIO(lines[n + 1]), dtype=np.int64, ndmin=2, max_rows=m)[:, 1:4] - 1
    projection = head[3].strip() if len(head) > 3 else ""
    try:
        crs = pyproj.CRS.from_user_input(projection).name
    except pyproj.exceptions.CRSError:
        crs = projection or None
    n_edges, n_boundary = _edge_counts(tri, n)
    codes = nodes[:, 4].astype(np.int64)
    xy = nodes[:, 1:3]
    return {
        "n_vertices": n, "n_elements": int(len(tri)), "n_edges": n_edges,
        "n_boundary_edges": n_boundary, "tag_counts": {}, "segment_counts": {},
        "bbox": (float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()),
                 float(xy[:, 1].max())),
        "lonlat_bbox": None, "crs": crs, "node_data": ["bed elevation", "code"], "face_data": [],
        "global_attrs": {}, "depth_range": (float(-nodes[:, 3].max()), float(-nodes[:, 3].min())),
        "strings": [{"kind": "land" if c == LAND else "open", "name": f"code {c}",
                     "nodes": int(np.count_nonzero(codes == c)), "type": int(c)}
                    for c in np.unique(codes[codes > 0]).tolist()],
    }
