"""Sub-meshes of a mesh and their merge by shared boundary nodes (ParMmg's interfaces, in 2-D).

A sub-mesh is a set of elements cut out with its own boundary: edges on the mesh's boundary keep
their tag, the others are INTERFACE (:func:`sub_mesh`). Remeshed with its boundary required, it
is put back by :func:`merge`, which matches its boundary nodes to the nodes they were cut from.
Tiling (:mod:`meshviz.core.meshing.tiling`), the split passes (:mod:`meshviz.core.meshing.passes`) and the
optimiser's parts use these.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ..errors import MeshingError
from ..mesh import INTERFACE


def merge(base_points: np.ndarray, keep_triangles: np.ndarray, results: list[dict], fixed: list[np.ndarray],
          shared_only_on_cuts: bool = False, match: tuple[int, ...] | None = None):
    """Merge task results (in task order) into one mesh by shared nodes.

    ``base_points`` (p, 2) are the nodes results may share; ``fixed[i]`` are the global ids of
    task i's required boundary nodes: its output vertices on required edges, at exactly those
    coordinates (to round-off), take those ids and coordinates; its other vertices are new.
    Returns (points, triangles, remap, used): unused nodes dropped, numbered deterministically
    (base nodes first in their order, then each task's new nodes in task order); ``remap[i]``
    is the new id of base node i where ``used[i]``, and the results' COAST / OPEN edges (new
    ids) and tags. With ``shared_only_on_cuts`` only vertices of INTERFACE edges are matched
    (round 1, where the coast may have moved inside each tile); ``match`` names the tags whose
    edges' vertices are matched explicitly (it overrides ``shared_only_on_cuts``).
    """
    if match is None and shared_only_on_cuts:
        match = (INTERFACE,)
    new_pts = []
    tris = [keep_triangles]
    bed, btg = [], []
    n = len(base_points)
    for res, ids in zip(results, fixed):
        rp = res["points"]
        out = np.full(len(rp), -1, np.int64)
        shared = res["edges"] if match is None else res["edges"][np.isin(res["tags"], match)]
        on_edges = np.unique(shared)
        fx = base_points[ids]
        # MMG2D rescales coordinates internally, so required vertices come back within
        # round-off (~1e-9 relative), not bit for bit: match them to the nearest fixed node
        tol = 1e-7 * max(float(np.ptp(fx[:, 0])), float(np.ptp(fx[:, 1])), 1.0)
        d, j = cKDTree(fx).query(rp[on_edges])
        if len(d) and d.max() > tol:
            raise MeshingError(f"a tile moved a required boundary vertex by {d.max():.3g} m")
        out[on_edges] = ids[j]
        free = np.flatnonzero(out < 0)
        out[free] = n + np.arange(len(free))
        n += len(free)
        new_pts.append(rp[free])
        tris.append(out[res["triangles"]])
        outer = res["tags"] != INTERFACE
        bed.append(out[res["edges"][outer]])
        btg.append(res["tags"][outer])
    points = np.vstack([base_points, *new_pts])
    tri = np.vstack(tris)
    used = np.zeros(len(points), bool)
    used[tri.ravel()] = True
    remap = np.cumsum(used) - 1
    bed = remap[np.vstack(bed)] if bed else np.empty((0, 2), np.int64)
    btg = np.concatenate(btg) if btg else np.empty(0, np.int8)
    return points[used], remap[tri], remap, used, bed, btg


def edge_keys(e: np.ndarray, n: int) -> np.ndarray:
    return np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])


def sub_mesh(points, triangles, bkeys: dict, elements: np.ndarray):
    """The sub-mesh of ``elements``: local points, triangles, boundary edges and tags, and the
    global ids of the local points. Edges on the global boundary keep their tag (``bkeys``: key →
    tag); the others are INTERFACE. Each boundary edge runs as in its triangle: with triangles
    counter-clockwise, the sub-mesh lies on its left."""
    n = len(points)
    t = triangles[elements]
    ids, local = np.unique(t, return_inverse=True)
    local = local.reshape(t.shape)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    k = edge_keys(e, n)
    uk, first, cnt = np.unique(k, return_index=True, return_counts=True)
    bd = e[first[cnt == 1]]
    tags = np.array([bkeys.get(int(x), INTERFACE) for x in uk[cnt == 1]], np.int8)
    le = np.searchsorted(ids, bd)
    return points[ids], local, le, tags, ids


def layers_from(triangles: np.ndarray, n: int, seeds: np.ndarray, layers: int) -> np.ndarray:
    """(m,) bool: elements within ``layers`` element layers of the vertices ``seeds``."""
    on = np.zeros(n, bool)
    on[seeds] = True
    hit = np.zeros(len(triangles), bool)
    for _ in range(layers):
        hit = on[triangles].any(axis=1)
        on[triangles[hit].ravel()] = True
    return hit


def components(tri: np.ndarray, elements: np.ndarray) -> np.ndarray:
    """Labels of the connected (through vertices) components of ``elements``, ordered by their
    lowest element index."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    t = tri[elements]
    m = len(elements)
    rows = np.repeat(np.arange(m), 3)
    n = int(t.max()) + 1
    a = coo_matrix((np.ones(3 * m), (rows, t.ravel())), shape=(m, n)).tocsr()
    adj = a @ a.T
    _, lab = connected_components(adj, directed=False)
    return lab
