"""Ordered boundary node strings from a mesh's tagged boundary edges (fort.14, gr3, 2DM).

A :class:`~meshviz.core.mesh.Mesh` keeps its boundary as unordered edges with a coast/open tag
(the kind) and, optionally, a label per edge naming the segment it belongs to (an open side of
the bbox, a domain file's tag; :mod:`meshviz.core.geo.segments`). Model grids want ordered strings:
each boundary ring walked with the water on the left (counter-clockwise around the outer
boundary, clockwise around islands), split wherever the label changes. A string runs from one
change to the next and includes both end nodes, so consecutive strings share a node (an open
string and the land string after it, as ADCIRC asks; two open segments at a corner likewise).
A ring of one label is a closed string (its first node is not repeated here; writers that want
it repeated do so).

The order is stated, so that a modeller knows which string is which: the outer ring is walked
from its vertex nearest the north-west corner of the mesh's lon/lat box (the start of the
string through it); open strings are sorted by label, then in that walk order (with the open
sides of a bbox: west from north to south, south from west to east, east from south to north,
north from east to west); land strings come in the walk order, then the islands, largest first.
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
        The whole ring has this label (the last node connects back to the first).
    island : bool
        The ring is an island (a hole of the mesh), not the outer boundary.
    label : int
        The segment label of its edges (the tag when the mesh has no labels).
    """

    nodes: np.ndarray
    tag: int
    closed: bool
    island: bool
    label: int = 0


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
                 tags: np.ndarray, labels: np.ndarray | None = None,
                 lonlat: np.ndarray | None = None) -> NodeStrings:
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
    labels : (k,) int, optional
        Segment label per edge; strings split where it changes. Default: ``tags``.
    lonlat : (n, 2) float64, optional
        Vertex lon/lat, degrees, for the start of the walk (the vertex nearest the north-west
        corner); default ``points`` (x east, y north).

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
    edges = np.asarray(edges, np.int64)
    directed = _oriented(triangles, edges, n)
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
    labels = tags if labels is None else np.asarray(labels)
    corner = _north_west_key(points if lonlat is None else np.asarray(lonlat, float),
                             lonlat is not None)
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
        ring = np.roll(ring, -int(np.argmin(corner[ring])))  # the walk starts near the NW
        e = edge_of[ring]  # edge ring[i] -> ring[i + 1]
        (exteriors if _signed_area(points[ring]) > 0 else islands).append((ring, tags[e], labels[e]))
    islands.sort(key=lambda r: -len(r[0]))
    open_strings, land = [], []
    for ring, ring_tags, ring_labels in exteriors:
        for s in _split(ring, ring_tags, ring_labels, island=False):
            (open_strings if s.tag == OPEN else land).append(s)
    # stable: within one label, the walk order
    open_strings.sort(key=lambda s: s.label)
    for ring, ring_tags, ring_labels in islands:
        for s in _split(ring, ring_tags, ring_labels, island=True):
            (open_strings if s.tag == OPEN else land).append(s)
    return NodeStrings(open_strings, land)


def _north_west_key(xy: np.ndarray, geographic: bool) -> np.ndarray:
    """Squared distance of each vertex to the north-west corner of their bbox (lon scaled by
    cos(lat) when ``geographic``), for the start of the walk."""
    x, y = xy[:, 0], xy[:, 1]
    dx = x - x.min()
    if geographic:
        dx = dx * np.cos(np.radians(y))
    return dx * dx + (y.max() - y) ** 2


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


def _split(ring: np.ndarray, ring_tags: np.ndarray, ring_labels: np.ndarray,
           island: bool) -> list[NodeString]:
    """The ring cut where the label changes; strings include both end nodes. The first string
    is the one whose first edge starts at ``ring[0]`` (or the one running through it)."""
    change = np.flatnonzero(ring_labels != np.roll(ring_labels, 1))
    if len(change) == 0:
        return [NodeString(ring, int(ring_tags[0]), True, island, int(ring_labels[0]))]
    if change[0] != 0:  # ring[0] lies inside a run: begin with that run
        first = int(change[-1])
        ring, ring_tags, ring_labels = (np.roll(a, -first) for a in (ring, ring_tags, ring_labels))
        change = np.flatnonzero(ring_labels != np.roll(ring_labels, 1))
    bounds = [*change.tolist(), len(ring)]
    out = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        nodes = np.append(ring[a:b], ring[b % len(ring)])
        out.append(NodeString(nodes, int(ring_tags[a]), False, island, int(ring_labels[a])))
    return out


def string_names(strings: NodeStrings, p) -> tuple[list[str], list[str]]:
    """The name of each open and land string: its label's name (``p.label_name``), with
    ``.2``, ``.3`` ... after the first when a label has several strings (one word, as the
    model formats and the 2DM ``NS`` card want)."""
    seen: dict[int, int] = {}

    def name(s: NodeString) -> str:
        seen[s.label] = seen.get(s.label, 0) + 1
        base = p.label_name(s.label)
        return base if seen[s.label] == 1 else f"{base}.{seen[s.label]}"

    opens = [name(s) for s in strings.open]
    return opens, [name(s) for s in strings.land]


__all__ = ["NodeString", "NodeStrings", "node_strings", "string_names", "COAST", "OPEN"]
