"""What a run writes: the mesh and the node and face data of a finished run, decided once.

``meshviz mesh`` (every format of ``--format``) and the explorer's File > Export both write
:func:`run_outputs` of a :class:`~meshviz.core.pipeline.RunResult`, so a file holds the same
arrays and boundary segments whoever asks for it.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from meshviz.core.mesh import Mesh

#: The model formats' smallest depth, m (``--min-output-depth``): ADCIRC without wetting and
#: drying needs every depth positive and its users floor the grid at about a metre; SCHISM
#: reads any depth but dries cells shallower than its h0 (1 cm by default).
MIN_OUTPUT_DEPTH = 1.0


@dataclass(frozen=True, eq=False)
class Outputs:
    """The arrays written with a run's mesh (the arguments of :func:`meshviz.core.io.write_mesh`).

    Attributes
    ----------
    mesh : Mesh
        The mesh, its boundary edges labelled by segment (coast, open-west, ...).
    node_data : dict of str to ndarray
        ``metric`` (n, 3) [m11, m12, m22] m⁻² (eq. 2), ``depth`` (n,) m positive down,
        ``h_par``, ``h_perp`` (n,) m (eqs 6, 7), float32; ``bathymetry_source`` (n,) int when the
        run had several bathymetries.
    face_data : dict of str to ndarray
        ``beta`` (m,) float32, the shape gauge against the paper's metric (eq. 8).
    attrs : dict
        ``{"global": {...}, name: {...}}`` (:mod:`meshviz.core.io.payload`).
    """

    mesh: Mesh
    node_data: dict = field(default_factory=dict)
    face_data: dict = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)

    def write(self, path: str | os.PathLike, fmt: str | None = None,
              min_depth: float | None = MIN_OUTPUT_DEPTH) -> Path:
        """Write one file (format by ``fmt`` or by the name of ``path``); WriteError on failure."""
        from meshviz.core.io import write_mesh

        return write_mesh(path, self.mesh, node_data=self.node_data, face_data=self.face_data,
                          attrs=self.attrs, fmt=fmt, min_depth=min_depth or None)


def run_outputs(result) -> Outputs:
    """The :class:`Outputs` of a finished run (a :class:`~meshviz.core.pipeline.RunResult`).

    The metric is sampled once at the vertices. Derived fields are float32: 7 significant
    digits, far below their own accuracy (depths from whole-metre ETOPO-5), at half the bytes;
    coordinates stay float64 and bit-exact.
    """
    from meshviz.core.gauges.report import meshviz_version, plain

    mesh = result.mesh
    sample = result.metric.at(mesh.points)
    node_data = {
        "metric": np.asarray(sample.tensor, np.float32),
        "depth": np.asarray(sample.depth, np.float32),
        "h_par": np.asarray(sample.h_par, np.float32),
        "h_perp": np.asarray(sample.h_perp, np.float32),
    }
    face_data = {"beta": np.asarray(result.quality.beta, np.float32)}
    attrs: dict[str, Any] = {
        "global": {
            "title": "meshviz anisotropic mesh (Legrand et al. 2007)",
            "source": f"meshviz {meshviz_version()}",
            "bathymetry": str(result.prepared.bathymetry.source),
            "parameters": json.dumps(plain(result.params.to_dict())),
        },
    }
    mosaic = result.prepared.mosaic
    if mosaic is not None and len(mosaic.sources) > 1:
        # which source each vertex's depth came from, for `meshviz info` and GIS viewers
        from meshviz.core.inputs.mosaic import vertex_sources

        node_data["bathymetry_source"], table = vertex_sources(mosaic, mesh.lonlat)
        attrs["global"]["bathymetry_sources"] = json.dumps(plain(table), ensure_ascii=False)
        attrs["bathymetry_source"] = {"long_name": "bathymetry source with the most weight "
                                                   "(1 = the first --bathymetry)"}
    return Outputs(mesh, node_data, face_data, attrs)
