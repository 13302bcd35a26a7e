"""The ``tides`` layer: M2 current ellipses.

The layer draws the constituent's current ellipses from the prepared tidal field on a
decimated grid, scaled so the largest fits one grid step, coloured by the semi-major axis
(m/s). The combined metric's ellipses are the ``ellipses`` layer, which draws whatever metric
is live (bathymetric ∩ tidal when tides are loaded). The tide panel and opening a tidal file
are :mod:`meshviz.ui.controllers.tidepanel`.
"""

from __future__ import annotations

import numpy as np

from .. import KM
from ..model.ellipse_rings import N_POINTS
from ..model.raster import map_colours
from ..widgets import colormaps
from .base import Layer, Legend
from .cells import _cells_actor

Z_TIDES = 0.25


class TidesLayer(Layer):
    """The ``tides`` layer: M2 current ellipses on a decimated grid (GUI thread: ~1 500 outlines)."""

    has_legend = True

    name = "tides"
    label = "M2 major (m/s)"
    default_cmap = "plasma"
    has_cmap = True
    target = 1_500  #: ellipses drawn over the sea

    def __init__(self, plotter):
        super().__init__(plotter)
        self.speed = None
        self.clim = None
        self._of = None

    def update(self, scene) -> None:
        field = getattr(scene.prepared, "tides", None)
        key = (scene.prepared, field, self.cmap)
        if self._of is not None and all(a is b for a, b in zip(self._of, key)):
            return
        self._of = key
        self.close()
        self.speed = None
        if field is None:
            return
        field = field[1]
        g = scene.prepared.grid
        sea = scene.prepared.sea_mask & field.valid
        step = max(1, int(np.sqrt(max(sea.sum(), 1) / self.target)))
        jj, ii = np.meshgrid(np.arange(0, g.shape[0], step), np.arange(0, g.shape[1], step), indexing="ij")
        keep = sea[jj, ii]
        jj, ii = jj[keep], ii[keep]
        if not len(jj):
            return
        major = field.major[jj, ii]
        scale = 0.5 * step * g.dx / max(float(np.percentile(major, 98)), 1e-9)  # m per (m/s)
        # true east/north ellipses carried into the projection by the grid's Jacobian
        off = field.outlines(g.jac, jj, ii, scale, N_POINTS)
        x = g.x[ii][:, None] + off[..., 0]
        y = g.y[jj][:, None] + off[..., 1]
        k = len(jj)
        pts = np.column_stack([x.ravel() * KM, y.ravel() * KM, np.zeros(k * N_POINTS)])
        i = np.arange(k * N_POINTS).reshape(k, N_POINTS)
        segs = np.stack([i, np.roll(i, -1, axis=1)], axis=-1).reshape(-1, 2)
        self.clim = (0.0, float(max(major.max(), 1e-9)))
        colours = map_colours(np.repeat(major, N_POINTS), colormaps.table(self.cmap), self.clim)
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints

        vp = vtkPoints()
        vp.SetData(numpy_to_vtk(pts, deep=False))
        actor = _cells_actor(vp, segs, colours, None, 2.0, Z_TIDES)
        actor._keep.append(pts)
        self._add(actor)
        self.speed = major

    def set_cmap(self, name: str) -> None:
        super().set_cmap(name)  # redrawn with it by the next update

    def legend(self):
        if not (self.visible and self.actors and self.clim):
            return None
        return Legend(self.label, self.cmap, self.clim, False, "{:.2f}")

    def scalars(self):
        return self.speed
