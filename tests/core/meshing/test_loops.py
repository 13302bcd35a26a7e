"""Boundary loops from unordered edges (meshviz.core.meshing.loops), on hand-made edge sets:
each cycle found once, in order of its smallest vertex and starting there; a pinch vertex
closes one loop and opens another."""

from __future__ import annotations

import numpy as np

from meshviz.core.meshing.loops import boundary_loops


def _cycle(loop, edges):
    """Whether consecutive vertices of ``loop`` (and last → first) are all edges."""
    es = {frozenset(e) for e in np.asarray(edges).tolist()}
    return all(frozenset((a, b)) in es for a, b in zip(loop, np.roll(loop, -1)))


def test_two_rings_in_any_edge_order_and_direction():
    square = [(5, 6), (6, 7), (7, 8), (8, 5)]
    triangle = [(2, 9), (9, 3), (3, 2)]
    rng = np.random.default_rng(1)
    edges = np.array(square + triangle)[rng.permutation(7)]
    flip = rng.random(7) < 0.5
    edges[flip] = edges[flip][:, ::-1]
    loops = boundary_loops(edges)
    assert [lp[0] for lp in loops] == [2, 5]  # in order of their smallest vertex, starting there
    assert [sorted(lp.tolist()) for lp in loops] == [[2, 3, 9], [5, 6, 7, 8]]
    assert all(_cycle(lp, edges) for lp in loops)


def test_a_pinch_vertex_belongs_to_two_loops():
    # two triangles of one tile touching at vertex 0: four boundary edges meet there
    edges = np.array([(0, 1), (1, 2), (2, 0), (0, 3), (3, 4), (4, 0)])
    loops = boundary_loops(edges)
    assert len(loops) == 2 and all(lp[0] == 0 for lp in loops)
    assert sorted(sorted(lp.tolist()) for lp in loops) == [[0, 1, 2], [0, 3, 4]]
    assert sum(len(lp) for lp in loops) == len(edges)  # every edge walked once
