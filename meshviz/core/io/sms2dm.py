"""SMS 2D mesh files (``mesh.2dm``), which QGIS reads through MDAL.

Layout (Aquaveo SMS "2dm" cards)::

    MESH2D
    MESHNAME "meshviz"
    NUM_MATERIALS_PER_ELEM 1
    E3T id n1 n2 n3 1                 triangles, counter-clockwise, material 1
    ND id x y z                       nodes: metres of the mesh CRS; z = bed elevation, m,
                                      positive up (= -depth), what MDAL calls "Bed Elevation"
    NS n1 n2 ... -nk name             boundary node strings, 10 ids a line, the last one
                                      negative and followed by the string's name (as py2dm
                                      reads and writes it); closed strings repeat their
                                      first node
    BEGPARAMDEF ... ENDPARAMDEF       not written

The strings are those of :func:`~meshviz.core.geo.nodestrings.node_strings` (open strings, one
per open segment in the stated order, then land strings, water on the left), named by their
segment (``open-west``, ``coast``, ``open-east.2`` ...). Bed elevations are the depths raised
to the payload's ``min_depth``. 2DM has no CRS: give QGIS the CRS of ``mesh.nc``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.errors import ReadError
from meshviz.core.geo.nodestrings import node_strings, string_names
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.grd import _edge_counts
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows

_PER_LINE = 10


def write(p: Payload) -> Path:
    """Write a Mesh payload as SMS 2DM; ``node_data["depth"]`` (m, positive down) is required."""
    depth = p.model_depth("2dm")
    tri = p.triangles
    strings = node_strings(p.points, tri, p.edges, p.tags, p.labels, p.lonlat)
    open_names, land_names = string_names(strings, p)
    m = len(tri)
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            f.write(b'MESH2D\nMESHNAME "meshviz"\nNUM_MATERIALS_PER_ELEM 1\n')
            write_rows(f, [np.full(m, b"E3T"), np.arange(1, m + 1), *(tri + 1).T,
                           np.ones(m, np.int8)])
            write_rows(f, [np.full(p.n, b"ND"), np.arange(1, p.n + 1), p.points[:, 0],
                           p.points[:, 1], -depth + 0.0])
            for s, name in zip([*strings.open, *strings.land], [*open_names, *land_names]):
                ids = s.nodes + 1
                if s.closed:
                    ids = np.append(ids, ids[0])
                ids[-1] = -ids[-1]
                pad = -len(ids) % _PER_LINE
                table = np.append(ids, np.zeros(pad, np.int64)).reshape(-1, _PER_LINE)
                for k, row in enumerate(table):
                    tail = f" {name}" if k == len(table) - 1 else ""
                    f.write(("NS " + " ".join(str(v) for v in row if v) + tail + "\n").encode())
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a 2DM file for :func:`meshviz.core.io.read_mesh`: E3T / E4Q elements, ND
    nodes (x, y, bed elevation), NS strings (with the names meshviz and py2dm write)."""
    import io

    with open(path, "rb") as fh:
        data = fh.read()
    if not data.lstrip().startswith(b"MESH2D"):
        raise ReadError(f"cannot read {path}: does not start with MESH2D (not a 2DM file)")
    lines = data.splitlines()
    cards = np.array([ln.split(None, 1)[0] if ln.strip() else b"" for ln in lines], dtype=object)
    nd = [lines[i] for i in np.flatnonzero(cards == b"ND")]
    e3t = [lines[i] for i in np.flatnonzero(cards == b"E3T")]
    nodes = (np.loadtxt(io.BytesIO(b"\n".join(nd)), usecols=(1, 2, 3, 4), ndmin=2) if nd
             else np.zeros((0, 4)))
    tri = (np.loadtxt(io.BytesIO(b"\n".join(e3t)), usecols=(2, 3, 4), dtype=np.int64, ndmin=2)
           if e3t else np.zeros((0, 3), np.int64))
    index = np.zeros(int(nodes[:, 0].max()) + 1 if len(nodes) else 1, np.int64)
    index[nodes[:, 0].astype(np.int64)] = np.arange(len(nodes))
    strings, current = [], []
    for i in np.flatnonzero(cards == b"NS"):
        words = lines[i].decode("utf-8", "replace").split("#", 1)[0].split()[1:]
        for k, w in enumerate(words):
            v = int(w)
            current.append(abs(v))
            if v < 0:
                name = words[k + 1] if k + 1 < len(words) else f"string {len(strings) + 1}"
                strings.append((name, current))
                current = []
                break
    n_edges, n_boundary = _edge_counts(index[tri], len(nodes))
    counts = {"open": 0, "coast": 0}
    segments: dict[str, int] = {}
    for name, ids in strings:
        kind = "open" if name.startswith("open") else "coast"
        counts[kind] += len(ids) - 1
        base = name.split(".")[0]
        segments[base] = segments.get(base, 0) + len(ids) - 1
    xy = nodes[:, 1:3]
    return {
        "n_vertices": int(len(nodes)),
        "n_elements": int(len(tri)),
        "n_edges": n_edges,
        "n_boundary_edges": n_boundary,
        "tag_counts": counts,
        "segment_counts": segments,
        "bbox": (float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()),
                 float(xy[:, 1].max())) if len(xy) else None,
        "lonlat_bbox": None,
        "crs": None,
        "node_data": ["bed elevation"],
        "face_data": [],
        "global_attrs": {},
        "depth_range": (float(-nodes[:, 3].max()), float(-nodes[:, 3].min())) if len(nodes)
        else None,
        "strings": [{"kind": "open" if n.startswith("open") else "land", "name": n,
                     "nodes": len(ids), "type": None} for n, ids in strings],
    }
