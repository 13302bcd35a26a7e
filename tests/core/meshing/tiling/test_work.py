"""What a worker runs (meshviz.core.meshing.tiling.work): a region of a finished mesh remeshed
with its boundary required comes back with the same boundary vertices (to MMG2D's round-off)
and the same area; the sub-grid metric a task carries samples as the whole metric does."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.mesh import signed_areas
from meshviz.core.meshing.submesh import edge_keys, sub_mesh
from meshviz.core.meshing.tiling.work import _sub_metric, remesh_region
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=8000.0, h_star=8000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def run(synthetic_bathymetry):
    prepared = prepare(synthetic_bathymetry, PARAMS)
    return drain(iter_run(prepared, PARAMS))


def test_a_region_is_remeshed_inside_its_own_boundary(run):
    m = run.mesh
    c = m.points[m.triangles].mean(axis=1)
    west = np.flatnonzero(c[:, 0] < np.median(c[:, 0]))
    bkeys = dict(zip(edge_keys(m.boundary_edges, m.n_vertices).tolist(), m.boundary_tags.tolist()))
    lp, lt, le, ltag, ids = sub_mesh(m.points, m.triangles, bkeys, west)
    metric = _sub_metric(run.metric, lp)
    # a halved size asks MMG2D to change the region: it must do so inside the boundary
    params = dataclasses.replace(PARAMS.mesher, max_passes=1, move_coast=False)
    res = remesh_region({"points": lp, "triangles": lt, "edges": le, "tags": ltag,
                         "metric": metric, "params": params})
    bnd_in = lp[np.unique(le)]
    bnd_out = res["points"][np.unique(res["edges"])]
    assert len(bnd_out) == len(bnd_in)
    d = np.abs(np.sort(bnd_out.view("f8,f8"), axis=0).view(float) - np.sort(bnd_in.view("f8,f8"), axis=0).view(float))
    assert d.max() < 1e-6
    area_in = signed_areas(*(lp[lt[:, k]] for k in range(3))).sum()
    area_out = signed_areas(*(res["points"][res["triangles"][:, k]] for k in range(3)))
    assert (area_out > 0).all() and area_out.sum() == pytest.approx(area_in, rel=1e-9)
    assert res["seconds"] > 0 and len(res["passes"]) >= 1


def test_the_sub_grid_metric_samples_as_the_whole(run):
    m = run.mesh
    pts = m.points[m.points[:, 0] < np.median(m.points[:, 0])]
    sub = _sub_metric(run.metric, pts)
    assert sub.grid.shape[1] < run.metric.grid.shape[1]
    np.testing.assert_allclose(sub.tensor_at(pts), run.metric.tensor_at(pts), rtol=1e-12)
