"""The 0 m isobath a moving coast is fitted to, and how far a mesh's coast strays from it.

:class:`Isobath` holds the source rings of a :class:`~meshviz.core.geo.sea.Domain` (projected
metres) and answers the coast fit's queries (:mod:`meshviz.core.meshing.coastfit`): the nearest isobath
point of a vertex, the source vertices a coast edge spans. :func:`deviation` measures a mesh's
coast against the Hausdorff bound (the report's ``boundary.max_deviation``) and
:func:`violations` lists the edges beyond it. The measure is the first discretisation's
(:mod:`meshviz.core.meshing.boundary`): the largest distance of a spanned source vertex from the
edge's chord, divided by the chord's length; where a coast vertex was moved off the isobath
(:mod:`meshviz.core.meshing.coastshift`), its own distance from it counts too (:func:`bound_ratio`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely

from ..geo.sea import Domain
from ..mesh import COAST


def chord_ratio(pts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point of ``pts`` (s, 2) from the segment a → b ((s, 2) each, or (2,)),
    divided by the segment's length: the one measure of how far a chord strays from the line it
    replaces (a coast edge from the isobath, a boundary chord from its source polyline)."""
    ab = b - a
    ln = np.hypot(ab[..., 0], ab[..., 1])
    ap = pts - a
    t = np.clip(np.einsum("...i,...i->...", ap, ab) / np.maximum(ln * ln, 1e-300), 0, 1)
    return np.hypot(*(ap - t[..., None] * ab).T) / np.maximum(ln, 1e-300)


