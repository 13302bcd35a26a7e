"""Meshes the modellers' readers read: the small island sea, and a real mesh of the Hebrides
(the bundled ETOPO-5 over 7°W–4°W, 55.5°N–57.5°N with Table 1's coarse parameters: six open
strings on three sides of the bbox, four islands), each written in every format once."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.core.io import FORMATS
from meshviz.core.mesh import OPEN
from meshviz.core.outputs import MIN_OUTPUT_DEPTH, Outputs
from tests.conftest import make_island_mesh

#: The real sea's bbox, degrees W E S N.
HEBRIDES = (-7.0, -4.0, 55.5, 57.5)


def _written(directory, outputs: Outputs):
    """Every format of ``outputs`` written into ``directory``: a namespace with the mesh, its
    model depths (floored at MIN_OUTPUT_DEPTH), the report's segment table and ``path(name)``."""
    from meshviz.core.geo.segments import segment_table

    for f in FORMATS.values():
        if f.name != "msh-bin":
            outputs.write(directory / f.filename, fmt=f.name)
    mesh = outputs.mesh
    depth = np.asarray(outputs.node_data["depth"], np.float64)
    return SimpleNamespace(mesh=mesh, depth=depth, model_depth=np.maximum(depth, MIN_OUTPUT_DEPTH),
                           segments=segment_table(mesh), dir=directory,
                           path=lambda name: directory / FORMATS[name].filename)


@pytest.fixture(scope="session")
def island(tmp_path_factory):
    mesh, depth = make_island_mesh()
    return _written(tmp_path_factory.mktemp("island"),
                    Outputs(mesh, {"depth": depth.astype(np.float32)}))


@pytest.fixture(scope="session")
def hebrides(tmp_path_factory):
    """A real run (about 2 s): the pipeline on the bundled bathymetry, written as
    ``meshviz mesh`` writes it (:func:`meshviz.core.outputs.run_outputs`)."""
    from meshviz.core.inputs.bathymetry import default_asset_path
    from meshviz.core.inputs.mosaic import build_mosaic, load_sources
    from meshviz.core.outputs import run_outputs
    from meshviz.core.params import COARSE
    from meshviz.core.pipeline import run

    result = run(build_mosaic(load_sources([default_asset_path()], HEBRIDES, None, None), None),
                 COARSE)
    return _written(tmp_path_factory.mktemp("hebrides"), run_outputs(result))


@pytest.fixture(params=["island", "hebrides"])
def written(request):
    return request.getfixturevalue(request.param)


def edge_set(pairs) -> set:
    """Undirected edges as a set of sorted tuples."""
    return {tuple(sorted(map(int, e))) for e in pairs}


def string_edges(strings, closed=()) -> set:
    """The edges between consecutive nodes of each string (0-based); ``closed[i]``: string i
    also joins its last node to its first."""
    out = set()
    for i, s in enumerate(strings):
        s = list(map(int, s))
        if i < len(closed) and closed[i] and s[0] != s[-1]:
            s.append(s[0])
        out |= edge_set(zip(s[:-1], s[1:]))
    return out


def open_edges(mesh) -> set:
    return edge_set(mesh.boundary_edges[mesh.boundary_tags == OPEN])


def land_edges(mesh) -> set:
    return edge_set(mesh.boundary_edges[mesh.boundary_tags != OPEN])
