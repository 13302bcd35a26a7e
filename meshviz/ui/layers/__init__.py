"""Map layers: one adapter class per layer, owning its VTK actors (see :mod:`.base`).

Layer names (``--layers``): bathymetry, lengthscale, hpar, hperp, anisotropy, ellipses, mesh,
beta, gamma, hc (HC_e / s, eq. 4), cfl (Δt_e at Courant 1, :mod:`.timestep`), boundary, tides (M2
current ellipses, :mod:`.currents`), graticule. Data are in
display kilometres (projected metres × 1e-3).
"""

from __future__ import annotations

from .base import COAST_COLOUR, DIM, LAND_GREY, NODATA_COLOUR, OPEN_COLOUR, Layer, Legend, Scene  # noqa: F401
from .cells import BetaLayer, BoundaryLayer, CellsLayer, GammaLayer, HcLayer, MeshLayer  # noqa: F401
from .currents import TidesLayer
from .ellipses import EllipsesLayer
from .fields import AnisotropyLayer, BathymetryLayer, GridLayer, HparLayer, HperpLayer, LengthscaleLayer  # noqa: F401
from .graticule import GraticuleLayer
from .timestep import CflLayer

LAYER_CLASSES = {c.name: c for c in (BathymetryLayer, LengthscaleLayer, HparLayer, HperpLayer,
                                     AnisotropyLayer, EllipsesLayer, MeshLayer, BetaLayer,
                                     GammaLayer, HcLayer, CflLayer, BoundaryLayer, TidesLayer,
                                     GraticuleLayer)}
LAYER_NAMES = tuple(LAYER_CLASSES)
GRID_LAYERS = ("bathymetry", "lengthscale", "hpar", "hperp", "anisotropy")
MESH_LAYERS = ("mesh", "beta", "gamma", "hc", "cfl", "ellipses")


def create_layers(plotter) -> dict[str, Layer]:
    return {name: LAYER_CLASSES[name](plotter) for name in LAYER_NAMES}
