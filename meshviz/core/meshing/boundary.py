"""Discretise the sea's boundary rings to the metric, within a Hausdorff bound of the isobath.

Each ring is cut into runs of one tag (coast / open); each run is split into edges of unit length
in the metric (the metric sampled from the bathymetry, 3-point Gauss–Legendre per source
segment). Then any edge whose chord strays more than ``hausdorff × its length`` from the 0 m
isobath polyline gets the farthest source vertex inserted, and edges that cross another ring's
edges (narrow straits, fjords) are refined the same way until the boundary is a valid polygon.
This polyline is MMG2D's input boundary. Its open-boundary edges stay *required* throughout;
its coast edges too when the coast is fixed (``MesherParams.move_coast`` False). By default
MMG2D may move the coast within its Hausdorff parameter, except where
:mod:`meshviz.core.meshing.coastpins` pins it, and :mod:`meshviz.core.meshing.coastfit` puts it back on the
isobath within ``hausdorff × edge length`` after every pass.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from ..errors import DomainError
from ..geo.sea import Domain, Ring
from ..metric.paper import Metric, segment_lengths
from .isobath import chord_ratio


@dataclass(frozen=True, eq=False)
class Boundary:
    """The discrete boundary (a planar straight-line graph).

    Attributes
    ----------
    points : (p, 2) float64 projected metres
    edges : (k, 2) int64 indices into ``points``; each ring is a closed cycle
    tags : (k,) int8 COAST / OPEN
    ring_offsets : (r + 1,) int64 edge offsets of each ring (exterior first)
    max_deviation : float
        Largest distance from a source isobath vertex to its boundary edge, divided by that
        edge's length (≤ ``hausdorff`` by construction).
    """

    points: np.ndarray
    edges: np.ndarray
    tags: np.ndarray
    ring_offsets: np.ndarray
    max_deviation: float

    def rings_xy(self) -> list[np.ndarray]:
        return [self.points[self.edges[a:b, 0]] for a, b in zip(self.ring_offsets[:-1], self.ring_offsets[1:])]

    def polygon(self) -> shapely.Polygon:
        rings = self.rings_xy()
        return shapely.Polygon(rings[0], rings[1:])


def metric_length(xy: np.ndarray, metric: Metric) -> np.ndarray:
    """Metric length of each segment of a polyline ``xy`` (m, 2) → (m - 1,), eq. (9), 3-point Gauss."""
    return segment_lengths(xy[:-1], xy[1:], metric)


def _at(poly: np.ndarray, u: np.ndarray) -> np.ndarray:
    i = np.minimum(np.floor(u).astype(np.int64), len(poly) - 2)
    f = (u - i)[:, None]
    return poly[i] * (1 - f) + poly[i + 1] * f


def _deviation(poly: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per chord (u[c], u[c+1]): max distance of interior source vertices / chord length, argmax."""
    pts = _at(poly, u)
    idx = np.arange(len(poly))
    c = np.clip(np.searchsorted(u, idx, side="right") - 1, 0, len(u) - 2)
    inner = (idx > u[c]) & (idx < u[c + 1])
    d = np.where(inner, chord_ratio(poly, pts[c], pts[c + 1]), 0.0)
    worst = np.zeros(len(u) - 1)
    np.maximum.at(worst, c, d)
    arg = np.full(len(u) - 1, -1, np.int64)
    hit = inner & (d == worst[c]) & (d > 0)
    arg[c[hit]] = idx[hit]
    return worst, arg


def _split(poly: np.ndarray, u: np.ndarray, chords: np.ndarray, arg: np.ndarray | None = None) -> np.ndarray:
    """Insert, in each chord of ``chords``, its farthest source vertex (or its mid-parameter).

    The farthest vertex (one Douglas–Peucker step) removes the deviation with the fewest new
    points; halving chords instead leaves more short coast edges.
    ``arg`` is :func:`_deviation`'s farthest vertex per chord, when the caller has it.
    """
    if arg is None:
        _, arg = _deviation(poly, u)
    new = np.where(arg[chords] >= 0, arg[chords], 0.5 * (u[chords] + u[chords + 1]))
    return np.unique(np.concatenate([u, new]))


#: Metric lengths below which a boundary edge is merged with a neighbour, and the longest edge
#: such a merge may make.
SHORT, LONG = 0.5, 1.3


def _merged(poly: np.ndarray, u: np.ndarray, metric: Metric, hausdorff: float, rounds: int = 8) -> np.ndarray:
    """Drop discrete points next to edges shorter than :data:`SHORT` in the metric, where the
    merged chord still meets the Hausdorff bound and is at most :data:`LONG` long.

    One Douglas–Peucker step inserts the farthest source vertex wherever it lies, often next to
    an existing point; MMG2D cannot lengthen a required edge, so such stubs became the coast's
    β ≈ 0 elements. A run's two end points are never dropped. In each round the candidates are
    pairwise non-adjacent, so every merged chord replaces exactly one point.
    """
    for _ in range(rounds):
        if len(u) <= 3:
            break
        pts = _at(poly, u)
        lengths = metric_length(pts, metric)
        short = lengths < SHORT
        cand = np.flatnonzero(short[:-1] | short[1:]) + 1  # interior points by a short edge
        if not len(cand):
            break
        # shortest neighbouring edge first; keep a non-adjacent subset
        cand = cand[np.argsort(np.minimum(lengths[cand - 1], lengths[cand]), kind="stable")]
        taken = np.zeros(len(u), bool)
        chosen = []
        for i in cand.tolist():
            if not (taken[i - 1] or taken[i] or taken[i + 1]):
                chosen.append(i)
                taken[i] = True
        chosen = np.sort(chosen)
        trial = np.delete(u, chosen)
        worst, _ = _deviation(poly, trial)
        # chord k of the trial spans the removed point chosen[j] when k = chosen[j] - 1 - j
        k = chosen - 1 - np.arange(len(chosen))
        tp = _at(poly, trial)
        new_len = metric_length(tp, metric)
        ok = (worst[k] <= hausdorff) & (new_len[k] <= LONG)
        if not ok.any():
            break
        u = np.delete(u, chosen[ok])
    return u


