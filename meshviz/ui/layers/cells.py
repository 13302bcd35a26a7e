"""Mesh layers: wireframe, β faces, γ edges and the boundary, with a level of detail.

Each draws every :class:`~meshviz.ui.model.geometry.Piece` of the scene (the full mesh, and a region
meshed at other parameters with the full mesh dimmed around it). How a piece is drawn — its
cells as geometry on the shared points, or one RGBA texture — is planned by a worker
(:func:`meshviz.ui.model.lod.plan`); :meth:`CellsLayer.apply` only wraps the arrays into VTK objects.
"""

from __future__ import annotations

import numpy as np

from ..model.geometry import gauges_of
from ..model.lod import View, plan
from ..model.raster import map_colours
from ..widgets import colormaps
from .base import COAST_COLOUR, DIM, OPEN_COLOUR, Z_FACES, Z_LINES, Z_TOP, Layer, Legend, rgba, same


def _cells_actor(points, cells: np.ndarray, colours, solid, line_width: float, z: float):
    """A vtkActor of ``cells`` (c, 2 or 3) on the shared ``points`` (GUI thread)."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkRenderingCore import vtkActor, vtkPolyDataMapper

    k = cells.shape[1]
    conn = np.ascontiguousarray(cells, np.int64).ravel()
    offsets = np.arange(0, len(conn) + 1, k, dtype=np.int64)
    ca = vtkCellArray()
    ca.SetData(numpy_to_vtkIdTypeArray(offsets, deep=False), numpy_to_vtkIdTypeArray(conn, deep=False))
    poly = vtkPolyData()
    poly.SetPoints(points)
    (poly.SetPolys if k == 3 else poly.SetLines)(ca)
    mapper = vtkPolyDataMapper()
    mapper.SetInputData(poly)
    keep = [conn, offsets]
    if colours is not None:
        col = np.ascontiguousarray(colours, np.uint8)
        arr = numpy_to_vtk(col, deep=False)
        arr.SetName("rgba")
        poly.GetCellData().SetScalars(arr)
        mapper.SetColorModeToDirectScalars()
        mapper.SetScalarModeToUseCellData()
        keep.append(col)
    else:
        mapper.ScalarVisibilityOff()
    actor = vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.LightingOff()
    if solid is not None:
        prop.SetColor(*solid)
    prop.SetLineWidth(line_width)
    actor.SetPosition(0.0, 0.0, z)
    actor._keep = keep  # numpy buffers the VTK arrays point into
    return actor


def _image_actor(image: np.ndarray, box, z: float):
    """A vtkImageActor showing an (h, w, 4) RGBA image over ``box`` km (GUI thread)."""
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkRenderingCore import vtkImageActor

    h, w = image.shape[:2]
    x0, x1, y0, y1 = box
    dx, dy = (x1 - x0) / w, (y1 - y0) / h
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    img.SetSpacing(dx, dy, 1.0)
    img.SetOrigin(x0 + dx / 2, y0 + dy / 2, z)
    flat = np.ascontiguousarray(image.reshape(-1, 4))
    arr = numpy_to_vtk(flat, deep=False)
    arr.SetName("rgba")
    img.GetPointData().SetScalars(arr)
    actor = vtkImageActor()
    actor.GetMapper().SetInputData(img)
    actor.GetProperty().SetInterpolationTypeToNearest()
    actor._keep = [flat]
    return actor


def _lod_job(post, kind, pieces, colour_fns, view: View, width, key):
    return key, [plan(kind, p, view, fn, width=width) for p, fn in zip(pieces, colour_fns)]


class CellsLayer(Layer):
    """A layer of one kind of mesh cell, planned per piece by :func:`meshviz.ui.model.lod.plan`."""

    kind = "triangles"
    z = Z_FACES
    line_width = 1.0
    raster_width = 1
    solid = None  # (r, g, b): one colour; else per-cell colours from :meth:`cell_colours`
    dims_when_stale = True

    def __init__(self, plotter):
        super().__init__(plotter)
        self.plans = []
        self.key = None
        self.planned_view = None

    def cell_colours(self, geometry):
        """Callable cells → (c, 4) uint8, run by the worker (captures arrays only)."""
        c = rgba(self.solid)
        return lambda cells: np.broadcast_to(c, (len(cells), 4))

    def job(self, scene):
        pieces = tuple(scene.pieces)
        key = (*pieces, self.cmap, scene.scale)
        complete = self.plans and all(p.complete for p in self.plans)
        if same(key, self.key) and (complete or scene.view_box == self.planned_view):
            return None
        if not pieces:
            if self.plans:
                self.close()
                self.plans, self.key = [], None
            return None
        fns = [self.cell_colours(p.geometry) for p in pieces]
        self.planned_view = scene.view_box
        view = View(scene.view_box, tuple(scene.view_pixels), scene.scale)
        return _lod_job, (self.kind, pieces, fns, view, self.raster_width, key)

    def apply(self, output) -> None:
        key, plans = output
        pieces = key[:-2]
        self.close()
        self.key, self.plans = key, plans
        for piece, pl in zip(pieces, plans):
            dim = DIM if piece.dim else 1.0
            if pl.mode == "raster":
                self._add(_image_actor(pl.image, pl.box, self.z), dim)
            elif len(pl.cells):
                g = piece.geometry
                cells = {"triangles": g.triangles, "edges": g.edges, "boundary": g.boundary}[self.kind]
                colours = None if self.solid is not None else self.cell_colours(g)(pl.cells)
                self._add(_cells_actor(g.vtk_points(), cells[pl.cells], colours, self.solid,
                                       self.line_width, self.z), dim)

    def modes(self) -> list[str]:
        """How each piece is drawn now ("geometry" / "raster"), for tests and the benchmark."""
        return [p.mode for p in self.plans]

    def scalars(self):
        return None if not self.key or not self.key[:-2] else self.key[-3].geometry.points


class MeshLayer(CellsLayer):
    """Mesh wireframe (every edge as a line)."""

    name = "mesh"
    label = "mesh"
    has_cmap = False
    default_visible = True
    kind = "edges"
    z = Z_LINES
    solid = (0.15, 0.15, 0.15)


class GaugeLayer(CellsLayer):
    """A mesh gauge on 0..1, coloured through the layer's colormap."""

    has_legend = True

    key_name = ""

    def values(self, geometry) -> np.ndarray:
        raise NotImplementedError

    def cell_colours(self, geometry):
        values, table = self.values(geometry), colormaps.table(self.cmap)
        return lambda cells: map_colours(values[cells], table, (0.0, 1.0))

    def legend(self):
        if not (self.visible and self.actors):
            return None
        return Legend(self.label, self.cmap, (0.0, 1.0), False, "{:.2g}")


