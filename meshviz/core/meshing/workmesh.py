"""A triangulation changed in place by local operations, its integrated edge lengths kept in step.

The working state of :mod:`meshviz.core.meshing.optimise` and :mod:`meshviz.core.meshing.refine`:
vertices, triangles, the unique edges and their metric lengths (eq. 9, integrated as the gauges
integrate them: :func:`~meshviz.core.metric.paper.segment_lengths`). Lengths are measured once
and re-measured only for the edges an operation changes.

Each operation looks only where something changed since it last looked: every triangle carries
one *stale* flag per operation, set when the triangle is made, reshaped or re-connected, and
cleared when that operation has examined it. An operation's decision on a candidate depends only
on the triangles around it, so skipping the candidates none of whose triangles changed gives
the same result as examining them again, at a fraction of the metric samples.

Vertex ids are stable: a removed vertex stays in :attr:`WorkMesh.p` unused (:meth:`used`) until
the caller compacts the mesh; a new vertex is appended.
"""

from __future__ import annotations

import numpy as np

from ..gauges.quality import shape_gauge
from ..metric.paper import Metric, segment_lengths

#: The operations that keep a stale flag per triangle.
OPERATIONS = ("flip", "move", "split", "collapse", "length", "cfl")


def keys_of(u: np.ndarray, v: np.ndarray, n: int) -> np.ndarray:
    """1-D key min·n + max of the undirected edges u–v, (k,) each."""
    return np.minimum(u, v) * n + np.maximum(u, v)


def order_of(values: np.ndarray) -> np.ndarray:
    """The stable argsort of integer ``values`` (k,), by an unstable sort of unique keys
    (value, position): the same order, several times faster than numpy's stable sort."""
    k = len(values)
    return np.argsort(values.astype(np.int64) * max(k, 1) + np.arange(k), kind="quicksort")