def _run_params(poly: np.ndarray, metric: Metric, hausdorff: float, min_edges: int) -> np.ndarray:
    """Parameters along ``poly`` (float vertex index) of the run's discrete points, ends included."""
    seg = metric_length(poly, metric)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(min_edges, int(round(cum[-1])))
    targets = np.linspace(0.0, cum[-1], n + 1)
    j = np.clip(np.searchsorted(cum, targets, side="right") - 1, 0, len(seg) - 1)
    frac = np.where(seg[j] > 0, (targets - cum[j]) / np.where(seg[j] > 0, seg[j], 1), 0.0)
    u = np.unique(np.clip(j + frac, 0, len(poly) - 1))
    u[0], u[-1] = 0.0, len(poly) - 1.0
    for _ in range(64):
        worst, arg = _deviation(poly, u)
        bad = np.flatnonzero(worst > hausdorff)
        if not len(bad):
            break
        u = _split(poly, u, bad, arg)
    return _merged(poly, u, metric, hausdorff)


def _runs(ring: Ring) -> list[tuple[np.ndarray, int]]:
    """Open polylines of constant tag covering the ring, ends shared: [(xy (m, 2), tag)]."""
    xy, tags = ring.xy, ring.tags
    p = len(xy)
    # A run also ends where a domain file's label changes, so its ends are vertices.
    key = tags if getattr(ring, "labels", None) is None else ring.labels
    breaks = np.flatnonzero(key != np.roll(key, 1))
    if len(breaks) == 0:
        return [(np.vstack([xy, xy[:1]]), int(tags[0]))]
    out = []
    for k, a in enumerate(breaks):
        b = breaks[(k + 1) % len(breaks)]
        if b <= a:
            b += p
        out.append((xy[np.arange(a, b + 1) % p], int(tags[a])))
    return out


def discretise_ring(ring: Ring, metric: Metric, hausdorff: float = 0.25) -> np.ndarray:
    """The points (m, 2) of one ring discretised as :func:`discretise` does (runs of one tag,
    each to unit metric length within the Hausdorff bound), without the crossing checks against
    other rings: for an island a warm remesh adds (:mod:`meshviz.core.meshing.warm`)."""
    runs = _runs(ring)
    return np.vstack([_at(poly, _run_params(poly, metric, hausdorff, 3 if len(runs) == 1 else 1))[:-1]
                      for poly, _ in runs])


def discretise(domain: Domain, metric: Metric, hausdorff: float = 0.25) -> Boundary:
    """Discretise every ring of ``domain`` to the metric (see module docstring)."""
    per_run = []  # (ring index, poly, tag, params)
    for r, ring in enumerate(domain.rings):
        runs = _runs(ring)
        for poly, tag in runs:
            per_run.append([r, poly, tag, _run_params(poly, metric, hausdorff, 3 if len(runs) == 1 else 1)])
    for _ in range(40):
        bnd = _assemble(per_run, len(domain.rings))
        bad = _crossing_edges(bnd)
        if not len(bad):
            break
        # map bad edge ids back to runs, refine those chords
        k = 0
        for run in per_run:
            ne = len(run[3]) - 1
            chords = bad[(bad >= k) & (bad < k + ne)] - k
            if len(chords):
                run[3] = _split(run[1], run[3], chords)
            k += ne
    else:
        raise DomainError("the coastline could not be discretised without self-crossings")
    dev = max(float(_deviation(run[1], run[3])[0].max(initial=0.0)) for run in per_run)
    return Boundary(bnd.points, bnd.edges, bnd.tags, bnd.ring_offsets, dev)


def _assemble(per_run: list, n_rings: int) -> Boundary:
    pts, edges, tags, offsets = [], [], [], [0]
    base = 0
    for r in range(n_rings):
        ring_pts = []
        ring_tags = []
        for rr, poly, tag, u in per_run:
            if rr != r:
                continue
            p = _at(poly, u)[:-1]  # the run's last point is the next run's first
            ring_pts.append(p)
            ring_tags.append(np.full(len(p), tag, np.int8))
        p = np.vstack(ring_pts)
        m = len(p)
        i = np.arange(m)
        pts.append(p)
        edges.append(np.column_stack([base + i, base + (i + 1) % m]))
        tags.append(np.concatenate(ring_tags))
        base += m
        offsets.append(base)
    return Boundary(np.vstack(pts), np.vstack(edges).astype(np.int64), np.concatenate(tags),
                    np.asarray(offsets, np.int64), 0.0)


def _crossing_edges(bnd: Boundary) -> np.ndarray:
    """Indices of boundary edges that intersect a non-adjacent boundary edge."""
    a = bnd.points[bnd.edges[:, 0]]
    b = bnd.points[bnd.edges[:, 1]]
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    tree = shapely.STRtree(lines)
    i, j = tree.query(lines, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]
    shared = (bnd.edges[i, 0] == bnd.edges[j, 1]) | (bnd.edges[i, 1] == bnd.edges[j, 0]) | (
        bnd.edges[i, 0] == bnd.edges[j, 0]) | (bnd.edges[i, 1] == bnd.edges[j, 1])
    # Adjacent edges touch at their shared vertex; they cross only if they overlap (collinear).
    ok = shared & ~shapely.overlaps(lines[i], lines[j])
    i, j = i[~ok], j[~ok]
    return np.unique(np.concatenate([i, j]))
