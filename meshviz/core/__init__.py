"""The pure core: numpy / scipy / netCDF4 / pyproj / shapely / contourpy / mmgpy — never Qt or VTK.

Typical use::

    from meshviz.core import load, default_asset_path, COARSE, run
    result = run(load(default_asset_path()), COARSE)
    result.mesh, result.quality.summary()
"""

from .bathymetry import Bathymetry, default_asset_path, load
from .errors import MeshvizError
from .mesh import Mesh
from .params import COARSE, FINE, PRESETS, TABLE1, DomainParams, MesherParams, MetricParams, Params
from .pipeline import Prepared, RunResult, iter_run, prepare, run

__all__ = [
    "Bathymetry", "load", "default_asset_path", "MeshvizError", "Mesh", "COARSE", "FINE", "PRESETS",
    "TABLE1", "DomainParams", "MesherParams", "MetricParams", "Params", "Prepared", "RunResult",
    "iter_run", "prepare", "run",
]
