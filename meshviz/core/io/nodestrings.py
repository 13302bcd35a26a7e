"""Ordered boundary node strings from a mesh's tagged boundary edges (fort.14, gr3, 2DM).

A :class:`~meshviz.core.mesh.Mesh` keeps its boundary as unordered edges with a coast/open tag.
Model grids want ordered strings: each boundary ring walked with the water on the left
(counter-clockwise around the outer boundary, clockwise around islands), split wherever the
tag changes. A string runs from one tag change to the next and includes both end nodes, so
an open string and the land string after it share a node, as ADCIRC asks. A ring of one tag
is a closed string (its first node is not repeated here; writers that want it repeated do so).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from meshviz.core.errors import WriteError
from meshviz.core.mesh import COAST, OPEN


@dataclass(frozen=True, eq=False)
class NodeString:
    """One boundary string.

    Attributes
    ----------
    nodes : (p,) int64
        0-based vertex indices in order, water on the left.
    tag : int
        :data:`~meshviz.core.mesh.COAST` or :data:`~meshviz.core.mesh.OPEN`.
    closed : bool
        The whole ring has this tag (the last node connects back to the first).
    island : bool
        The ring is an island (a hole of the mesh), not the outer boundary.
    """

    nodes: np.ndarray
    tag: int
    closed: bool
    island: bool


@dataclass(frozen=True, eq=False)
class NodeStrings:
    """The boundary of a mesh as strings.

    Attributes
    ----------
    open : list of NodeString
        Open-sea strings, in order around the outer boundary.
    land : list of NodeString
        Coast strings of the outer boundary in order around it (each between two open
        strings, or one closed string for a basin with no open boundary), then the islands,
        largest first, each closed.
    """

    open: list[NodeString]
    land: list[NodeString]


def node_strings(points: np.ndarray, triangles: np.ndarray, edges: np.ndarray,
                 tags: np.ndarray) -> NodeStrings:
    """Chain the tagged boundary edges of a triangulation into ordered strings.

    Parameters
    ----------
    points : (n, 2) float64
        Vertex coordinates (any planar CRS).
    triangles : (m, 3) int
        Counter-clockwise triangles.
    edges : (k, 2) int
        Every boundary edge, unordered, each once.
    tags : (k,) int
        COAST or OPEN per edge.

    Returns
    -------
    NodeStrings

    Raises
    ------
    WriteError
        If an edge belongs to no triangle or a vertex starts two boundary edges (two rings
        touching at a vertex), so the boundary cannot be walked unambiguously.
    """
    n = len(points)
    directed = _oriented(triangles, np.asarray(edges, np.int64), n)
    nxt = np.full(n, -1, np.int64)
    edge_of = np.full(n, -1, np.int64)
    starts = directed[:, 0]
    if len(np.unique(starts)) != len(starts):
        v = int(starts[np.flatnonzero(np.bincount(starts, minlength=n) > 1)[0]])
        raise WriteError(f"boundary rings touch at vertex {v}: the boundary cannot be split "
                         "into node strings")
    nxt[starts] = directed[:, 1]
    edge_of[starts] = np.arange(len(directed))
    tags = np.asarray(tags)
    seen = np.zeros(n, bool)
    exteriors, islands = [], []
    for s in starts[np.argsort(starts, kind="stable")]:
        if seen[s]:
            continue
        ring = []
        v = int(s)
        while not seen[v]:
            seen[v] = True
            ring.append(v)
            v = int(nxt[v])
            if v < 0:
                raise WriteError("the boundary edges do not form closed rings")
        ring = np.asarray(ring, np.int64)
        ring_tags = tags[edge_of[ring]]  # tag of edge ring[i] -> ring[i + 1]
        (exteriors if _signed_area(points[ring]) > 0 else islands).append((ring, ring_tags))
    islands.sort(key=lambda r: -len(r[0]))
    open_strings, land = [], []
    for ring, ring_tags in exteriors:
        for s in _split(ring, ring_tags, island=False):
            (open_strings if s.tag == OPEN else land).append(s)
    for ring, ring_tags in islands:
        for s in _split(ring, ring_tags, island=True):
            (open_strings if s.tag == OPEN else land).append(s)
    return NodeStrings(open_strings, land)


def _oriented(triangles: np.ndarray, edges: np.ndarray, n: int) -> np.ndarray:
    """``edges`` directed as in their counter-clockwise triangle (water on the left)."""
    t = np.asarray(triangles, np.int64)
    on_boundary = np.zeros(n, bool)
    on_boundary[edges.ravel()] = True
    t = t[on_boundary[t].sum(axis=1) >= 2]  # only triangles that can hold a boundary edge
    directed = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    dkey = np.sort(directed[:, 0] * n + directed[:, 1])
    fwd = edges[:, 0] * n + edges[:, 1]
    pos = np.minimum(np.searchsorted(dkey, fwd), len(dkey) - 1)
    forward = dkey[pos] == fwd
    bwd = edges[:, 1] * n + edges[:, 0]
    pos = np.minimum(np.searchsorted(dkey, bwd), len(dkey) - 1)
    backward = dkey[pos] == bwd
    if not (forward | backward).all():
        raise WriteError("a boundary edge belongs to no triangle")
    return np.where(forward[:, None], edges, edges[:, ::-1])


def _signed_area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _split(ring: np.ndarray, ring_tags: np.ndarray, island: bool) -> list[NodeString]:
    """The ring cut where the tag changes; strings include both end nodes."""
    change = np.flatnonzero(ring_tags != np.roll(ring_tags, 1))
    if len(change) == 0:
        return [NodeString(ring, int(ring_tags[0]), True, island)]
    # Start at the first open run, so the outer boundary lists open, land, open, land...
    first = next((c for c in change if ring_tags[c] == OPEN), change[0])
    ring, ring_tags = np.roll(ring, -first), np.roll(ring_tags, -first)
    change = np.flatnonzero(ring_tags != np.roll(ring_tags, 1))
    bounds = [*change.tolist(), len(ring)]
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        nodes = np.append(ring[a:b], ring[b % len(ring)])
        out.append(NodeString(nodes, int(ring_tags[a]), False, island))
    return out


__all__ = ["NodeString", "NodeStrings", "node_strings", "COAST", "OPEN"]
