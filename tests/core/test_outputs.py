"""What a run writes (meshviz.core.outputs.run_outputs): each node field is the one its name
says, checked apart from the metric's own sampling: the depth by a bilinear interpolation of
the grid written here, h∥ and h⊥ from the eigenvalues of the tensor written beside them
(λ = 1/h², eq. 2), β against the run's gauges."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.outputs import run_outputs
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain

#: small: a run of a few seconds on the synthetic sea, its slope resolved (h⊥ < h∥ there)
PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=8000.0, h_star=8000.0, h_max=20000.0))


@pytest.fixture(scope="module")
def run(synthetic_bathymetry):
    result = drain(iter_run(prepare(synthetic_bathymetry, PARAMS), PARAMS))
    return result, run_outputs(result)


def _bilinear(g, xy):
    """Depth (m) at points (n, 2) projected metres from the grid's nodes, written out here."""
    out = np.empty(len(xy))
    for k, (x, y) in enumerate(xy):
        fi, fj = (x - g.x[0]) / g.dx, (y - g.y[0]) / g.dy
        i = min(max(int(np.floor(fi)), 0), len(g.x) - 2)
        j = min(max(int(np.floor(fj)), 0), len(g.y) - 2)
        tx, ty = min(max(fi - i, 0.0), 1.0), min(max(fj - j, 0.0), 1.0)
        d = g.depth
        out[k] = ((1 - tx) * (1 - ty) * d[j, i] + tx * (1 - ty) * d[j, i + 1]
                  + (1 - tx) * ty * d[j + 1, i] + tx * ty * d[j + 1, i + 1])
    return out


def test_the_depth_is_the_grids_at_each_vertex(run):
    result, out = run
    depth = out.node_data["depth"]
    assert depth.dtype == np.float32 and depth.shape == (result.mesh.n_vertices,)
    expect = _bilinear(result.prepared.grid, result.mesh.points)
    np.testing.assert_allclose(depth, expect, rtol=1e-5, atol=1e-3)
    assert depth.max() > 1000.0  # the ocean is in the mesh: not a length scale or a size


def test_h_par_and_h_perp_are_the_tensors_axes(run):
    result, out = run
    nd = out.node_data
    m = nd["metric"].astype(np.float64)
    tensor = np.stack([np.stack([m[:, 0], m[:, 1]], -1), np.stack([m[:, 1], m[:, 2]], -1)], -2)
    lam = np.linalg.eigvalsh(tensor)  # ascending: the long axis first
    # the tensor is projected (J⁻ᵀ M J⁻¹): its axes are the true sizes over the local scale
    scale = np.sqrt(np.abs(np.linalg.det(result.prepared.grid.sample(result.mesh.points)[2])))
    h_long, h_short = 1.0 / np.sqrt(lam[:, 0]) / scale, 1.0 / np.sqrt(lam[:, 1]) / scale
    np.testing.assert_allclose(nd["h_par"], h_long, rtol=2e-3)
    np.testing.assert_allclose(nd["h_perp"], h_short, rtol=2e-3)
    assert (nd["h_perp"] < 0.5 * nd["h_par"]).sum() > 10  # the slope: the two differ there
    np.testing.assert_array_equal(out.face_data["beta"], result.quality.beta.astype(np.float32))
