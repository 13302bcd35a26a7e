"""ADCIRC grid and boundary information files (``fort.14``).

Layout (ADCIRC's fort.14 description; ``NE NP`` then nodes, elements, boundaries)::

    AGRID                                  a title line
    NE NP                                  triangles, nodes
    JN X Y DP                              NP lines: 1-based node number, longitude, latitude
                                           (degrees; ICS = 2), depth in m, positive down
    JE 3 NM1 NM2 NM3                       NE lines: counter-clockwise triangles
    NOPE                                   number of open (elevation-specified) boundaries
    NETA                                   their total number of nodes
    NVDLL 0                                per open boundary: node count, IBTYPEE 0
    NBDV                                   its node numbers, one a line
    NBOU                                   number of land (flux) boundaries
    NVEL                                   their total number of nodes
    NVELL IBTYPE                           per land boundary: node count, IBTYPE
    NBVV                                   its node numbers, one a line

Boundaries come from :func:`~meshviz.core.io.nodestrings.node_strings`: every string runs with
the water on its left. The outer boundary's strings come first, in order around it, each land
string sharing its end nodes with the open strings beside it; then the islands. Land strings
of the outer boundary are mainland, IBTYPE 20; islands are IBTYPE 21 (both: zero normal flow,
natural boundary condition, free tangential slip: the types ADCIRC recommends over 0 and 1).
Islands, and an outer boundary with no open part, are closed by repeating the first node.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.nodestrings import node_strings
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows

#: IBTYPE of mainland and island land boundaries (zero normal flow, natural, with slip).
IBTYPE_MAINLAND = 20
IBTYPE_ISLAND = 21
#: IBTYPEE of the open boundaries (elevation specified).
IBTYPEE_OPEN = 0


def write(p: Payload) -> Path:
    """Write a Mesh payload as an ADCIRC fort.14; ``node_data["depth"]`` (m, positive down)
    is required."""
    depth = p.require_node_data("depth", "fort.14")
    tri = p.triangles
    strings = node_strings(p.points, tri, p.edges, p.tags)
    title = f"meshviz {p.global_attrs.get('source', '')}".strip()[:80]
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            f.write(f"{title}\n{len(tri)} {p.n}\n".encode())
            write_rows(f, [np.arange(1, p.n + 1), p.lonlat[:, 0], p.lonlat[:, 1], depth])
            write_rows(f, [np.arange(1, len(tri) + 1), np.full(len(tri), 3), *(tri + 1).T])
            opens = strings.open
            f.write(f"{len(opens)} = Number of open boundaries\n"
                    f"{sum(len(s.nodes) for s in opens)} = Total number of open boundary "
                    "nodes\n".encode())
            for k, s in enumerate(opens, 1):
                f.write(f"{len(s.nodes)} {IBTYPEE_OPEN} = Number of nodes for open boundary "
                        f"{k}\n".encode())
                write_rows(f, [s.nodes + 1])
            lands = [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes,
                      IBTYPE_ISLAND if s.island else IBTYPE_MAINLAND) for s in strings.land]
            f.write(f"{len(lands)} = Number of land boundaries\n"
                    f"{sum(len(nodes) for nodes, _ in lands)} = Total number of land boundary "
                    "nodes\n".encode())
            for k, (nodes, ibtype) in enumerate(lands, 1):
                f.write(f"{len(nodes)} {ibtype} = Number of nodes for land boundary {k}\n"
                        .encode())
                write_rows(f, [nodes + 1])
    return p.path
