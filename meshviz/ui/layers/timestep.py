"""The ``cfl`` layer: the time step each element allows (issue 19), the limiting ones outlined.

Triangles are coloured by Δt_e = L_e / √(g D_e) (:mod:`meshviz.core.gauges.cfl`: L_e the shortest
edge in true metres, D_e the deepest vertex) on a log colour map whose range, in whole decades,
runs from the smallest dt_max to the largest 99th percentile of the pieces shown (one range for
them all, so a region and the dimmed mesh around it read alike). The elements with
Δt_e ≤ 1.2 × dt_max (:data:`meshviz.core.gauges.cfl.NEAR_LIMIT`) are outlined in cyan: the ones that set
an explicit model's time step. Their outline is geometry whatever the level of detail of the
faces (a few hundred to a few thousand triangles), computed with the faces' plan on a worker.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.raster import map_colours
from ..widgets import colormaps
from .base import DIM, Z_LINES, Legend
from .cells import CellsLayer, _cells_actor, _lod_job

#: Colour of the limiting elements' outline (cyan: apart from every colour of ``magma``).
OUTLINE_COLOUR = (0.0, 0.9, 1.0)


def decade_range(pieces) -> tuple[float, float] | None:
    """(lo, hi) s: whole decades around the smallest dt_max and the largest 99th percentile of
    Δt_e of the pieces' geometries (at least one decade apart); None when none has Δt_e."""
    lows = [p.geometry.dt_max for p in pieces if getattr(p.geometry, "dt_max", None)]
    highs = [p.geometry.dt_p99 for p in pieces if getattr(p.geometry, "dt_p99", None)]
    if not lows:
        return None
    lo = 10.0 ** math.floor(math.log10(min(lows)))
    hi = 10.0 ** math.ceil(math.log10(max(highs)))
    return lo, max(hi, 10.0 * lo)


def outline_edges(piece) -> np.ndarray:
    """(3k, 2) int64 vertex pairs: the edges of the piece's limiting elements that it draws
    (a dimmed piece leaves out the cells under the region meshed at other parameters)."""
    g = piece.geometry
    lim = g.cfl_limiting if g.cfl_limiting is not None else np.zeros(0, np.int64)
    if piece.keep is not None:
        lim = lim[piece.keep["triangles"][lim]]
    tri = g.triangles[lim]
    return np.ascontiguousarray(tri[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), np.int64)


def _cfl_job(post, lod_args, pieces):
    key, plans = _lod_job(post, *lod_args)
    return key, plans, [outline_edges(p) for p in pieces]


class CflLayer(CellsLayer):
    """Triangles coloured by Δt_e, s (log), the elements within 1.2 × dt_max outlined."""

    name = "cfl"
    label = "time step dt_e, s (Courant 1)"
    default_cmap = "magma"
    has_legend = True
    kind = "triangles"
    z = Z_LINES - 0.05  # above the faces of the other mesh layers, below the wireframe
    outline_width = 2.0

    def __init__(self, plotter):
        super().__init__(plotter)
        self.clim: tuple[float, float] | None = None
        #: Elements outlined now, over all pieces (tests, the status of the layer).
        self.outlined = 0

    def cell_colours(self, geometry):
        values, table, clim = geometry.dt, colormaps.table(self.cmap), self.clim
        if values is None or clim is None:  # a tile of a running job: no depths measured
            return lambda cells: np.zeros((len(cells), 4), np.uint8)

        def colours(cells):
            v = values[cells]
            # dry elements (Δt_e = +inf) are left transparent, as a missing value
            return map_colours(np.where(np.isfinite(v), v, np.nan), table, clim, log=True)
        return colours

    def job(self, scene):
        self.clim = decade_range(scene.pieces)
        if not scene.pieces:
            self.outlined = 0
        job = super().job(scene)
        if job is None:
            return None
        _, args = job
        return _cfl_job, (args, tuple(scene.pieces))

    def apply(self, output) -> None:
        key, plans, outlines = output
        super().apply((key, plans))
        self.outlined = 0
        for piece, edges in zip(key[:-2], outlines):
            if len(edges):
                self._add(_cells_actor(piece.geometry.vtk_points(), edges, None, OUTLINE_COLOUR,
                                       self.outline_width, Z_LINES + 0.02), DIM if piece.dim else 1.0)
                self.outlined += len(edges) // 3

    def legend(self):
        if not (self.visible and self.actors) or self.clim is None:
            return None
        return Legend("dt_e, s (CFL 1)", self.cmap, self.clim, True, "{:g}")
