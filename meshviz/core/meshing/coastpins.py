"""Which coast edges MMG2D must keep while the rest of the coast moves (the pin policy)."""

from __future__ import annotations

import numpy as np
import shapely

from ..mesh import COAST
from .loops import boundary_loops


class CoastPins:
    """Coast edges MMG2D must keep: narrow necks, and where a pass cut off a feature anyway.

    MMG2D sometimes collapses a whole inlet in one pass (the Jade Bight, 53.3°N 8.3°E, on coarse
    and fine: a 20 km inlet behind a 5 km chord), which no local split can undo. Where the sea is
    narrower than its coast edges are long (:meth:`pin_necks`) the coast is kept from the start;
    if a pass still cuts off a feature, it is run again from its input with the coast edges near
    the cut required (:meth:`pin_near`). Edges are remembered by their end points' coordinates,
    which MMG2D keeps exactly for required edges.
    """

    def __init__(self) -> None:
        self._pairs: set[tuple] = set()

    def __len__(self) -> int:
        return len(self._pairs)

    @staticmethod
    def _keys(points: np.ndarray, edges: np.ndarray) -> list[tuple]:
        a = [tuple(r) for r in points[edges[:, 0]].tolist()]
        b = [tuple(r) for r in points[edges[:, 1]].tolist()]
        return [(x, y) if x <= y else (y, x) for x, y in zip(a, b)]

    def required(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray) -> np.ndarray:
        """(k,) bool: the edges MMG2D may not move — every non-coast edge and the pinned ones."""
        req = tags != COAST
        if self._pairs:
            req |= np.array([k in self._pairs for k in self._keys(points, edges)])
        return req

    def pin_necks(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                  factor: float = 1.0, gap: int = 4) -> int:
        """Pin coast edges closer than ``factor`` × their length to another boundary edge more
        than ``gap`` edges away along the boundary (the far shore of a neck, a strait or an
        inlet's mouth). Returns how many were pinned (how many on coarse, and what it saves:
        docs/performance.md, "Constants and the measurements behind them")."""
        pos = np.full(len(points), -1)
        loop_of = np.full(len(points), -1)
        size = []
        for k, loop in enumerate(boundary_loops(edges)):
            loop_of[loop], pos[loop] = k, np.arange(len(loop))
            size.append(len(loop))
        size = np.asarray(size)
        a, b = points[edges[:, 0]], points[edges[:, 1]]
        length = np.hypot(*(b - a).T)
        lines = shapely.linestrings(np.stack([a, b], axis=1))
        i, j = shapely.STRtree(lines).query(shapely.buffer(lines, factor * length), predicate="intersects")
        li, lj = loop_of[edges[i, 0]], loop_of[edges[j, 0]]
        d_along = np.abs(pos[edges[i, 0]] - pos[edges[j, 0]])
        d_along = np.minimum(d_along, size[li] - d_along)
        far = (li != lj) | (d_along > gap)
        i, j = i[far], j[far]
        near = shapely.distance(lines[i], lines[j]) < factor * np.minimum(length[i], length[j])
        sel = np.zeros(len(edges), bool)
        sel[i[near]] = sel[j[near]] = True
        sel &= tags == COAST
        self._pairs.update(self._keys(points, edges[sel]))
        return int(sel.sum())

    def pin_near(self, points: np.ndarray, edges: np.ndarray, tags: np.ndarray,
                 chords: np.ndarray, factor: float = 2.0) -> None:
        """Pin the coast edges of this mesh within ``factor`` × each chord's length of it."""
        coast = np.flatnonzero(tags == COAST)
        lines = shapely.linestrings(points[edges[coast]])
        bad = shapely.linestrings(chords)
        length = np.hypot(*(chords[:, 1] - chords[:, 0]).T)
        _, hit = shapely.STRtree(lines).query(shapely.buffer(bad, factor * length), predicate="intersects")
        self._pairs.update(self._keys(points, edges[coast[np.unique(hit)]]))