@dataclass(frozen=True, eq=False)
class Isobath:
    """The source rings of a :class:`Domain` (projected metres), for snapping and deviations."""

    domain: Domain

    @cached_property
    def rings(self) -> list[np.ndarray]:
        """Closed polylines, (p + 1, 2) each (first point repeated)."""
        return [np.vstack([r.xy, r.xy[:1]]) for r in self.domain.rings]

    @cached_property
    def _segments(self):
        a = np.vstack([r[:-1] for r in self.rings])
        b = np.vstack([r[1:] for r in self.rings])
        ring = np.concatenate([np.full(len(r) - 1, i) for i, r in enumerate(self.rings)])
        index = np.concatenate([np.arange(len(r) - 1) for r in self.rings])
        tree = shapely.STRtree(shapely.linestrings(np.stack([a, b], axis=1)))
        return a, b, ring, index, tree

    @cached_property
    def _ring_trees(self) -> list:
        a, b, _, _, _ = self._segments
        out, start = [], 0
        for r in self.rings:
            stop = start + len(r) - 1
            out.append((start, shapely.STRtree(shapely.linestrings(np.stack([a[start:stop], b[start:stop]], axis=1)))))
            start = stop
        return out

    @cached_property
    def _vertices(self) -> tuple[np.ndarray, np.ndarray]:
        """All source vertices (v, 2) and each ring's offset into them (r + 1,)."""
        starts = np.concatenate([[0], np.cumsum([len(r) - 1 for r in self.rings])])
        return np.vstack([r[:-1] for r in self.rings]), starts

    @cached_property
    def ring_sizes(self) -> np.ndarray:
        """Source vertices of each ring (r,), the period of :meth:`nearest`'s ``param``."""
        return np.diff(self._vertices[1])

    def point_at(self, ring: np.ndarray, param: np.ndarray) -> np.ndarray:
        """The points of rings ``ring`` at float vertex params ``param`` (same shape, any; taken
        modulo the ring's size, as :meth:`nearest` returns them), shape + (2,)."""
        verts, starts = self._vertices
        n = self.ring_sizes[ring]
        p = param % n
        i = np.minimum(np.floor(p).astype(np.int64), n - 1)
        a = verts[starts[ring] + i]
        return a + (p - i)[..., None] * (verts[starts[ring] + (i + 1) % n] - a)

    def nearest(self, xy: np.ndarray, ring: np.ndarray | None = None):
        """Nearest isobath point of each point (n, 2): (xy (n, 2), ring (n,), param (n,), dist).

        ``param`` is the float vertex index along the ring. With ``ring`` (n,) given, each point
        is projected onto that ring only.
        """
        a, b, seg_ring, seg_index, tree = self._segments
        if ring is None:
            _, seg = tree.query_nearest(shapely.points(xy), all_matches=False)
        else:
            seg = np.empty(len(xy), np.int64)
            for r in np.unique(ring):
                sel = np.flatnonzero(ring == r)
                start, sub = self._ring_trees[r]
                _, s = sub.query_nearest(shapely.points(xy[sel]), all_matches=False)
                seg[sel] = start + s
        pa, pb = a[seg], b[seg]
        d = pb - pa
        t = np.clip(np.einsum("ij,ij->i", xy - pa, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
        q = pa + t[:, None] * d
        return q, seg_ring[seg], seg_index[seg] + t, np.hypot(*(xy - q).T)

    def spans(self, ring: np.ndarray, u0: np.ndarray, u1: np.ndarray):
        """The source vertices strictly between params u0 and u1 (the shorter way round) of
        ``ring``, for k chords at once: (chord (s,), ring vertex index (s,), global index (s,)),
        in order along each ring."""
        verts, starts = self._vertices
        n = starts[ring + 1] - starts[ring]
        fwd, back = (u1 - u0) % n, (u0 - u1) % n
        lo = np.where(fwd <= back, u0, u1)
        first = np.floor(lo).astype(np.int64) + 1
        count = np.maximum(np.ceil(lo + np.minimum(fwd, back)).astype(np.int64) - first, 0)
        chord = np.repeat(np.arange(len(ring)), count)
        offset = np.arange(count.sum()) - np.repeat(np.cumsum(count) - count, count)
        idx = (first[chord] + offset) % n[chord]
        return chord, idx, starts[ring[chord]] + idx

    def chord_deviation(self, ring, u0, u1, a, b):
        """Per chord a → b ((k, 2) each) over ``ring`` from u0 to u1 (see :meth:`spans`): the
        largest distance of a source vertex it spans, divided by its length (k,), and that
        vertex's index in its ring (−1 where the chord spans none)."""
        chord, idx, g = self.spans(ring, u0, u1)
        ratio = chord_ratio(self._vertices[0][g], a[chord], b[chord])
        worst = np.zeros(len(ring))
        np.maximum.at(worst, chord, ratio)
        arg = np.full(len(ring), -1, np.int64)
        hit = (ratio == worst[chord]) & (ratio > 0)
        arg[chord[hit]] = idx[hit]
        return worst, arg

    def span_deviation(self, ring: int, u0: float, u1: float, chord_a, chord_b):
        """Distances of one chord's span vertices from the chord a → b, divided by its length:
        (ratios (s,), ring vertex indices (s,)), in order along the ring."""
        _, idx, g = self.spans(np.array([ring]), np.array([u0]), np.array([u1]))
        return chord_ratio(self._vertices[0][g], np.asarray(chord_a, float), np.asarray(chord_b, float)), idx


def bound_ratio(isobath: Isobath, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hausdorff bound's measure of chords a → b ((k, 2) each), (k,): the largest distance
    of a source vertex it spans from the chord, and of either end from the isobath, divided by
    the chord's length; inf where the two ends lie nearest to two different rings.

    An end on the isobath adds nothing (its distance is round-off), so for a coast of vertices on
    the isobath this is the first discretisation's measure. An end moved off it
    (:mod:`meshviz.core.meshing.coastshift`) spans the source vertices from its nearest isobath
    point, and its own distance counts: the chord strays at least that far.
    """
    k = len(a)
    _, ring, u, dist = isobath.nearest(np.vstack([a, b]))
    out = np.full(k, np.inf)
    same = np.flatnonzero(ring[:k] == ring[k:])
    if len(same):
        dev, _ = isobath.chord_deviation(ring[same], u[same], u[k + same], a[same], b[same])
        length = np.maximum(np.hypot(*(b[same] - a[same]).T), 1e-300)
        out[same] = np.maximum(dev, np.maximum(dist[same], dist[k + same]) / length)
    return out


def within_bound(isobath: Isobath, a: np.ndarray, b: np.ndarray, hausdorff: float) -> np.ndarray:
    """(k,) bool: chords a → b ((k, 2) each) whose :func:`bound_ratio` is within ``hausdorff``."""
    return bound_ratio(isobath, a, b) <= hausdorff


def crosses_boundary(points: np.ndarray, edges: np.ndarray, a: np.ndarray, b: np.ndarray,
                     ends: np.ndarray) -> np.ndarray:
    """(k,) bool: new chords a → b that meet a boundary edge other than those at their ends
    (``ends`` (k, 3): the chord's vertices and the vertex it replaces)."""
    lines = shapely.linestrings(np.stack([points[edges[:, 0]], points[edges[:, 1]]], axis=1))
    new = shapely.linestrings(np.stack([a, b], axis=1))
    i, j = shapely.STRtree(lines).query(new, predicate="intersects")
    mine = (edges[j][:, :, None] == ends[i][:, None, :]).any(axis=(1, 2))
    out = np.zeros(len(a), bool)
    out[i[~mine]] = True
    return out


def deviation(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, isobath: Isobath) -> dict:
    """How far the mesh coast strays from the isobath, relative to the local edge length.

    ``max_deviation``: over the coast edges whose ends lie nearest to one ring of the isobath,
    the largest :func:`bound_ratio` (the Hausdorff bound's measure, as for the first
    discretisation, with the distance of an end moved off the isobath counted too);
    ``off_isobath``: coast vertices not on the isobath (moved off it within the bound, or moves
    back refused because they would invert an element), their largest distance, m, and its ratio
    to the vertex's longer coast edge.
    """
    coast = np.flatnonzero(tags == COAST)
    tol = 1e-6 * (1.0 + np.abs(points).max())
    e = edges[coast]
    _, _, _, dist = isobath.nearest(points[e.ravel()])
    dist = dist.reshape(-1, 2)
    length = np.hypot(*(points[e[:, 1]] - points[e[:, 0]]).T)
    off_ratio = (dist / length[:, None]).max(initial=0.0)
    dev = bound_ratio(isobath, points[e[:, 0]], points[e[:, 1]])
    worst = float(dev[np.isfinite(dev)].max(initial=0.0))
    off = np.unique(e[dist >= tol])
    return {"max_deviation": worst, "off_isobath": int(len(off)),
            "off_isobath_max_m": float(dist.max(initial=0.0)), "off_isobath_max_ratio": float(off_ratio)}


def violations(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, isobath: Isobath,
               hausdorff: float) -> np.ndarray:
    """Coast edges beyond the bound — a spanned source vertex farther than ``hausdorff`` × the
    chord from it, or an end off the isobath — as their end points (k, 2, 2)."""
    coast = np.flatnonzero(tags == COAST)
    tol = 1e-6 * (1.0 + np.abs(points).max())
    _, ring, u, dist = isobath.nearest(points[edges[coast].ravel()])
    ring, u, dist = ring.reshape(-1, 2), u.reshape(-1, 2), dist.reshape(-1, 2)
    on = (dist < tol).all(axis=1) & (ring[:, 0] == ring[:, 1])
    bad = ~on
    e = edges[coast[on]]
    dev, _ = isobath.chord_deviation(ring[on, 0], u[on, 0], u[on, 1], points[e[:, 0]], points[e[:, 1]])
    bad[np.flatnonzero(on)[dev > hausdorff * (1 + 1e-9)]] = True
    return points[edges[coast[bad]]]
