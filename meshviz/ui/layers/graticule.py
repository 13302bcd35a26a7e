"""The lon/lat graticule lines (labels are painted on the four sides of the map by
:mod:`meshviz.ui.widgets.mapframe`); the spacing follows the view (:func:`meshviz.ui.model.lonlatlines.view_steps`)."""

from __future__ import annotations

import numpy as np

from meshviz.core.geo.projection import xy_box_to_lonlat

from .. import KM
from ..model import lonlatlines as gr
from .base import Z_TOP, Layer
from .cells import _cells_actor

GRATICULE_COLOUR = (0.35, 0.35, 0.35)


class GraticuleLayer(Layer):
    """Meridians and parallels over the view grown by one view on every side, recomputed when a
    zoom changes the step or a pan leaves them (GUI thread: a few hundred projected points)."""

    name = "graticule"
    label = "lon/lat graticule"
    has_cmap = False
    default_visible = True

    def __init__(self, plotter):
        super().__init__(plotter)
        self.lines: list[gr.GraticuleLine] = []
        self.step = None
        self.covered = None  # lon/lat box the lines span
        self._prepared = None

    def update(self, scene):
        if scene.prepared is None or scene.view_box is None:
            return
        proj = scene.prepared.projector
        vb_m = tuple(v / KM for v in scene.view_box)
        w, e, s, n = xy_box_to_lonlat(proj, vb_m)
        step = gr.view_steps(proj, vb_m, scene.view_pixels)
        c = self.covered
        inside = c is not None and c[0] <= w and e <= c[1] and c[2] <= s and n <= c[3]
        if step == self.step and inside and self._prepared is scene.prepared and self.actors:
            return
        # the view grown by a view each way: lines cross the whole view, to its labelled edges
        dw, dn = e - w, n - s
        box = (max(-180.0, w - dw), min(180.0, e + dw), max(-89.0, s - dn), min(89.0, n + dn))
        self.lines = gr.lines(proj, box, step) if box[1] > box[0] and box[3] > box[2] else []
        self.step, self.covered, self._prepared = step, box, scene.prepared
        self.close()
        if not self.lines:
            return
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints

        xy = np.concatenate([g.xy for g in self.lines]) * KM
        pts = np.column_stack([xy, np.zeros(len(xy))])
        segs, off = [], 0
        for g in self.lines:
            i = np.arange(off, off + len(g.xy) - 1)
            segs.append(np.column_stack([i, i + 1]))
            off += len(g.xy)
        vp = vtkPoints()
        vp.SetData(numpy_to_vtk(pts, deep=False))
        actor = _cells_actor(vp, np.concatenate(segs), None, GRATICULE_COLOUR, 1.0, Z_TOP + 0.02)
        actor._keep.append(pts)
        self._add(actor)

    def labels(self, view_box_km) -> list[tuple[str, float, str]]:
        """Edge labels of the lines for the visible box (km)."""
        if not (self.visible and self.lines) or view_box_km is None:
            return []
        return gr.edge_labels(self.lines, tuple(v / KM for v in view_box_km))