def edge_table(triangles: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`~meshviz.core.mesh.edge_index` of ``triangles`` (m, 3) over ``n`` vertices: unique
    edges (e, 2), i < j, sorted by i·n + j, and the (m, 3) index of each triangle's edges
    (v0 v1), (v1 v2), (v2 v0). Equal keys need no stable order here, so an unstable sort
    gives the same arrays."""
    t = triangles
    m = len(t)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = e.min(axis=1) * n + e.max(axis=1)
    order = np.argsort(key, kind="quicksort")
    ks = key[order]
    first = np.concatenate([[True], ks[1:] != ks[:-1]])[:len(ks)]
    index = np.empty(3 * m, np.int64)
    index[order] = np.cumsum(first) - 1
    uniq = ks[first]
    return np.column_stack([uniq // n, uniq % n]), index.reshape(3, m).T


def partner(v: np.ndarray, u: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    """For star rows (v, u, w) of interior vertices, the row of the same vertex whose u is this
    row's w, (r,): edge v–w of one row is edge v–u of its partner (measured once)."""
    ku = v * n + u  # unique within a vertex's star
    order = np.argsort(ku, kind="quicksort")
    return order[np.searchsorted(ku[order], v * n + w)]


def disjoint(order: np.ndarray, owners: list[np.ndarray], m: int) -> np.ndarray:
    """Greedy: of the candidates in ``order`` (best first), those whose triangles (``owners``:
    one (k,) array per triangle slot, -1 for none) no earlier pick has taken; in ``order``.

    Computed in rounds rather than one candidate at a time: a candidate whose rank is the best
    among the undecided candidates on each of its triangles is taken, the undecided ones
    sharing a triangle with it are dropped, and so on; every candidate the one-at-a-time greedy
    takes is taken here and no other."""
    k = len(order)
    if not k:
        return np.asarray(order, np.int64)
    rank = np.empty(k, np.int64)
    rank[order] = np.arange(k)
    cols = np.column_stack(owners)
    cand, slot = np.nonzero(cols >= 0)
    tri = cols[cand, slot]
    undecided = np.ones(k, bool)
    taken = np.zeros(k, bool)
    while True:
        live = undecided[cand]
        if not live.any():
            break
        c, t = cand[live], tri[live]
        best = np.full(m, k)
        np.minimum.at(best, t, rank[c])
        top = np.ones(k, bool)
        np.logical_and.at(top, c, best[t] == rank[c])
        new = undecided & top
        taken |= new
        gone = np.zeros(m, bool)
        gone[t[new[c]]] = True
        hit = np.zeros(k, bool)
        hit[c[gone[t]]] = True
        undecided &= ~hit
    return order[np.sort(rank[taken])]


class WorkMesh:
    """Triangles, edges and their integrated lengths, kept in step.

    Attributes
    ----------
    p : (n, 2) float64
        Vertices, projected metres (rows of removed vertices stay).
    t : (m, 3) int64
        Counter-clockwise triangles.
    edges : (e, 2) int64, ee : (m, 3) int64, keys : (e,) int64
        :func:`~meshviz.core.mesh.edge_index` of ``t`` and the edges' sorted 1-D keys.
    L : (e,) float64
        Metric length of each edge, eq. (9).
    boundary : (n,) bool
        Vertices on an edge of one triangle (the mesh's boundary, or a region's rim): they stay.
    """

    def __init__(self, points: np.ndarray, triangles: np.ndarray, metric: Metric):
        self.p, self.t, self.metric = points.copy(), np.asarray(triangles, np.int64).copy(), metric
        self.n = len(points)
        self._index()
        self.L = segment_lengths(self.p[self.edges[:, 0]], self.p[self.edges[:, 1]], metric)
        self.boundary = np.zeros(self.n, bool)
        self.boundary[self.edges[self._count == 1].ravel()] = True
        self.stale = {op: np.ones(len(self.t), bool) for op in OPERATIONS}
        self._beta = None
        self._tensor = np.full((self.n, 3), np.nan)  # the metric at the vertices, as asked for

    # --- lookups ------------------------------------------------------------------------------

    def _index(self) -> None:
        self.edges, self.ee = edge_table(self.t, self.n)
        self.keys = self.edges[:, 0] * self.n + self.edges[:, 1]
        self._count = np.bincount(self.ee.ravel(), minlength=len(self.edges))
        self._pairs = self._incidence = None

    def find(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Index of edge u–v in :attr:`edges`, or -1 where there is none, (k,)."""
        k = keys_of(u, v, self.n)
        pos = np.clip(np.searchsorted(self.keys, k), 0, len(self.keys) - 1)
        return np.where(self.keys[pos] == k, pos, -1)

    def length(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Metric length of existing edges u–v, (k,)."""
        return self.L[np.searchsorted(self.keys, keys_of(u, v, self.n))]

    def beta(self) -> np.ndarray:
        """β (eq. 8) of every triangle from the integrated lengths, (m,)."""
        if self._beta is None:
            self._beta = shape_gauge(self.L[self.ee])
        return self._beta

    def worst(self) -> np.ndarray:
        """The smallest β of each vertex's triangles, (n,) (inf for unused vertices)."""
        out = np.full(self.n, np.inf)
        np.minimum.at(out, self.t.ravel(), np.repeat(self.beta(), 3))
        return out

    def interior_count(self) -> np.ndarray:
        """(e,) triangles per edge (1 on the boundary or the rim, 2 inside)."""
        return self._count

    def pairs(self):
        """The interior edges and their two triangles: (edge (i,), t1, k1, t2, k2), t1's edge
        k1 (from vertex k1 to k1 + 1) and t2's edge k2 being it."""
        if self._pairs is None:
            flat = self.ee.ravel()
            order = order_of(flat)
            start = np.concatenate([[0], np.cumsum(self._count)[:-1]])
            inner = np.flatnonzero(self._count == 2)
            h1, h2 = order[start[inner]], order[start[inner] + 1]
            self._pairs = (inner, h1 // 3, h1 % 3, h2 // 3, h2 % 3)
        return self._pairs

    def incidence(self):
        """Every (triangle, slot) sorted by its vertex: (tri (3m,), slot, first (n + 1,)), the
        rows of vertex v being ``first[v]:first[v + 1]``."""
        if self._incidence is None:
            flat = self.t.ravel()
            order = order_of(flat)
            first = np.searchsorted(flat[order], np.arange(self.n + 1))
            self._incidence = (order // 3, order % 3, first)
        return self._incidence

    def rows(self, verts: np.ndarray):
        """The star rows of ``verts`` (sorted, unique), grouped by vertex: (tri (r,), v, u, w,
        first (len(verts),), cnt), (v, u, w) counter-clockwise with u–w opposite v."""
        tri, slot, start = self.incidence()
        cnt = start[verts + 1] - start[verts]
        first = np.concatenate([[0], np.cumsum(cnt)[:-1]])
        pos = np.repeat(start[verts] - first, cnt) + np.arange(cnt.sum())
        ti, sl = tri[pos], slot[pos]
        t = self.t
        return ti, t[ti, sl], t[ti, (sl + 1) % 3], t[ti, (sl + 2) % 3], first, cnt

    def touched(self, op: str) -> np.ndarray:
        """(n,) bool: vertices with a triangle changed since ``op`` last looked."""
        hit = np.zeros(self.n, bool)
        hit[self.t[self.stale[op]].ravel()] = True
        return hit

    def seen(self, op: str) -> None:
        """``op`` has examined everything: clear its stale flags."""
        self.stale[op][:] = False

    def tensor(self, verts: np.ndarray) -> np.ndarray:
        """The metric's projected tensor at ``verts`` (k,) (k, 3), sampled once per position."""
        miss = verts[np.isnan(self._tensor[verts, 0])]
        if len(miss):
            miss = np.unique(miss)
            self._tensor[miss] = self.metric.tensor_at(self.p[miss])
        return self._tensor[verts]

    def used(self) -> np.ndarray:
        """(n,) bool: vertices of some triangle."""
        out = np.zeros(self.n, bool)
        out[self.t.ravel()] = True
        return out

    # --- changes ------------------------------------------------------------------------------

    def _touch(self, tris: np.ndarray) -> None:
        for flags in self.stale.values():
            flags[tris] = True
        self._beta = None

    def moved(self, verts: np.ndarray, known: tuple | None = None) -> None:
        """``verts`` have new positions in :attr:`p`: re-measure their edges (``known``: (keys,
        lengths) of some of them, measured already), flag their triangles."""
        hit = np.zeros(self.n, bool)
        hit[verts] = True
        new = np.flatnonzero(hit[self.edges].any(axis=1))
        if known is not None:
            pos = np.searchsorted(self.keys, known[0])
            self.L[pos] = known[1]
            have = np.zeros(len(self.keys), bool)
            have[pos] = True
            new = new[~have[new]]
        e = self.edges[new]
        self.L[new] = segment_lengths(self.p[e[:, 0]], self.p[e[:, 1]], self.metric)
        self._tensor[verts] = np.nan
        self._touch(np.flatnonzero(hit[self.t].any(axis=1)))

    def rewired(self, changed: np.ndarray, known: dict | None = None) -> None:
        """The triangles ``changed`` (indices) were rewritten in place (flips): rebuild the edge
        index, keeping the lengths of edges that existed and measuring the new ones (``known``:
        {key: length} of new edges measured already)."""
        self._relength(known)
        self._touch(changed)

    def rebuilt(self, keep: np.ndarray, new_tris: np.ndarray, new_points: np.ndarray | None = None,
                known: dict | None = None) -> None:
        """Keep the triangles ``keep`` (indices, in order) and append ``new_tris`` (k, 3) and the
        vertices ``new_points`` (j, 2) (ids from the current n on): splits and collapses.
        ``known`` is keyed with the vertex count after the change."""
        if new_points is not None and len(new_points):
            self.p = np.vstack([self.p, new_points])
            old_n, self.n = self.n, len(self.p)
            self.boundary = np.concatenate([self.boundary, np.zeros(self.n - old_n, bool)])
            self._tensor = np.vstack([self._tensor, np.full((self.n - old_n, 3), np.nan)])
            # keys depend on n: re-key the old edges before matching
            e = self.keys
            self.keys = (e // old_n) * self.n + e % old_n
        self.t = np.vstack([self.t[keep], np.asarray(new_tris, np.int64).reshape(-1, 3)])
        for op, flags in self.stale.items():
            self.stale[op] = np.concatenate([flags[keep], np.ones(len(new_tris), bool)])
        self._relength(known)
        self._beta = None

    def _relength(self, known: dict | None) -> None:
        old_keys, old_L = self.keys, self.L
        self._index()
        pos = np.clip(np.searchsorted(old_keys, self.keys), 0, max(len(old_keys) - 1, 0))
        have = old_keys[pos] == self.keys if len(old_keys) else np.zeros(len(self.keys), bool)
        self.L = np.empty(len(self.keys))
        self.L[have] = old_L[pos[have]]
        new = np.flatnonzero(~have)
        if known and len(new):
            got = np.array([known.get(int(k), np.nan) for k in self.keys[new]])
            self.L[new] = got
            new = new[np.isnan(got)]
        if len(new):
            e = self.edges[new]
            self.L[new] = segment_lengths(self.p[e[:, 0]], self.p[e[:, 1]], self.metric)
