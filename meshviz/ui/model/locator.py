"""Point location in a triangle mesh: which element holds a point (picking, the cursor readout)."""

from __future__ import annotations

import numpy as np


class TriangleLocator:
    """Point location in a triangle mesh: nearest centroids, then a barycentric test."""

    def __init__(self, points: np.ndarray, triangles: np.ndarray):
        self.points = points
        self.triangles = triangles
        from scipy.spatial import cKDTree  # here, on the worker that builds it: a slow import

        self.centroids = points[triangles].mean(axis=1)
        self.tree = cKDTree(self.centroids)

    def locate(self, xy, k: int = 16) -> int | None:
        """Index of the triangle containing ``xy`` (metres), or None outside the mesh."""
        k = min(k, len(self.triangles))
        _, cand = self.tree.query(np.asarray(xy, float), k=k)
        cand = np.atleast_1d(cand)
        p = self.points[self.triangles[cand]]  # (k, 3, 2)
        a, b, c = p[:, 0], p[:, 1], p[:, 2]
        v0, v1, v2 = c - a, b - a, np.asarray(xy) - a
        d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
        d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
        den = d00 * d11 - d01 * d01
        u = (d11 * d20 - d01 * d21) / den
        v = (d00 * d21 - d01 * d20) / den
        inside = (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
        hit = cand[inside]
        return int(hit[0]) if hit.size else None
