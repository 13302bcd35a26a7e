"""Round 1's tiles (meshviz.core.meshing.tiling.tiles) on the synthetic sea: the tiles cover the
sea exactly and cut ends are snapped to the nearer vertex of the boundary edge they cross
(how a cut span is divided is checked in test_tiling.py). References: shapely areas and the
boxes' own sides."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import shapely

from meshviz.core.mesh import INTERFACE
from meshviz.core.meshing.boundary import discretise
from meshviz.core.meshing.tiling.tiles import layout
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def laid(synthetic_bathymetry):
    prepared = prepare(synthetic_bathymetry, PARAMS)
    metric = prepared.metric(PARAMS.metric)
    bnd = discretise(prepared.domain(PARAMS.metric), metric, PARAMS.mesher.hausdorff)
    return bnd, metric, layout(bnd, metric, 4)


def test_the_tiles_cover_the_sea_once(laid):
    bnd, metric, lay = laid
    faces = [shapely.Polygon(lay.points[f[0]], [lay.points[r] for r in f[1:]])
             for tile in lay.tiles for f in tile]
    assert len(lay.tiles) == 4 and all(lay.tiles)
    sea = bnd.polygon()
    assert sum(f.area for f in faces) == pytest.approx(sea.area, rel=1e-9)
    assert shapely.union_all(faces).symmetric_difference(sea).area < 1e-6 * sea.area
    # each tile's work is the density integral over the grid nodes in the sea and its box
    g = metric.grid
    X, Y = np.meshgrid(g.x, g.y)
    wet = shapely.contains_xy(sea, X, Y)
    dens = metric.density_on_grid()
    for (x0, x1, y0, y1), work in zip(lay.boxes, lay.predicted):
        inbox = wet & (X >= x0) & (X < x1) & (Y >= y0) & (Y < y1)
        assert work == pytest.approx(dens[inbox].sum(), rel=1e-9)
    assert lay.predicted.sum() == pytest.approx(dens[wet].sum(), rel=1e-9)
    # each face lies in its tile's box
    for tile, (x0, x1, y0, y1) in zip(lay.tiles, lay.boxes):
        for f in tile:
            c = shapely.Polygon(lay.points[f[0]]).representative_point()
            assert x0 <= c.x < x1 and y0 <= c.y < y1


def test_cut_ends_are_snapped_to_the_nearer_vertex_of_the_crossed_edge(laid):
    """Every cut lies on a side of the tile boxes. A cut end on the boundary is one of the two
    vertices of the boundary edge the side crosses, the nearer one to the crossing."""
    bnd, _, lay = laid
    n = len(bnd.points)
    x0 = min(b[0] for b in lay.boxes)
    x1 = max(b[1] for b in lay.boxes)
    y0 = min(b[2] for b in lay.boxes)
    y1 = max(b[3] for b in lay.boxes)
    xs = {b[k] for b in lay.boxes for k in (0, 1)} - {x0, x1}
    ys = {b[k] for b in lay.boxes for k in (2, 3)} - {y0, y1}
    cut = lay.edges[lay.tags == INTERFACE]
    outer = lay.edges[lay.tags != INTERFACE]
    ends = sorted({int(v) for v in cut.ravel() if v < n})
    assert len(ends) >= 4 and lay.snapped == len(ends)
    p = lay.points
    checked = 0
    for v in ends:
        best = None  # (distance of v to the crossing, fraction along the edge)
        for a, b in outer[(outer == v).any(axis=1)]:
            u = b if a == v else a
            for axis, values in ((0, xs), (1, ys)):
                for c in values:
                    if (p[v, axis] - c) * (p[u, axis] - c) <= 0 and p[v, axis] != p[u, axis]:
                        t = (c - p[v, axis]) / (p[u, axis] - p[v, axis])
                        if best is None or abs(t) < abs(best):
                            best = t
        if best is not None:
            assert 0.0 <= best <= 0.5 + 1e-9, (v, best)
            checked += 1
    assert checked >= len(ends) - 1
