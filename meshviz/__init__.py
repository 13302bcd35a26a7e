"""meshviz: anisotropic unstructured meshes of shelf seas from bathymetry (Legrand et al. 2007).

The public API comes from :mod:`meshviz.core` only; the GUI lives in :mod:`meshviz.ui`.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("meshviz")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.1.0"
