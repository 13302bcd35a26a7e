"""SCHISM horizontal grids: ``hgrid.gr3`` (metres of the mesh CRS) and ``hgrid.ll`` (lon/lat).

Layout (SCHISM manual, "hgrid.gr3")::

    title line
    NE NP                                   triangles, nodes
    i x y depth                             NP lines: 1-based node, coordinates, depth in m,
                                            positive down
    i 3 n1 n2 n3                            NE lines: counter-clockwise triangles
    N = Number of open boundaries
    N = Total number of open boundary nodes
    n = Number of nodes for open boundary k     then n node numbers, one a line
    N = Number of land boundaries
    N = Total number of land boundary nodes
    n f = Number of nodes for land boundary k   f = 0 land, 1 island; then n node numbers

``hgrid.ll`` is the same file with longitude / latitude (degrees) as coordinates. Boundary
strings are those of :func:`~meshviz.core.io.nodestrings.node_strings`, water on the left,
outer boundary first; closed strings are not repeated (SCHISM closes islands itself).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.nodestrings import node_strings
from meshviz.core.io.payload import Payload
from meshviz.core.io.textfmt import write_rows

#: SCHISM's land-boundary flags.
LAND, ISLAND = 0, 1


def write(p: Payload, lonlat: bool = False) -> Path:
    """Write a Mesh payload as ``hgrid.gr3`` (or, with ``lonlat``, ``hgrid.ll``);
    ``node_data["depth"]`` (m, positive down) is required."""
    depth = p.require_node_data("depth", "hgrid.ll" if lonlat else "hgrid.gr3")
    xy = p.lonlat if lonlat else p.points
    tri = p.triangles
    strings = node_strings(p.points, tri, p.edges, p.tags)
    crs = "lon/lat degrees (WGS 84)" if lonlat else f"{p.crs.name}, metres"
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            f.write(f"meshviz grid, {crs}, depth m positive down\n{len(tri)} {p.n}\n".encode())
            write_rows(f, [np.arange(1, p.n + 1), xy[:, 0], xy[:, 1], depth])
            write_rows(f, [np.arange(1, len(tri) + 1), np.full(len(tri), 3), *(tri + 1).T])
            opens = strings.open
            f.write(f"{len(opens)} = Number of open boundaries\n"
                    f"{sum(len(s.nodes) for s in opens)} = Total number of open boundary "
                    "nodes\n".encode())
            for k, s in enumerate(opens, 1):
                f.write(f"{len(s.nodes)} = Number of nodes for open boundary {k}\n".encode())
                write_rows(f, [s.nodes + 1])
            lands = strings.land
            f.write(f"{len(lands)} = Number of land boundaries\n"
                    f"{sum(len(s.nodes) for s in lands)} = Total number of land boundary "
                    "nodes\n".encode())
            for k, s in enumerate(lands, 1):
                flag = ISLAND if s.island else LAND
                f.write(f"{len(s.nodes)} {flag} = Number of nodes for land boundary {k}\n"
                        .encode())
                write_rows(f, [s.nodes + 1])
    return p.path
