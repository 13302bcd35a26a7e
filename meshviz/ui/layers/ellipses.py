"""Metric ellipses {x : (x−v)ᵀM(x−v) = 1/4} (Fig. 5), refreshed for the view after every pan or zoom.

With a mesh: at the newest mesh's vertices, in the metric the mesh was made with, red where an
edge is shorter than 1/√2 in that metric (:mod:`meshviz.ui.model.ellipse_rings`). Before a mesh: on a
decimated grid of the current metric. At most about one ellipse per 12 × 12 pixels of the view
is drawn (those in view first), so the layer stays cheap to pan whatever the mesh size; the
selection and outlines are computed by a worker.
"""

from __future__ import annotations

import numpy as np

from .. import KM
from ..model.ellipse_rings import N_POINTS, ellipse_outlines, overlapping_vertices, select
from .base import ELLIPSE_COLOUR, OVERLAP_COLOUR, Z_TOP, Layer, rgba
from .cells import _cells_actor

#: Pixels per ellipse (side of the square of view each one is given), and the bounds of the count.
PIXELS_PER_ELLIPSE = 12
LIMITS = (300, 8000)


def ellipse_limit(view_pixels) -> int:
    w, h = view_pixels
    return int(np.clip(w * h / PIXELS_PER_ELLIPSE**2, *LIMITS))


def _ellipses_job(post, result, prepared, metric, view_box_m, limit, key):
    if result is not None:
        pts = result.mesh.points
        idx = select(pts, limit, view_box_m)
        centres = pts[idx]
        # the metric the mesh was made with: the paper's, or with the tides on paper ∩ tidal
        made_with = getattr(result, "mesher_metric", None) or result.metric
        q = getattr(result, "quality_mesher", None) or result.quality
        tensor = made_with.tensor_at(centres)
        flag = overlapping_vertices(len(pts), q.edges, q.lengths)[idx]
    else:
        g = prepared.grid
        ny, nx = g.shape
        mask = prepared.sea_mask
        if view_box_m is not None:
            x0, x1, y0, y1 = view_box_m
            ii = (g.x >= x0) & (g.x <= x1)
            jj = (g.y >= y0) & (g.y <= y1)
            mask = mask & jj[:, None] & ii[None, :]
        step = max(1, int(np.ceil(np.sqrt(max(mask.sum(), 1) / limit))))
        jj, ii = np.meshgrid(np.arange(0, ny, step), np.arange(0, nx, step), indexing="ij")
        keep = mask[jj, ii]
        centres = np.column_stack([g.x[ii[keep]], g.y[jj[keep]]])
        tensor = metric.on_grid.tensor[jj[keep], ii[keep]]
        flag = np.zeros(len(centres), bool)
    outline = ellipse_outlines(centres, tensor, N_POINTS)  # (k, n, 2) metres
    k = len(outline)
    points = np.column_stack([outline.reshape(-1, 2) * KM, np.zeros(k * N_POINTS)])
    i = np.arange(k * N_POINTS).reshape(k, N_POINTS)
    segs = np.stack([i, np.roll(i, -1, axis=1)], axis=-1).reshape(-1, 2)
    colours = np.where(np.repeat(flag, N_POINTS)[:, None], rgba(OVERLAP_COLOUR), rgba(ELLIPSE_COLOUR))
    return key, points, segs, colours, k, int(flag.sum())


class EllipsesLayer(Layer):
    """Metric ellipses at mesh vertices (or a decimated grid); see the module docstring."""

    name = "ellipses"
    label = "metric ellipses"
    has_cmap = False
    dims_when_stale = True

    def __init__(self, plotter):
        super().__init__(plotter)
        self.key = None
        self.n_drawn = 0
        self.n_overlap = 0
        self.points = None

    def job(self, scene):
        r = scene.result
        if r is None and scene.metric is None:
            return None
        vb = scene.view_box
        vb_m = None if vb is None else tuple(v / KM for v in vb)
        limit = ellipse_limit(scene.view_pixels)
        key = (r if r is not None else scene.metric, vb, limit)
        if self.key is not None and self.key[0] is key[0] and self.key[1:] == key[1:]:
            return None
        return _ellipses_job, (r, scene.prepared, scene.metric, vb_m, limit, key)

    def apply(self, output):
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints

        key, points, segs, colours, k, n_overlap = output
        self.close()
        self.key, self.n_drawn, self.n_overlap, self.points = key, k, n_overlap, points
        vp = vtkPoints()
        vp.SetData(numpy_to_vtk(points, deep=False))
        actor = _cells_actor(vp, segs, colours, None, 1.0, Z_TOP - 0.05)
        actor._keep.append(points)
        self._add(actor)

    def scalars(self):
        return self.points
