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

from typing import NamedTuple

import numpy as np

from ..mesh import edge_index
from ..metric.paper import Metric, segment_lengths

#: The operations that keep a stale flag per triangle.
OPERATIONS = ("flip", "move", "split", "collapse", "length", "search", "cfl", "slide", "shift")


def beta_of(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """β of eq. (8) from the three metric edge lengths of each element, (k,) each: the
    arithmetic of :func:`~meshviz.core.gauges.quality.shape_gauge`, bit for bit, on three
    columns (an order of magnitude faster than stacking them and reducing along the rows)."""
    per = a + b + c
    prod = (per - 2.0 * a) * (per - 2.0 * b)
    prod *= per - 2.0 * c
    top = 3.0 * per
    top *= prod
    np.maximum(top, 0.0, out=top)
    np.sqrt(top, out=top)
    return top / (per * np.maximum(np.maximum(a, b), c))


def member(index: np.ndarray, chosen: np.ndarray, size: int) -> np.ndarray:
    """(k,) bool: which of ``index`` (k,) are among ``chosen``, both ids below ``size``; what
    ``np.isin`` says, by a lookup table instead of sorting or hashing."""
    hit = np.zeros(size, bool)
    hit[chosen] = True
    return hit[index]


def distinct(ids: np.ndarray, size: int) -> np.ndarray:
    """The sorted distinct values of ``ids`` (all below ``size``): ``np.unique``'s, by a table."""
    hit = np.zeros(size, bool)
    hit[ids] = True
    return np.flatnonzero(hit)


def keys_of(u: np.ndarray, v: np.ndarray, n: int) -> np.ndarray:
    """1-D key min·n + max of the undirected edges u–v, (k,) each."""
    return np.minimum(u, v) * n + np.maximum(u, v)


def order_of(values: np.ndarray) -> np.ndarray:
    """The stable argsort of integer ``values`` (k,), by an unstable sort of unique keys
    (value, position): the same order, several times faster than numpy's stable sort."""
    k = len(values)
    return np.argsort(values.astype(np.int64) * max(k, 1) + np.arange(k), kind="quicksort")


def star_owners(tri: np.ndarray, first: np.ndarray, cnt: np.ndarray, stars: np.ndarray) -> list[np.ndarray]:
    """The triangles of each of ``stars`` (indices into ``first`` and ``cnt``: star g's rows are
    ``first[g]:first[g] + cnt[g]`` of ``tri``), one (len(stars),) array per slot, -1 for none:
    the ``owners`` of :func:`disjoint`."""
    out = [np.full(len(stars), -1, np.int64) for _ in range(int(cnt[stars].max(initial=0)))]
    for j, col in enumerate(out):
        has = cnt[stars] > j
        col[has] = tri[first[stars[has]] + j]
    return out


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


class Star(NamedTuple):
    """Star rows of vertices (:meth:`WorkMesh.star`), grouped by vertex: row i is triangle
    ``tri[i]`` = (v, u, w) counter-clockwise, u–w opposite v; the rows of the g-th vertex are
    ``first[g]:first[g] + cnt[g]``; ``vu``, ``uw``, ``wv`` are the row's edges (indices into
    :attr:`WorkMesh.edges`) and ``mate`` the row of the same vertex whose u is this row's w
    (its edge v–u is this row's w–v)."""

    tri: np.ndarray
    v: np.ndarray
    u: np.ndarray
    w: np.ndarray
    first: np.ndarray
    cnt: np.ndarray
    vu: np.ndarray
    uw: np.ndarray
    mate: np.ndarray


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
        self._sizes = np.full((len(self.t), 4), np.nan)  # :meth:`sizes` of the triangles, as asked for

    # --- lookups ------------------------------------------------------------------------------

    def _index(self) -> None:
        self.edges, self.ee = edge_index(self.t, self.n)
        self.keys = self.edges[:, 0] * self.n + self.edges[:, 1]
        self._count = np.bincount(self.ee.ravel(), minlength=len(self.edges))
        self._pairs = self._incidence = None
        self._order = np.arange(len(self.keys))  # keys[_order] is sorted

    def _sorted(self) -> np.ndarray:
        """The order of :attr:`keys` (flips change keys in place)."""
        if self._order is None:
            self._order = np.argsort(self.keys, kind="quicksort")  # unique keys: any sort
        return self._order

    def find(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Index of edge u–v in :attr:`edges`, or -1 where there is none, (k,)."""
        k = keys_of(u, v, self.n)
        order = self._sorted()
        pos = order[np.clip(np.searchsorted(self.keys[order], k), 0, len(self.keys) - 1)]
        return np.where(self.keys[pos] == k, pos, -1)

    def length(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Metric length of existing edges u–v, (k,)."""
        order = self._sorted()
        return self.L[order[np.searchsorted(self.keys[order], keys_of(u, v, self.n))]]

    def beta(self) -> np.ndarray:
        """β (eq. 8) of every triangle from the integrated lengths, (m,)."""
        if self._beta is None:
            L, ee = self.L, self.ee
            self._beta = beta_of(L[ee[:, 0]], L[ee[:, 1]], L[ee[:, 2]])
        return self._beta

    def worst(self) -> np.ndarray:
        """The smallest β of each vertex's triangles, (n,) (inf for unused vertices)."""
        tri, _, start = self.incidence()
        out = np.full(self.n, np.inf)
        used = start[1:] > start[:-1]
        if used.any():
            out[used] = np.minimum.reduceat(self.beta()[tri], start[:-1][used])
        return out

    def on_short_edge(self, below: float) -> np.ndarray:
        """(n,) bool: vertices of an edge shorter than ``below`` in the metric."""
        out = np.zeros(self.n, bool)
        out[self.edges[self.L < below].ravel()] = True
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

    def star(self, verts: np.ndarray) -> "Star":
        """The star rows of interior ``verts`` (sorted, unique) with their edges and partners
        (:class:`Star`)."""
        tri, slot, start = self.incidence()
        cnt = start[verts + 1] - start[verts]
        first = np.concatenate([[0], np.cumsum(cnt)[:-1]]).astype(np.int64)
        pos = np.repeat(start[verts] - first, cnt) + np.arange(cnt.sum())
        ti, sl = tri[pos], slot[pos]
        s1, s2 = (sl + 1) % 3, (sl + 2) % 3
        t, ee = self.t, self.ee
        v, u, w = t[ti, sl], t[ti, s1], t[ti, s2]
        vu, uw, wv = ee[ti, sl], ee[ti, s1], ee[ti, s2]
        # each (edge, end) is one row's v–u: the partner is the row whose v–u is this row's w–v
        look = np.full(2 * len(self.edges), -1, np.int64)
        look[2 * vu + (v > u)] = np.arange(len(ti))
        return Star(ti, v, u, w, first, cnt, vu, uw, look[2 * wv + (v > w)])

    def touched(self, op: str) -> np.ndarray:
        """(n,) bool: vertices with a triangle changed since ``op`` last looked."""
        hit = np.zeros(self.n, bool)
        hit[self.t[self.stale[op]].ravel()] = True
        return hit

    def seen(self, op: str) -> None:
        """``op`` has examined everything: clear its stale flags."""
        self.stale[op][:] = False

    def poor_vertices(self, op: str, below: float) -> tuple[np.ndarray, np.ndarray]:
        """What ``op`` works on next: the interior vertices (sorted) with an element of β <
        ``below`` and a triangle changed since ``op`` last looked, and the worst β of every
        vertex (n,) (:meth:`worst`); ``op``'s stale flags are cleared (:meth:`seen`)."""
        worst = self.worst()
        touched = self.touched(op)
        self.seen(op)
        return np.flatnonzero((worst < below) & ~self.boundary & touched), worst

    def tensor(self, verts: np.ndarray) -> np.ndarray:
        """The metric's projected tensor at ``verts`` (k,) (k, 3), sampled once per position."""
        miss = verts[np.isnan(self._tensor[verts, 0])]
        if len(miss):
            miss = distinct(miss, self.n)
            self._tensor[miss] = self.metric.tensor_at(self.p[miss])
        return self._tensor[verts]

    def sizes(self, tris: np.ndarray) -> tuple[np.ndarray, ...]:
        """Realised r and h⊥ of the triangles ``tris`` (k,) and the metric's r and h⊥ at their
        centroids (:func:`~meshviz.core.meshing.guards.anisotropy`): four (k,), computed once
        per triangle as it is."""
        miss = tris[np.isnan(self._sizes[tris, 0])]
        if len(miss):
            from .guards import anisotropy

            miss = distinct(miss, len(self.t))
            p = self.p[self.t[miss]]
            self._sizes[miss] = np.column_stack(anisotropy(p[:, 0], p[:, 1], p[:, 2], self.metric))
        out = self._sizes[tris]
        return out[:, 0], out[:, 1], out[:, 2], out[:, 3]

    def used(self) -> np.ndarray:
        """(n,) bool: vertices of some triangle."""
        out = np.zeros(self.n, bool)
        out[self.t.ravel()] = True
        return out

    # --- changes ------------------------------------------------------------------------------

    def _touch(self, tris: np.ndarray) -> None:
        for flags in self.stale.values():
            flags[tris] = True
        self._sizes[tris] = np.nan
        self._beta = None

    def moved(self, verts: np.ndarray, known: tuple | None = None) -> None:
        """``verts`` have new positions in :attr:`p`: re-measure their edges (``known``: (edge
        indices, lengths) of some of them, measured already), flag their triangles."""
        hit = np.zeros(self.n, bool)
        hit[verts] = True
        new = np.flatnonzero(hit[self.edges].any(axis=1))
        if known is not None:
            pos = known[0]
            self.L[pos] = known[1]
            have = np.zeros(len(self.keys), bool)
            have[pos] = True
            new = new[~have[new]]
        e = self.edges[new]
        self.L[new] = segment_lengths(self.p[e[:, 0]], self.p[e[:, 1]], self.metric)
        self._tensor[verts] = np.nan
        self._touch(np.flatnonzero(hit[self.t].any(axis=1)))

    def flipped(self, t1: np.ndarray, k1: np.ndarray, t2: np.ndarray, k2: np.ndarray, lengths: np.ndarray) -> None:
        """Flip the interior edges shared by triangles ``t1`` (its edge ``k1``) and ``t2`` (its
        edge ``k2``), pairs sharing no triangle, (k,) each: t1 = (p, q, a) and t2 = (q, p, b)
        become (a, p, b) and (b, q, a), the new edge a–b of metric length ``lengths``. The
        edge table is updated in place (the edge keeps its index), the pairs too."""
        t, ee = self.t, self.ee
        p, q, a = t[t1, k1], t[t1, (k1 + 1) % 3], t[t1, (k1 + 2) % 3]
        b = t[t2, (k2 + 2) % 3]
        e = ee[t1, k1]
        qa, ap = ee[t1, (k1 + 1) % 3], ee[t1, (k1 + 2) % 3]
        pb, bq = ee[t2, (k2 + 1) % 3], ee[t2, (k2 + 2) % 3]
        if self._pairs is not None:  # each outer edge now lies in the other slot of a triangle
            inner, T1, K1, T2, K2 = self._pairs
            row = np.full(len(self.edges), -1, np.int64)
            row[inner] = np.arange(len(inner))
            for x, old_t, old_k, new_t, new_k in ((ap, t1, (k1 + 2) % 3, t1, 0), (qa, t1, (k1 + 1) % 3, t2, 1),
                                                  (pb, t2, (k2 + 1) % 3, t1, 1), (bq, t2, (k2 + 2) % 3, t2, 0)):
                r = row[x]
                has = r >= 0
                r, ot, ok, nt = r[has], old_t[has], old_k[has], new_t[has]
                one = (T1[r] == ot) & (K1[r] == ok)
                T1[r[one]], K1[r[one]] = nt[one], new_k
                T2[r[~one]], K2[r[~one]] = nt[~one], new_k
            r = row[e]
            T1[r], K1[r], T2[r], K2[r] = t1, 2, t2, 2
        t[t1] = np.column_stack([a, p, b])
        t[t2] = np.column_stack([b, q, a])
        ee[t1] = np.column_stack([ap, pb, e])
        ee[t2] = np.column_stack([bq, qa, e])
        self.edges[e] = np.column_stack([np.minimum(a, b), np.maximum(a, b)])
        self.keys[e] = keys_of(a, b, self.n)
        self.L[e] = lengths
        self._order = self._incidence = None
        self._touch(np.concatenate([t1, t2]))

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
            # keys depend on n: re-key the old edges before matching (their order is kept)
            e = self.keys
            self.keys = (e // old_n) * self.n + e % old_n
        self.t = np.vstack([self.t[keep], np.asarray(new_tris, np.int64).reshape(-1, 3)])
        for op, flags in self.stale.items():
            self.stale[op] = np.concatenate([flags[keep], np.ones(len(new_tris), bool)])
        self._sizes = np.vstack([self._sizes[keep], np.full((len(new_tris), 4), np.nan)])
        self._relength(known)
        self._beta = None

    def _relength(self, known: dict | None) -> None:
        order = self._sorted()
        old_keys, old_L = self.keys[order], self.L[order]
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
