"""Metric ellipses of Fig. 5 (pure numpy, no Qt / VTK).

For a vertex v with metric M (projected coordinates, m⁻²) the drawn ellipse is

    E(v) = {x : (x − v)ᵀ M (x − v) = 1/4},

i.e. the points at metric ("dual") distance ½ from v. Two vertices joined by a mesh edge of
metric length b (eq. 9) have ellipses that each reach ½ along the edge, so they overlap as soon
as b < 1 (½ + ½ > b) and just touch in a perfect unit mesh. Every real mesh has about half its
edges a little below 1, so flagging all of them would colour half the map. The highlight rule
is therefore b < :data:`OVERLAP_LENGTH` = 1/√2, the lower end of the accepted edge-length band:
the ellipses then overlap by more than 29 % of their reach, which singles out the elements that
break the metric (the paper's narrow passage between Anton Dohrn and the Hebridean shelf).
Both end vertices of such an edge are flagged.
"""

from __future__ import annotations

import numpy as np

N_POINTS = 24  #: outline points per ellipse
OVERLAP_LENGTH = 2.0**-0.5  #: edges shorter than this in the metric flag their end ellipses


def ellipse_outlines(centres: np.ndarray, tensor: np.ndarray, n: int = N_POINTS,
                     level: float = 0.25) -> np.ndarray:
    """Outline points (k, n, 2) of {x : (x − c)ᵀ M (x − c) = level} for each centre.

    ``tensor`` is (k, 3) [m11, m12, m22] (m⁻²) in the units of ``centres``.
    """
    centres = np.asarray(centres, float)
    t = np.asarray(tensor, float)
    M = np.empty((len(t), 2, 2))
    M[:, 0, 0], M[:, 0, 1], M[:, 1, 0], M[:, 1, 1] = t[:, 0], t[:, 1], t[:, 1], t[:, 2]
    lam, vec = np.linalg.eigh(M)  # M = V diag(lam) Vᵀ
    lam = np.maximum(lam, 1e-300)
    semi = np.sqrt(level / lam)  # (k, 2) semi-axes along the eigenvectors
    th = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    u = np.stack([np.cos(th), np.sin(th)], axis=-1)  # (n, 2)
    # x = c + V diag(semi) u
    local = u[None, :, :] * semi[:, None, :]  # (k, n, 2)
    return centres[:, None, :] + np.einsum("kij,knj->kni", vec, local)


def overlapping_vertices(n_vertices: int, edges: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(n,) bool: vertices with a mesh edge of metric length < OVERLAP_LENGTH (module doc)."""
    flag = np.zeros(n_vertices, bool)
    short = np.asarray(lengths) < OVERLAP_LENGTH
    e = np.asarray(edges)[short]
    flag[e[:, 0]] = True
    flag[e[:, 1]] = True
    return flag


def select(points: np.ndarray, limit: int, box=None) -> np.ndarray:
    """Indices of at most ``limit`` points: those inside ``box`` (xmin, xmax, ymin, ymax) first,
    then an even stride through the rest; all when there are no more than ``limit``."""
    n = len(points)
    if n <= limit:
        return np.arange(n)
    idx = np.arange(n)
    if box is not None:
        x0, x1, y0, y1 = box
        inside = ((points[:, 0] >= x0) & (points[:, 0] <= x1)
                  & (points[:, 1] >= y0) & (points[:, 1] <= y1))
        first = idx[inside]
        if len(first) >= limit:
            return first[np.linspace(0, len(first) - 1, limit).astype(int)]
        rest = idx[~inside]
        k = limit - len(first)
        return np.sort(np.concatenate([first, rest[np.linspace(0, len(rest) - 1, k).astype(int)]]))
    return idx[np.linspace(0, n - 1, limit).astype(int)]
