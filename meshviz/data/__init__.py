"""Data files shipped inside the package (found with :mod:`importlib.resources`).

``etopo5_nw_europe.nc``: the ETOPO-5 cut of the paper's domain, the default bathymetry; its
provenance, licence (public domain) and the script that cut it are in ``assets/`` of the source
tree and the sdist.
"""
