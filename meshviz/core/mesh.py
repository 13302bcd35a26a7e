"""The triangulation values: :class:`MeshArrays` between the meshing stages, and :class:`Mesh`,
the validated mesh the mesher returns and the gauges, the writers and the GUI consume."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyproj

#: Boundary edge tags (also the Gmsh physical-group tags and the UGRID flag values).
#: INTERFACE marks a cut between tiles of a decomposed mesh (never in a finished mesh).
COAST = 1
OPEN = 2
INTERFACE = 3
TAG_NAMES = {COAST: "coast", OPEN: "open"}


@dataclass(frozen=True, eq=False)
class MeshArrays:
    """A triangulation between the meshing stages, before it is a validated :class:`Mesh`.

    Attributes
    ----------
    points : (n, 2) float64
        Vertex coordinates, projected metres.
    triangles : (m, 3) int
        Vertex indices of each triangle (orientation not yet normalised).
    edges : (k, 2) int
        Vertex indices of the boundary edges (coast, open sea, and the INTERFACE of a tile or a
        region being remeshed).
    tags : (k,) int8
        :data:`COAST`, :data:`OPEN` or :data:`INTERFACE` of each boundary edge (other tags may
        be used while a pass is split in parts).
    """

    points: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    tags: np.ndarray

    @property
    def n_vertices(self) -> int:
        return int(len(self.points))

    @property
    def n_elements(self) -> int:
        return int(len(self.triangles))

    @classmethod
    def of(cls, mesh: "Mesh") -> "MeshArrays":
        """The arrays of a finished :class:`Mesh` (shared, not copied)."""
        return cls(mesh.points, mesh.triangles, mesh.boundary_edges, mesh.boundary_tags)


@dataclass(frozen=True, eq=False)
class Mesh:
    """A conforming 2-D triangulation of the sea in projected coordinates.

    Attributes
    ----------
    points : (n, 2) float64
        Vertex coordinates in metres of ``crs`` (projected, e.g. UTM).
    triangles : (m, 3) int64
        Vertex indices of each triangle, counter-clockwise in ``crs`` coordinates.
    boundary_edges : (k, 2) int64
        Vertex indices of every boundary edge (coastline, island and open-sea edges).
    boundary_tags : (k,) int8
        :data:`COAST` (1) or :data:`OPEN` (2) for each boundary edge.
    crs : pyproj.CRS
        The projected CRS of ``points``.
    lonlat : (n, 2) float64
        Vertex longitude / latitude in degrees (WGS 84 geographic), for writers and display.
    boundary_labels : (k,) int32 or None
        The boundary segment each edge belongs to (an open side of the bbox, a domain file's
        tag; :mod:`meshviz.core.geo.segments`), or None: the tags are the labels.
    label_names : dict of int to str, or None
        The name of each label ("open-west", "coast", ...); None: :data:`TAG_NAMES`.
    """

    points: np.ndarray
    triangles: np.ndarray
    boundary_edges: np.ndarray
    boundary_tags: np.ndarray
    crs: pyproj.CRS
    lonlat: np.ndarray = field(repr=False)
    boundary_labels: np.ndarray | None = field(default=None, repr=False)
    label_names: dict | None = field(default=None, repr=False)

    @property
    def n_vertices(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_elements(self) -> int:
        return int(self.triangles.shape[0])

    def edges(self) -> np.ndarray:
        """All unique edges, (e, 2) int64 with ``edges[:, 0] < edges[:, 1]``, sorted."""
        return self.edges_and_index()[0]

    def edges_and_index(self) -> tuple[np.ndarray, np.ndarray]:
        """(unique edges (e, 2), as :meth:`edges`; (m, 3) index into them of each triangle's
        edges (v0 v1), (v1 v2), (v2 v0)): :func:`edge_index` of this mesh."""
        return edge_index(self.triangles, self.n_vertices)

    def validate(self, patch: bool = False) -> None:
        """Check validity (costly, O(m log m)); raise MeshingError naming the first problem.

        Every triangle counter-clockwise with positive area; conforming (an edge belongs to one
        or two triangles, never more); the edges of a single triangle are exactly the tagged
        boundary edges; every tag is COAST or OPEN (or INTERFACE, the rim of a ``patch`` of a
        mesh: :mod:`meshviz.core.meshing.patch`); every vertex is used.
        """
        from .errors import MeshingError

        a = self.areas()
        if not (a > 0).all():
            raise MeshingError(f"{int((a <= 0).sum())} inverted or zero-area triangle(s)")
        n = self.n_vertices
        t = self.triangles
        e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
        key, count = np.unique(e.min(1) * n + e.max(1), return_counts=True)
        if count.max() > 2:
            raise MeshingError(f"non-conforming mesh: an edge is shared by {count.max()} triangles")
        b = self.boundary_edges
        bkey = np.unique(b.min(1) * n + b.max(1))
        if len(bkey) != len(b) or not np.array_equal(bkey, key[count == 1]):
            raise MeshingError("the tagged boundary edges differ from the mesh's boundary")
        allowed = [*TAG_NAMES, INTERFACE] if patch else list(TAG_NAMES)
        if not np.isin(self.boundary_tags, allowed).all():
            raise MeshingError("a boundary edge has no coast/open tag")
        if np.bincount(t.ravel(), minlength=n).min() == 0:
            raise MeshingError("a vertex belongs to no triangle")

    def areas(self) -> np.ndarray:
        """Signed triangle areas in m² of ``crs`` (positive when counter-clockwise), shape (m,)."""
        p = self.points[self.triangles]
        return signed_areas(p[:, 0], p[:, 1], p[:, 2])


def signed_areas(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Signed areas of triangles (a, b, c), (m, 2) each, positive when counter-clockwise, (m,)."""
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def edge_index(triangles: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique edges (e, 2) of triangles (m, 3) over ``n`` vertices, each ``[i, j]`` with i < j,
    sorted by i·n + j, and the (m, 3) index into them of each triangle's edges (v0 v1),
    (v1 v2), (v2 v0); from one sort of the 3m half-edges (unstable: equal keys get one id in
    any order, so the arrays are those of a stable sort)."""
    t = triangles
    m = len(t)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    # 1-D keys, sorted, then deduplicated: np.unique hashes integer arrays, much slower than
    # this sort (docs/performance.md, "Constants and the measurements behind them").
    key = e.min(axis=1) * n + e.max(axis=1)
    order = np.argsort(key, kind="quicksort")
    ks = key[order]
    first = np.concatenate([[True], ks[1:] != ks[:-1]])
    index = np.empty(3 * m, np.int64)
    index[order] = np.cumsum(first) - 1
    uniq = ks[first]
    return np.column_stack([uniq // n, uniq % n]), index.reshape(3, m).T