class BetaLayer(GaugeLayer):
    """Triangles coloured by the shape gauge β_e (eq. 8), 0..1."""

    name = "beta"
    label = "shape gauge beta_e"
    default_cmap = "RdYlGn"
    kind = "triangles"
    z = Z_FACES

    def values(self, geometry):
        return gauges_of(geometry.result).beta


class GammaLayer(GaugeLayer):
    """Edges coloured by the edge gauge γ_f (eq. 10), shown clipped to 0..1."""

    name = "gamma"
    label = "edge gauge gamma_f"
    default_cmap = "plasma"
    kind = "edges"
    z = Z_LINES + 0.01
    line_width = 2.0
    raster_width = 2

    def values(self, geometry):
        return gauges_of(geometry.result).gamma


class HcLayer(GaugeLayer):
    """Triangles coloured by HC_e / s (eq. 4 over eq. 5's target s): a diverging colour map on
    a log scale centred at 1, blue where the element is within the target, red where the depth
    changes across it more than s allows."""

    name = "hc"
    label = "HC_e / s (eq. 4)"
    default_cmap = "balance"
    kind = "triangles"
    z = Z_FACES
    #: The colour range is [1 / RANGE, RANGE], log scale: 1 (the target) in the middle.
    RANGE = 4.0

    def values(self, geometry):
        return geometry.hc_over_s

    def cell_colours(self, geometry):
        values, table = self.values(geometry), colormaps.table(self.cmap)
        if values is None:  # a tile of a running job: no depths measured
            return lambda cells: np.zeros((len(cells), 4), np.uint8)
        clim = (1.0 / self.RANGE, self.RANGE)
        return lambda cells: map_colours(np.maximum(values[cells], 1e-3), table, clim, log=True)

    def legend(self):
        if not (self.visible and self.actors):
            return None
        return Legend(self.label, self.cmap, (1.0 / self.RANGE, self.RANGE), True, "{:g}")


class BoundaryLayer(CellsLayer):
    """Boundary edges: coast (brown) and open sea (blue); the sea rings until a mesh exists."""

    name = "boundary"
    label = "boundary"
    has_cmap = False
    default_visible = True
    kind = "boundary"
    z = Z_TOP
    line_width = 2.5
    raster_width = 2

    def __init__(self, plotter):
        super().__init__(plotter)
        self._rings_of = None
        self.counts = {}

    def cell_colours(self, geometry):
        tags = geometry.boundary_tags
        table = np.zeros((max(int(tags.max(initial=0)), 2) + 1, 4), np.uint8)
        table[1], table[2] = rgba(COAST_COLOUR), rgba(OPEN_COLOUR)
        return lambda cells: table[tags[cells]]

    def apply(self, output):
        super().apply(output)
        self._rings_of = None
        tags = np.concatenate([p.geometry.boundary_tags[p.cells("boundary")] for p in output[0][:-2]])
        self.counts = {"coast": int((tags == 1).sum()), "open": int((tags == 2).sum())}

    def update(self, scene):
        """Before any mesh: the sea rings of the prepared domain (cheap; GUI thread)."""
        if scene.pieces or scene.prepared is None or self._rings_of is scene.prepared:
            return
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints

        self.close()
        self.key = None
        pts_l, edges_l, tags_l, off = [], [], [], 0
        for ring in scene.prepared.sea.rings:
            n = len(ring.xy)
            pts_l.append(ring.xy * 1e-3)
            i = np.arange(n)
            edges_l.append(np.column_stack([i, (i + 1) % n]) + off)
            tags_l.append(ring.tags)
            off += n
        xy, edges, tags = np.concatenate(pts_l), np.concatenate(edges_l), np.concatenate(tags_l)
        pts3 = np.column_stack([xy, np.zeros(len(xy))])
        points = vtkPoints()
        points.SetData(numpy_to_vtk(pts3, deep=True))
        colours = np.where((tags == 2)[:, None], rgba(OPEN_COLOUR), rgba(COAST_COLOUR))
        self._add(_cells_actor(points, edges, colours, None, self.line_width, self.z))
        self._rings_of = scene.prepared
        self.counts = {"coast": int((tags == 1).sum()), "open": int((tags == 2).sum())}

    def scalars(self):
        return dict(self.counts)
