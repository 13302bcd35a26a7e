"""The pure core: numpy / scipy / netCDF4 / pyproj / shapely / contourpy / mmgpy — never Qt or VTK.

Typical use::

    from meshviz.core import load, default_asset_path, COARSE, run
    result = run(load(default_asset_path()), COARSE)
    result.mesh, result.quality.summary()

The names below are resolved on first use (PEP 562), so that importing a light module such as
``meshviz.core.errors`` (``meshviz --version``, ``--help``, the argument checks) does not load
the pipeline's libraries (scipy, netCDF4, mmgpy: about a second).
"""

from importlib import import_module

#: public name → the module that defines it
_EXPORTS = {
    "Bathymetry": "inputs.bathymetry", "load": "inputs.bathymetry",
    "default_asset_path": "inputs.bathymetry",
    "MeshvizError": "errors", "Mesh": "mesh",
    "COARSE": "params", "FINE": "params", "PRESETS": "params", "TABLE1": "params",
    "DomainParams": "params", "MesherParams": "params", "MetricParams": "params", "Params": "params",
    "Prepared": "pipeline", "RunResult": "pipeline", "iter_run": "pipeline", "prepare": "pipeline",
    "run": "pipeline", "iter_warm": "remesh",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value  # resolved once
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
