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
strings are those of :func:`~meshviz.core.geo.nodestrings.node_strings` (as in fort.14: one
open boundary per open segment, in the stated order), water on the left, outer boundary first;
closed land strings are not repeated (SCHISM closes islands itself); an open string that is a
whole ring repeats its first node. Each count line ends with the string's name after ``=``.
Depths are raised to the payload's ``min_depth`` where shallower.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.geo.nodestrings import node_strings, string_names
from meshviz.core.io.grd import summarize as _summarize
from meshviz.core.io.grd import write_grd
from meshviz.core.io.payload import Payload

#: SCHISM's land-boundary flags.
LAND, ISLAND = 0, 1


def write(p: Payload, lonlat: bool = False) -> Path:
    """Write a Mesh payload as ``hgrid.gr3`` (or, with ``lonlat``, ``hgrid.ll``);
    ``node_data["depth"]`` (m, positive down) is required."""
    depth = p.model_depth("hgrid.ll" if lonlat else "hgrid.gr3")
    strings = node_strings(p.points, p.triangles, p.edges, p.tags, p.labels, p.lonlat)
    crs = "lon/lat degrees (WGS 84)" if lonlat else f"{p.crs.name}, metres"
    write_grd(p.path, f"meshviz grid, {crs}, depth m positive down",
              p.lonlat if lonlat else p.points, depth, p.triangles,
              # an open ring is closed by its first node again: SCHISM closes only islands
              [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes, None)
               for s in strings.open],
              [(s.nodes, ISLAND if s.island else LAND) for s in strings.land],
              string_names(strings, p))
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a hgrid.gr3 (metres of the CRS its title names) or hgrid.ll (lon/lat)."""
    lonlat = path.suffix.lower() == ".ll"
    return _summarize(path, lonlat, "hgrid.ll" if lonlat else "hgrid.gr3")
