"""TELEMAC boundary-conditions files (``mesh.cli``), beside the SELAFIN geometry (``mesh.slf``).

One line per boundary node, in the order of the geometry's IPOBO numbering::

    LIHBOR LIUBOR LIVBOR HBOR UBOR VBOR AUBOR LITBOR TBOR ATBOR BTBOR N K

``N`` is the node (1-based), ``K`` its rank on the boundary. The boundary is walked ring by ring
with the water on the left (the outer boundary counter-clockwise, then the islands clockwise,
largest first), each ring from the start of its first node string
(:func:`~meshviz.core.geo.nodestrings.node_strings`). The codes written:

- land (coast, islands): ``2 2 2`` and ``LITBOR = 2``, a solid wall;
- open: ``5 4 4`` and ``LITBOR = 4``, prescribed elevation, free velocity, free tracer (the
  tide forced on the open sea), on every node of an open string, its ends included (TELEMAC
  treats a boundary segment as liquid only when both its nodes are).

HBOR ... BTBOR are 0. TELEMAC numbers the liquid boundaries by the runs of liquid nodes along
the boundary, so two open segments that meet at a corner form one liquid boundary.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.geo.nodestrings import node_strings
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows
from meshviz.core.mesh import OPEN

#: LIHBOR LIUBOR LIVBOR and LITBOR of land and of open nodes.
LAND_CODES = (2, 2, 2, 2)
OPEN_CODES = (5, 4, 4, 4)


def boundary_nodes(p: Payload) -> tuple[np.ndarray, np.ndarray]:
    """The boundary nodes in TELEMAC's order, (q,) 0-based, and whether each is open, (q,) bool.

    The strings are chained back into their rings (each string ends where the next begins);
    the outer rings come first, then the islands, as :func:`node_strings` lists them.
    """
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    every = [*strings.open, *strings.land]
    by_start = {int(s.nodes[0]): s for s in every if not s.closed}
    parts, used = [], set()
    for s in sorted(every, key=lambda s: s.island):  # stable: the outer rings first
        while id(s) not in used:  # chain the strings of this ring
            used.add(id(s))
            part = s.nodes if s.closed else s.nodes[:-1]  # the last node starts the next one
            parts.append((part, np.full(len(part), s.tag == OPEN)))
            if s.closed:
                break
            s = by_start[int(s.nodes[-1])]
    nodes = np.concatenate([a for a, _ in parts])
    is_open = np.concatenate([b for _, b in parts])
    for s in strings.open:  # an open string's last node (where land begins) is open too
        is_open[nodes == s.nodes[-1]] = True
    return nodes, is_open


def write(p: Payload) -> Path:
    """Write the boundary conditions of a Mesh payload as a TELEMAC .cli."""
    nodes, is_open = boundary_nodes(p)
    q = len(nodes)
    codes = np.where(is_open[:, None], OPEN_CODES, LAND_CODES).astype(np.int64)
    zero = np.zeros(q, np.int8)
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            write_rows(f, [codes[:, 0], codes[:, 1], codes[:, 2], zero, zero, zero, zero,
                           codes[:, 3], zero, zero, zero, nodes + 1, np.arange(1, q + 1)])
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a .cli for :func:`meshviz.core.io.read_mesh`: the boundary nodes by their
    codes, and the runs of consecutive open lines. A .cli holds no mesh: the
    counts of nodes and elements are None."""
    table = np.loadtxt(path, usecols=(0, 1, 2, 7, 11, 12), dtype=np.int64, ndmin=2)
    liquid = table[:, 0] != LAND_CODES[0]
    # runs of liquid lines (a .cli has no ring ends: a run across a ring's start counts twice)
    starts = np.flatnonzero(liquid & ~np.concatenate([[False], liquid[:-1]]))
    kinds = {tuple(r): int(c) for r, c in zip(*np.unique(table[:, :4], axis=0, return_counts=True))}
    return {
        "n_vertices": None, "n_elements": None, "n_edges": None,
        "n_boundary_edges": None, "tag_counts": {}, "segment_counts": {},
        "bbox": None, "lonlat_bbox": None, "crs": None, "node_data": [], "face_data": [],
        "global_attrs": {}, "n_boundary_nodes": int(len(table)),
        "strings": [{"kind": "open" if k[0] != LAND_CODES[0] else "land",
                     "name": "codes " + " ".join(map(str, k)), "nodes": c, "type": None}
                    for k, c in kinds.items()],
        "open_runs": len(starts),
    }
