"""Orthogonality and obtuse triangles: what a circumcentre-based finite-volume model needs.

D-Flow FM (and Deltares' MeshKernel, its mesh library) places a cell's unknowns at its
circumcentre and computes the flux across an edge from the two circumcentres either side: the
scheme is consistent where the line joining them (the *flow link*) is perpendicular to the edge
(the *net link*). Per inner edge,

    orthogonality = |cos θ| = |(b − a)·(c₂ − c₁)| / (|b − a| |c₂ − c₁|),

a → b the edge and c₁, c₂ the circumcentres of its two triangles; 0 is perfect, and D-Flow FM's
guideline is below 0.02 (:data:`GUIDELINE`). As D-Flow FM and MeshKernel do, a circumcentre
outside its triangle (an obtuse triangle) is moved back onto the triangle's boundary, where the
segment from the triangle's centroid to it leaves the triangle. A triangle with an angle above
90° is *obtuse*; a Delaunay mesh of acute triangles has every circumcentre inside its triangle.

Coordinates are the mesh's projected ones: in a conformal projection (UTM) angles are true.
"""

from __future__ import annotations

import numpy as np

from ..mesh import edge_index

#: D-Flow FM's orthogonality guideline: inner edges above it degrade the flux computation.
GUIDELINE = 0.02


def circumcentres(points: np.ndarray, triangles: np.ndarray, inside: bool = True) -> np.ndarray:
    """(m, 2) circumcentre of each triangle (points (n, 2), triangles (m, 3)); with ``inside``,
    moved onto the triangle's boundary where it lies outside (D-Flow FM's, MeshKernel's)."""
    p = points[triangles]
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    d2, d3 = b - a, c - a
    den = d2[:, 1] * d3[:, 0] - d3[:, 1] * d2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(den != 0, (d2[:, 0] * (d2[:, 0] - d3[:, 0]) + d2[:, 1] * (d2[:, 1] - d3[:, 1])) / den, 0.0)
    cc = a + 0.5 * np.column_stack([d3[:, 0] - z * d3[:, 1], d3[:, 1] + z * d3[:, 0]])
    if not inside:
        return cc
    out = obtuse(points, triangles)
    if out.any():
        cc[out] = _onto_boundary(p[out], cc[out])
    return cc


def _onto_boundary(p: np.ndarray, cc: np.ndarray) -> np.ndarray:
    """Where the segment from each triangle's centroid to ``cc`` (outside it) crosses the
    triangle's boundary: (k, 2), triangles ``p`` (k, 3, 2)."""
    g = p.mean(axis=1)
    best = cc.copy()
    done = np.zeros(len(p), bool)
    for i in range(3):
        q0, q1 = p[:, i], p[:, (i + 1) % 3]
        r, s = cc - g, q1 - q0
        den = r[:, 0] * s[:, 1] - r[:, 1] * s[:, 0]
        w = q0 - g
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[:, 0] * s[:, 1] - w[:, 1] * s[:, 0]) / den
            u = (w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]) / den
        hit = ~done & (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        best[hit] = g[hit] + t[hit, None] * r[hit]
        done |= hit
    return best


def angles(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m, 3) interior angles of each triangle at its vertices, degrees."""
    p = points[triangles]
    out = np.empty((len(p), 3))
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        v = p[:, (i + 2) % 3] - p[:, i]
        out[:, i] = np.degrees(np.arctan2(np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]),
                                          (u * v).sum(axis=1)))
    return out


def obtuse(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """(m,) bool: triangles with an angle above 90° (a longest side squared above the sum of
    the other two's squares: exact, no trigonometry)."""
    p = points[triangles]
    sq = np.stack([((p[:, (i + 1) % 3] - p[:, (i + 2) % 3]) ** 2).sum(axis=1) for i in range(3)], axis=1)
    top = sq.max(axis=1)
    return top > sq.sum(axis=1) - top


def orthogonality(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """D-Flow FM's orthogonality of every inner edge: (edges (i, 2), |cos θ| (i,)), the edges
    being :func:`~meshviz.core.mesh.edge_index`'s with two triangles."""
    edges, ee = edge_index(triangles, len(points))
    flat = ee.ravel()
    count = np.bincount(flat, minlength=len(edges))
    order = np.argsort(flat, kind="stable")
    start = np.concatenate([[0], np.cumsum(count)[:-1]])
    inner = np.flatnonzero(count == 2)
    t1, t2 = order[start[inner]] // 3, order[start[inner] + 1] // 3
    cc = circumcentres(points, triangles)
    e = points[edges[inner, 1]] - points[edges[inner, 0]]
    f = cc[t2] - cc[t1]
    norm = np.hypot(e[:, 0], e[:, 1]) * np.hypot(f[:, 0], f[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        cos = np.where(norm > 0, np.abs((e * f).sum(axis=1)) / norm, 0.0)
    return edges[inner], cos


def summary(points: np.ndarray, triangles: np.ndarray) -> dict:
    """The report's ``orthogonality`` block: ``obtuse_count`` and ``obtuse_share`` of the
    triangles, ``largest_angle_deg`` (max, p99), and over the inner edges the orthogonality's
    ``mean``, ``p50``, ``p95``, ``p99``, ``max``, and ``above_guideline_share`` (> 0.02)."""
    ob = obtuse(points, triangles)
    top = angles(points, triangles).max(axis=1)
    _, cos = orthogonality(points, triangles)
    p50, p95, p99 = np.percentile(cos, [50, 95, 99]) if cos.size else (0.0, 0.0, 0.0)
    return {
        "definition": "|cos| of the angle between an inner edge and the line joining its two "
                      "triangles' circumcentres (D-Flow FM; circumcentres outside a triangle "
                      "moved onto its boundary)",
        "guideline": GUIDELINE,
        "inner_edges": int(cos.size),
        "mean": float(cos.mean()) if cos.size else 0.0,
        "p50": float(p50), "p95": float(p95), "p99": float(p99),
        "max": float(cos.max(initial=0.0)),
        "above_guideline_share": float((cos > GUIDELINE).mean()) if cos.size else 0.0,
        "obtuse_count": int(ob.sum()),
        "obtuse_share": float(ob.mean()) if ob.size else 0.0,
        "largest_angle_deg": {"max": float(top.max(initial=0.0)),
                              "p99": float(np.percentile(top, 99)) if top.size else 0.0},
    }
