"""The closed loops of a mesh's boundary: its unordered boundary edges walked into vertex cycles.

Used by the coast fit (:mod:`meshviz.core.meshing.coastfit`, :mod:`meshviz.core.meshing.coastpins`) and the warm
remesh's island surgery (:mod:`meshviz.core.meshing.warm`).
"""

from __future__ import annotations

import numpy as np


def boundary_loops(edges: np.ndarray) -> list[np.ndarray]:
    """The closed loops of an unordered set of boundary edges (k, 2): vertex sequences.

    Every vertex of a one-tile mesh's boundary has exactly two boundary edges, so each connected
    component is one cycle; loops come in order of their smallest vertex, each starting there.
    A tile's boundary may pinch (a vertex with four boundary edges, where two faces of one tile
    touch): the walk follows unused edges, so such a vertex simply closes one loop and opens
    another.
    """
    nbr: dict[int, list[tuple[int, int]]] = {}
    for k, (a, b) in enumerate(edges.tolist()):
        nbr.setdefault(a, []).append((b, k))
        nbr.setdefault(b, []).append((a, k))
    used = np.zeros(len(edges), bool)
    loops = []
    for start in sorted(nbr):
        for first, k0 in nbr[start]:
            if used[k0]:
                continue
            used[k0] = True
            loop = [start]
            cur = first
            while cur != start:
                loop.append(cur)
                nxt = next(((v, k) for v, k in nbr[cur] if not used[k]), None)
                if nxt is None:  # an open chain (not a valid boundary): stop here
                    break
                used[nxt[1]] = True
                cur = nxt[0]
            loops.append(np.asarray(loop, np.int64))
    return loops
