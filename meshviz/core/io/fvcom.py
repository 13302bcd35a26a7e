"""FVCOM grid input files: ``mesh_grd.dat``, ``mesh_dep.dat``, ``mesh_obc.dat``.

Layout (FVCOM's ASCII inputs, as the fvcom-toolbox writes them)::

    mesh_grd.dat    Node Number = n
                    Cell Number = m
                    j n1 n2 n3 j        m lines: 1-based cell, its nodes counter-clockwise
                    i x y h             n lines: 1-based node, metres of the mesh CRS, depth
    mesh_dep.dat    Node Number = n
                    x y h               n lines: depth, m, positive down
    mesh_obc.dat    OBC Node Number = q
                    k i 1               q lines: rank, node, type 1 (elevation specified)

FVCOM reverses each cell to clockwise when it reads the grid file, so the file lists them
counter-clockwise, as SMS writes them. The coordinates are the Cartesian metres of the mesh
CRS (an FVCOM built without SPHERICAL); the files hold no CRS. The open nodes are those of
the open strings of :func:`~meshviz.core.geo.nodestrings.node_strings`, in their stated order,
each node once (a corner shared by two open strings comes with the first). Depths are raised
to the payload's ``min_depth`` first.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.errors import ReadError
from meshviz.core.geo.nodestrings import node_strings
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows

#: FVCOM's open-boundary type 1: the surface elevation is specified.
ELEVATION = 1


def open_nodes(p: Payload) -> np.ndarray:
    """(q,) 0-based open-boundary nodes in the stated order, each once."""
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    if not strings.open:
        return np.zeros(0, np.int64)
    every = np.concatenate([s.nodes for s in strings.open])
    _, first = np.unique(every, return_index=True)
    return every[np.sort(first)]


def write(p: Payload, part: str = "grd") -> Path:
    """Write one of the FVCOM files of a Mesh payload: ``part`` "grd", "dep" or "obc";
    ``node_data["depth"]`` (m, positive down) is required by grd and dep."""
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            if part == "obc":
                nodes = open_nodes(p)
                f.write(f"OBC Node Number = {len(nodes)}\n".encode())
                write_rows(f, [np.arange(1, len(nodes) + 1), nodes + 1,
                               np.full(len(nodes), ELEVATION)])
                return p.path
            depth = p.model_depth(f"FVCOM's {part}.dat")
            f.write(f"Node Number = {p.n}\n".encode())
            x, y = p.points[:, 0], p.points[:, 1]
            if part == "dep":
                write_rows(f, [x, y, depth])
                return p.path
            cells = np.arange(1, p.m + 1)
            f.write(f"Cell Number = {p.m}\n".encode())
            write_rows(f, [cells, *(p.triangles + 1).T, cells])
            write_rows(f, [np.arange(1, p.n + 1), x, y, depth])
    return p.path


def summarize(path: Path) -> dict:
    """Summary of an FVCOM grd, dep or obc file for :func:`meshviz.core.io.read_mesh` (the
    kind by the name's ending); the files that hold no cells have None counts."""
    import io

    from meshviz.core.io.grd import _edge_counts

    with open(path, "rb") as fh:
        lines = fh.read().splitlines()
    heads = {}
    for line in lines[:2]:
        key, eq, value = line.decode("utf-8", "replace").partition("=")
        if eq:
            heads[key.strip().lower()] = int(value)
    out = {"n_vertices": None, "n_elements": None, "n_edges": None, "n_boundary_edges": None,
           "tag_counts": {}, "segment_counts": {}, "bbox": None, "lonlat_bbox": None,
           "crs": None, "node_data": [], "face_data": [], "global_attrs": {}}
    if "obc node number" in heads:
        q = heads["obc node number"]
        rows = (np.loadtxt(io.BytesIO(b"\n".join(lines[1:1 + q])), dtype=np.int64, ndmin=2)
                if q else np.zeros((0, 3), np.int64))
        types = np.unique(rows[:, 2])
        return {**out, "strings": [{"kind": "open", "name": f"type {t}", "type": int(t),
                                    "nodes": int(np.count_nonzero(rows[:, 2] == t))}
                                   for t in types], "n_boundary_nodes": q}
    if "node number" not in heads:
        raise ReadError(f"cannot read {path}: no 'Node Number =' line (not an FVCOM file?)")
    n, m = heads["node number"], heads.get("cell number")
    first = 2 if m is not None else 1
    cells = None
    if m is not None:
        cells = np.loadtxt(io.BytesIO(b"\n".join(lines[first:first + m])), dtype=np.int64,
                           ndmin=2)[:, 1:4] - 1
        first += m
    nodes = np.loadtxt(io.BytesIO(b"\n".join(lines[first:first + n])), ndmin=2)[:, -3:]
    if len(nodes) != n:
        raise ReadError(f"cannot read {path}: it announces {n} nodes and has {len(nodes)}")
    out.update({"n_vertices": n, "node_data": ["depth"],
                "bbox": (float(nodes[:, 0].min()), float(nodes[:, 0].max()),
                         float(nodes[:, 1].min()), float(nodes[:, 1].max())),
                "depth_range": (float(nodes[:, 2].min()), float(nodes[:, 2].max()))})
    if cells is not None:
        out["n_elements"] = m
        out["n_edges"], out["n_boundary_edges"] = _edge_counts(cells, n)
    return out
