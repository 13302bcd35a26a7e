"""The rounds of a tiled run (meshviz.core.meshing.tiling.run), seen from its progress events.

A tiled run reports every finished tile (stage "tile": its round, points and triangles). From
round 1's tiles alone the test rebuilds the round-1 mesh (tiles joined where their vertices
coincide), finds the round-1 cut vertices (shared by two tiles, not on the sea's boundary) and
measures, by its own graph search (scipy's Dijkstra from a virtual source), the elements
within ``band_layers`` element layers of them. Round 2 remeshes exactly that band: the area of
its pieces must equal the band's.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from meshviz.core.meshing.tiling.plan import TilingParams
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import TileDone, drain

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0))


def _area(points, triangles) -> np.ndarray:
    p = points[triangles]
    u, v = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])


def _joined(tiles):
    """One mesh from tiles (points, triangles): vertices within 1e-6 m of each other are one.
    Returns (points, triangles, number of tiles each vertex belongs to)."""
    pts = np.vstack([p for p, _ in tiles])
    offsets = np.cumsum([0] + [len(p) for p, _ in tiles])
    tri = np.vstack([t + o for (_, t), o in zip(tiles, offsets)])
    pairs = cKDTree(pts).query_pairs(1e-6, output_type="ndarray")
    ids = np.arange(len(pts))
    for a, b in pairs:  # few: the cut vertices
        ids[max(a, b)] = ids[min(a, b)]
    uniq, inv = np.unique(ids, return_inverse=True)
    shared = np.zeros(len(uniq), np.int64)
    np.add.at(shared, inv, 1)
    return pts[uniq], inv[tri], shared


def _layers(points, triangles, seeds, layers):
    """(m,) bool: elements with a vertex at most ``layers − 1`` edges from a seed vertex."""
    n = len(points)
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    src = np.concatenate([e[:, 0], e[:, 1], np.full(len(seeds), n)])
    dst = np.concatenate([e[:, 1], e[:, 0], seeds])
    graph = coo_matrix((np.ones(len(src)), (src, dst)), shape=(n + 1, n + 1)).tocsr()
    graph.data[:] = 1.0
    dist = dijkstra(graph, indices=n, unweighted=True)[:n] - 1.0
    return dist[triangles].min(axis=1) <= layers - 1


@pytest.fixture(scope="module")
def tiled(synthetic_bathymetry):
    prepared = prepare(synthetic_bathymetry, PARAMS)
    events = []
    result = drain(iter_run(prepared, PARAMS, tiling=TilingParams(tiles=3, workers=1, band_layers=3)),
                   events.append)
    tiles = [p for p in events if isinstance(p, TileDone)]
    return result, tiles


def test_round_two_remeshes_the_elements_within_band_layers_of_the_cuts(tiled):
    result, tiles = tiled
    first = [(p.points, p.triangles) for p in tiles if p.round == 1]
    second = [(p.points, p.triangles) for p in tiles if p.round == 2]
    assert len(first) == 3 and second
    pts, tri, shared = _joined(first)
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    edges, count = np.unique(e, axis=0, return_counts=True)
    on_boundary = np.zeros(len(pts), bool)
    on_boundary[edges[count == 1].ravel()] = True
    seeds = np.flatnonzero((shared > 1) & ~on_boundary)
    assert len(seeds) > 20
    band = _layers(pts, tri, seeds, 3)
    remeshed = sum(_area(p, t).sum() for p, t in second)
    assert remeshed == pytest.approx(_area(pts, tri[band]).sum(), rel=1e-9)
    # one layer fewer or more is a different band (the check can tell them apart)
    for other in (2, 4):
        assert abs(_area(pts, tri[_layers(pts, tri, seeds, other)]).sum() / remeshed - 1) > 0.05
    result.mesh.validate()
    assert result.meshed.tiling["cut_vertices_never_free"] == 0
