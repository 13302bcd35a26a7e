"""Every mesh is validated before it is returned or written (docs/method.md, "Validity").

The check itself (:meth:`Mesh.validate`) is tested on hand-broken meshes; the pipeline must
apply it to the mesh it hands on, whatever step made it last.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from meshviz.core.errors import MeshingError
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, h_min=8000.0,
                                                                 h_star=8000.0, h_max=30000.0))


def _turned(mesh):
    t = mesh.triangles.copy()
    t[0] = t[0, [0, 2, 1]]  # one triangle clockwise: negative area
    return dataclasses.replace(mesh, triangles=t)


def _doubled(mesh):
    return dataclasses.replace(mesh, triangles=np.vstack([mesh.triangles, mesh.triangles[:1]]))


def _orphan(mesh):
    return dataclasses.replace(mesh, points=np.vstack([mesh.points, [[0.0, 0.0]]]),
                               lonlat=np.vstack([mesh.lonlat, [[0.0, 0.0]]]))


def _untagged(mesh):
    return dataclasses.replace(mesh, boundary_edges=mesh.boundary_edges[1:],
                               boundary_tags=mesh.boundary_tags[1:])


@pytest.mark.parametrize("breaks, match", [(_turned, "inverted"), (_doubled, "non-conforming"),
                                           (_orphan, "no triangle"), (_untagged, "boundary")])
def test_validate_names_what_is_broken(island_mesh, breaks, match):
    mesh, _ = island_mesh
    mesh.validate()
    with pytest.raises(MeshingError, match=match):
        breaks(mesh).validate()


def test_an_invalid_optimised_mesh_is_not_handed_on(synthetic_bathymetry, monkeypatch):
    from meshviz.core import pipeline

    real = pipeline.iter_optimise

    def broken(mesh, metric, projector, t0=None):
        out, info = yield from real(mesh, metric, projector, t0)
        return _turned(out), info

    monkeypatch.setattr(pipeline, "iter_optimise", broken)
    with pytest.raises(MeshingError):
        drain(iter_run(prepare(synthetic_bathymetry, PARAMS), PARAMS))


def test_an_invalid_merged_tiled_mesh_is_not_handed_on(synthetic_bathymetry, monkeypatch):
    """A tiled run's merged arrays go through the same validity check as one sea's."""
    import dataclasses as dc

    from meshviz.core.meshing.tiling import TilingParams
    from meshviz.core.meshing.tiling import run as tiling_run

    real = tiling_run.iter_tiled

    def broken(*args, **kwargs):
        out = yield from real(*args, **kwargs)
        # a hole: the boundary no longer matches
        return dc.replace(out, mesh=dc.replace(out.mesh, triangles=out.mesh.triangles[1:]))

    monkeypatch.setattr(tiling_run, "iter_tiled", broken)
    with pytest.raises(MeshingError, match="boundary"):
        drain(iter_run(prepare(synthetic_bathymetry, PARAMS), PARAMS, tiling=TilingParams(tiles=2, workers=1)))
