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

Boundaries come from :func:`~meshviz.core.geo.nodestrings.node_strings`: every string runs with
the water on its left, split where the segment label changes, so each open segment (a side of
the bbox, a domain file's tag) is an open boundary of its own, in the stated order: by label
(west, south, east, north for the sides), then along the outer boundary from its north-west
vertex. Consecutive strings share their end node. The land strings of the outer boundary come
in the order of that walk, then the islands. Land strings of the outer boundary are mainland,
IBTYPE 20; islands are IBTYPE 21 (both: zero normal flow, natural boundary condition, free
tangential slip: the types ADCIRC recommends over 0 and 1). Islands, an outer boundary with no
open part, and an outer boundary that is all open, are closed by repeating the first node.
Each count line ends with the string's name after ``=`` (ADCIRC reads the numbers
list-directed and skips the rest).

Depths are ``node_data["depth"]`` raised to the payload's ``min_depth`` where shallower.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.geo.nodestrings import node_strings, string_names
from meshviz.core.io.grd import summarize as _summarize
from meshviz.core.io.grd import write_grd
from meshviz.core.io.payload import Payload

#: IBTYPE of mainland and island land boundaries (zero normal flow, natural, with slip).
IBTYPE_MAINLAND = 20
IBTYPE_ISLAND = 21
#: IBTYPEE of the open boundaries (elevation specified).
IBTYPEE_OPEN = 0


def write(p: Payload) -> Path:
    """Write a Mesh payload as an ADCIRC fort.14; ``node_data["depth"]`` (m, positive down)
    is required."""
    depth = p.model_depth("fort.14")
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    names = string_names(strings, p)
    lands = [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes,
              IBTYPE_ISLAND if s.island else IBTYPE_MAINLAND) for s in strings.land]
    title = str(p.global_attrs.get("source") or "meshviz")[:80]  # e.g. "meshviz 0.1.0"
    # an open ring (a domain all open sea, a polar cap's edge) is closed like a land ring
    opens = [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes, IBTYPEE_OPEN)
             for s in strings.open]
    write_grd(p.path, title, p.lonlat, depth, p.triangles, opens, lands, names)
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a fort.14 for :func:`meshviz.core.io.read_mesh` (ICS = 2: lon/lat)."""
    return _summarize(path, True, "fort.14")
