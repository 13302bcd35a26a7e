"""Map layers: one adapter class per layer, owning its VTK actors.

Every adapter has ``update(scene)``, ``set_visible(bool)``, ``set_opacity(float)``,
``set_cmap(name)`` and ``close()``; ``scalars()`` returns the array currently shown (tests).
Data are in display kilometres (projected metres × 1e-3); z = 0 everywhere except small offsets
that keep lines above faces.

Layer names (``--layers``): bathymetry, lengthscale, hpar, hperp, anisotropy, ellipses, mesh,
beta, gamma, boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyvista as pv
from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
from vtkmodules.vtkRenderingCore import vtkImageActor

from . import KM
from . import tides_layer as _tides
from .colormaps import resolve
from .ellipses import N_POINTS, ellipse_outlines, overlapping_vertices, select

LAYER_NAMES = ("bathymetry", "lengthscale", "hpar", "hperp", "anisotropy", "ellipses", "mesh",
               "beta", "gamma", "boundary", "tides")
GRID_LAYERS = ("bathymetry", "lengthscale", "hpar", "hperp", "anisotropy")
MESH_LAYERS = ("mesh", "beta", "gamma", "ellipses")

LAND_GREY = (0.62, 0.62, 0.60)
COAST_COLOUR = (0.55, 0.27, 0.07)   # brown
OPEN_COLOUR = (0.0, 0.45, 0.95)     # blue
ELLIPSE_COLOUR = (0.10, 0.10, 0.10)
OVERLAP_COLOUR = (0.90, 0.05, 0.05)  # red

# z offsets so that lines draw above faces in a plan view
Z_GRID, Z_FACES, Z_LINES, Z_TOP = 0.0, 0.1, 0.2, 0.3


@dataclass
class Scene:
    """What the layers draw from: the prepared domain, the live metric, the last mesh."""

    prepared: object
    metric: object            # MetricField of the current parameters
    result: object = None     # RunResult of the last finished mesh, or None
    view_box: tuple | None = None  # visible box (metres) for the ellipse decimation


class Layer:
    """Base adapter: one or more actors, visibility, opacity, colormap and a scalar bar."""

    name = ""
    label = ""
    default_cmap = "viridis"
    default_visible = False
    has_cmap = True

    def __init__(self, plotter):
        self.plotter = plotter
        self.actors: list = []
        self.visible = self.default_visible
        self.opacity = 1.0
        self.cmap = self.default_cmap
        self.bar_title = None

    # -- API ---------------------------------------------------------------------------------------
    def update(self, scene: Scene) -> None:
        raise NotImplementedError

    def scalars(self) -> np.ndarray | None:
        return None

    def set_visible(self, on: bool) -> None:
        self.visible = bool(on)
        for a in self.actors:
            a.SetVisibility(self.visible)
        self._bar_visibility()

    def set_opacity(self, value: float) -> None:
        self.opacity = float(value)
        for a in self.actors:
            a.GetProperty().SetOpacity(self.opacity)

    def set_cmap(self, name: str) -> None:
        self.cmap = name

    def close(self) -> None:
        for a in self.actors:
            self.plotter.remove_actor(a, render=False)
        self.actors = []
        self._remove_bar()

    # -- helpers -----------------------------------------------------------------------------------
    def _bar_visibility(self):
        bar = self._bar()
        if bar is not None:
            bar.SetVisibility(self.visible)

    def _bar(self):
        if self.bar_title and self.bar_title in self.plotter.scalar_bars:
            return self.plotter.scalar_bars[self.bar_title]
        return None

    def _remove_bar(self):
        if self._bar() is not None:
            self.plotter.remove_scalar_bar(self.bar_title, render=False)

    def _finish(self, actor):
        actor.SetVisibility(self.visible)
        actor.GetProperty().SetOpacity(self.opacity)
        actor.SetPickable(False)
        self.actors.append(actor)
        self._bar_visibility()
        return actor


def _bar_args(title: str, **kw) -> dict:
    args = dict(title=title, vertical=True, height=0.40, width=0.035, position_x=0.86,
                position_y=0.06, n_labels=5, fmt="%.3g", title_font_size=13, label_font_size=11,
                color="black")
    args.update(kw)
    return args


# ======================================================================= grid layers =============
class GridLayer(Layer):
    """A field on the projected grid, land (outside the sea polygon) masked.

    Drawn as a ``vtkImageActor`` (one texture, nearest-neighbour), which renders in a few ms
    even with a software OpenGL; a scalar update only rewrites the point array and the lookup
    table range.
    """

    units = ""
    log_scale = False
    land_colour = None  # None: land transparent
    bar_fmt = "%.3g"

    def __init__(self, plotter):
        super().__init__(plotter)
        self.grid: pv.ImageData | None = None
        self.lut = None
        self.bar = None
        self.bar_title = self.label

    def values(self, scene: Scene) -> np.ndarray:
        raise NotImplementedError

    def clim(self, v: np.ndarray, scene: Scene) -> tuple[float, float]:
        f = v[np.isfinite(v)]
        if f.size == 0:
            return (0.0, 1.0)
        lo, hi = np.percentile(f, [1, 99])
        return (float(lo), float(hi if hi > lo else lo + 1e-9))

    def _build(self, scene: Scene):
        g = scene.prepared.grid
        ny, nx = g.shape
        img = pv.ImageData(dimensions=(nx, ny, 1), spacing=(g.dx * KM, g.dy * KM, 1.0),
                           origin=(g.x[0] * KM, g.y[0] * KM, Z_GRID))
        img.point_data["values"] = np.zeros(nx * ny)
        self.grid = img
        self._mask = scene.prepared.sea_mask.ravel()

    def _values_masked(self, scene):
        v = np.asarray(self.values(scene), float).ravel().copy()
        v[~self._mask] = np.nan
        v[~np.isfinite(v)] = np.nan
        return v

    def _make_lut(self, clim):
        lut = pv.LookupTable(cmap=resolve(self.cmap))
        if self.log_scale:
            lut.log_scale = True
        lut.scalar_range = clim
        if self.land_colour is None:
            lut.nan_color = (1.0, 1.0, 1.0)
            lut.nan_opacity = 0.0
        else:
            lut.nan_color = self.land_colour
        return lut

    def update(self, scene: Scene) -> None:
        if self.grid is None:
            self._build(scene)
        v = self._values_masked(scene)
        clim = self.clim(v, scene)
        if not self.actors:
            self.grid.point_data["values"] = v
            self.grid.point_data.active_scalars_name = "values"
            self.lut = self._make_lut(clim)
            actor = vtkImageActor()
            actor.GetMapper().SetInputData(self.grid)
            prop = actor.GetProperty()
            prop.SetLookupTable(self.lut)
            prop.UseLookupTableScalarRangeOn()
            prop.SetInterpolationTypeToNearest()
            self.plotter.add_actor(actor, reset_camera=False, name=self.name, render=False)
            self._add_bar()
            self._finish(actor)
        else:
            self.grid.point_data["values"][:] = v
            self.grid.Modified()
            self.lut.scalar_range = clim
            self.lut.Modified()

    def _add_bar(self):
        bar = vtkScalarBarActor()
        bar.SetLookupTable(self.lut)
        bar.SetTitle(self.label)
        bar.SetNumberOfLabels(5)
        bar.SetLabelFormat(self.bar_fmt)
        bar.SetOrientationToVertical()
        bar.SetPosition(0.86, 0.06)
        bar.SetWidth(0.06)
        bar.SetHeight(0.40)
        bar.UnconstrainedFontSizeOn()
        bar.SetVerticalTitleSeparation(10)
        for tp, size in ((bar.GetTitleTextProperty(), 13), (bar.GetLabelTextProperty(), 11)):
            tp.SetColor(0, 0, 0)
            tp.SetFontSize(size)
            tp.SetBold(False)
            tp.SetItalic(False)
            tp.SetShadow(False)
        self.plotter.renderer.AddViewProp(bar)
        self.bar = bar

    def _bar(self):
        return self.bar

    def _remove_bar(self):
        if self.bar is not None:
            self.plotter.renderer.RemoveViewProp(self.bar)
            self.bar = None

    def set_cmap(self, name: str) -> None:
        super().set_cmap(name)
        if self.actors:
            lut = self._make_lut(tuple(self.lut.scalar_range))
            self.lut = lut
            self.actors[0].GetProperty().SetLookupTable(lut)
            if self.bar is not None:
                self.bar.SetLookupTable(lut)

    def scalars(self):
        return None if self.grid is None else np.array(self.grid.point_data["values"])


class BathymetryLayer(GridLayer):
    """Depth D on a log scale (5 m to the deepest): a shelf sea's structure lies in its first
    200 m, which a linear 0–5700 m scale paints in one colour. Land stays grey (outside the
    sea mask)."""

    name = "bathymetry"
    label = "depth D (m)"
    bar_fmt = "%.0f"
    default_cmap = "deep"
    default_visible = True
    land_colour = LAND_GREY
    log_scale = True
    MIN_DEPTH = 5.0

    def values(self, scene):
        return np.maximum(scene.prepared.grid.depth, self.MIN_DEPTH)

    def clim(self, v, scene):
        f = v[np.isfinite(v)]
        return (self.MIN_DEPTH, float(max(f.max(), 2 * self.MIN_DEPTH)) if f.size else 10.0)


class LengthscaleLayer(GridLayer):
    name = "lengthscale"
    label = "D/grad D (km)"
    default_cmap = "thermal"
    log_scale = True

    def values(self, scene):
        v = scene.metric.on_grid.lengthscale * KM
        return np.where(np.isfinite(v) & (v > 0), v, np.nan)

    def clim(self, v, scene):
        f = v[np.isfinite(v) & (v > 0)]
        if f.size == 0:
            return (0.1, 1000.0)
        lo, hi = np.percentile(f, [0.5, 99.5])
        return (float(max(lo, 1e-3)), float(max(hi, lo * 10)))


class HparLayer(GridLayer):
    name = "hpar"
    label = "h_par (km)"
    default_cmap = "haline"

    def values(self, scene):
        return scene.metric.on_grid.h_par * KM

    def clim(self, v, scene):
        p = scene.metric.params
        return (p.h_min * KM, p.h_max * KM)


class HperpLayer(GridLayer):
    name = "hperp"
    label = "h_perp (km)"
    default_cmap = "haline"

    def values(self, scene):
        return scene.metric.on_grid.h_perp * KM

    def clim(self, v, scene):
        p = scene.metric.params
        return (p.h_min / p.max_anisotropy * KM, p.h_max * KM)


class AnisotropyLayer(GridLayer):
    name = "anisotropy"
    label = "anisotropy r = h_par/h_perp"
    default_cmap = "matter"

    def values(self, scene):
        return scene.metric.on_grid.anisotropy

    def clim(self, v, scene):
        return (1.0, float(max(scene.metric.params.max_anisotropy, 1.0 + 1e-6)))


# ======================================================================= mesh layers =============
def _points3(xy: np.ndarray, z: float) -> np.ndarray:
    return np.column_stack([xy[:, 0] * KM, xy[:, 1] * KM, np.full(len(xy), z)])


def _tri_polydata(points, triangles, z) -> pv.PolyData:
    faces = np.column_stack([np.full(len(triangles), 3), triangles]).ravel()
    return pv.PolyData(_points3(points, z), faces=faces)


def _line_polydata(points, edges, z) -> pv.PolyData:
    lines = np.column_stack([np.full(len(edges), 2), edges]).ravel()
    return pv.PolyData(_points3(points, z), lines=lines)


class MeshLayer(Layer):
    """Mesh wireframe (all edges as lines)."""

    name = "mesh"
    label = "mesh"
    has_cmap = False
    default_visible = True
    colour = (0.15, 0.15, 0.15)

    def __init__(self, plotter):
        super().__init__(plotter)
        self.poly = None
        self._result = None

    def update(self, scene):
        r = scene.result
        if r is None or r is self._result:
            return
        self._result = r
        self.close()
        self.poly = _line_polydata(r.mesh.points, r.quality.edges, Z_LINES)
        actor = self.plotter.add_mesh(self.poly, color=self.colour, line_width=1, name=self.name,
                                      lighting=False, reset_camera=False, render=False)
        self._finish(actor)

    def scalars(self):
        return None if self.poly is None else np.asarray(self.poly.points)


class GaugeLayer(Layer):
    """A mesh gauge on 0..1 (faces or edges), rebuilt for each new mesh."""

    key = ""
    mesh_kwargs: dict = {}

    def __init__(self, plotter):
        super().__init__(plotter)
        self.poly = None
        self._result = None
        self.bar_title = self.label

    def _polydata(self, r):
        raise NotImplementedError

    def update(self, scene):
        r = scene.result
        if r is None or r is self._result:
            return
        self._result = r
        self.close()
        self.poly = self._polydata(r)
        actor = self.plotter.add_mesh(self.poly, scalars=self.key, cmap=resolve(self.cmap),
                                      clim=(0.0, 1.0), name=self.name, lighting=False,
                                      scalar_bar_args=_bar_args(self.label, position_y=0.52),
                                      reset_camera=False, render=False, **self.mesh_kwargs)
        self._finish(actor)

    def set_cmap(self, name):
        super().set_cmap(name)
        if self.actors:
            # rebuild the actor with the new colormap on the next update
            self._result = None
            self.close()

    def scalars(self):
        return None if self.poly is None else np.array(self.poly.cell_data[self.key])


class BetaLayer(GaugeLayer):
    """Triangles coloured by the shape gauge β_e (eq. 8), 0..1."""

    name = key = "beta"
    label = "shape gauge beta_e"
    default_cmap = "RdYlGn"

    def _polydata(self, r):
        poly = _tri_polydata(r.mesh.points, r.mesh.triangles, Z_FACES)
        poly.cell_data["beta"] = r.quality.beta
        return poly


class GammaLayer(GaugeLayer):
    """Edges coloured by the edge gauge γ_f (eq. 10), shown clipped to 0..1."""

    name = key = "gamma"
    label = "edge gauge gamma_f"
    default_cmap = "plasma"
    mesh_kwargs = {"line_width": 2}

    def _polydata(self, r):
        poly = _line_polydata(r.mesh.points, r.quality.edges, Z_LINES + 0.01)
        poly.cell_data["gamma"] = np.clip(r.quality.gamma, 0.0, 1.0)
        return poly


class BoundaryLayer(Layer):
    """Boundary edges: coast (brown) and open sea (blue); the sea rings until a mesh exists."""

    name = "boundary"
    label = "boundary"
    has_cmap = False
    default_visible = True

    def __init__(self, plotter):
        super().__init__(plotter)
        self._source = None
        self.polys = {}

    def update(self, scene):
        src = scene.result if scene.result is not None else scene.prepared
        if src is self._source:
            return
        self._source = src
        self.close()
        if scene.result is not None:
            m = scene.result.mesh
            pts, edges, tags = m.points, m.boundary_edges, m.boundary_tags
        else:
            pts_l, edges_l, tags_l, off = [], [], [], 0
            for ring in scene.prepared.sea.rings:
                n = len(ring.xy)
                pts_l.append(ring.xy)
                i = np.arange(n)
                edges_l.append(np.column_stack([i, (i + 1) % n]) + off)
                tags_l.append(ring.tags)
                off += n
            pts, edges, tags = np.concatenate(pts_l), np.concatenate(edges_l), np.concatenate(tags_l)
        for tag, colour, key in ((1, COAST_COLOUR, "coast"), (2, OPEN_COLOUR, "open")):
            sel = edges[tags == tag]
            if len(sel) == 0:
                continue
            poly = _line_polydata(pts, sel, Z_TOP)
            self.polys[key] = poly
            actor = self.plotter.add_mesh(poly, color=colour, line_width=2.5,
                                          name=f"{self.name}-{key}", lighting=False,
                                          reset_camera=False, render=False)
            self._finish(actor)

    def scalars(self):
        return {k: p.n_cells for k, p in self.polys.items()}


class EllipsesLayer(Layer):
    """Metric ellipses {x : (x−v)ᵀM(x−v) = 1/4} at mesh vertices (or a decimated grid).

    Outlines of :data:`~meshviz.ui.ellipses.N_POINTS` points; with a mesh, the metric is the one
    the mesh was made with and ellipses overlapping a neighbour's are red (criterion: a mesh edge
    of metric length b < 1, see :mod:`meshviz.ui.ellipses`). At most ``limit`` ellipses are drawn,
    those inside the visible box first.
    """

    name = "ellipses"
    label = "metric ellipses"
    has_cmap = False
    limit = 20_000
    grid_stride_target = 2_500  # ellipses over the sea before a mesh exists

    def __init__(self, plotter):
        super().__init__(plotter)
        self.poly = None
        self.n_drawn = 0
        self.n_overlap = 0
        self._key = None

    def update(self, scene):
        r = scene.result
        key = (id(r) if r is not None else id(scene.metric), scene.view_box if r is not None else None)
        if r is not None and key == self._key:
            return
        if r is None and self._key == key:
            return
        self._key = key
        if r is not None:
            pts = r.mesh.points
            idx = select(pts, self.limit, scene.view_box)
            centres = pts[idx]
            tensor = r.metric.tensor_at(centres)
            flag = overlapping_vertices(len(pts), r.quality.edges, r.quality.lengths)[idx]
        else:
            g = scene.prepared.grid
            ny, nx = g.shape
            step = max(1, int(np.sqrt(scene.prepared.sea_mask.sum() / self.grid_stride_target)))
            jj, ii = np.meshgrid(np.arange(0, ny, step), np.arange(0, nx, step), indexing="ij")
            keep = scene.prepared.sea_mask[jj, ii]
            centres = np.column_stack([g.x[ii[keep]], g.y[jj[keep]]])
            tensor = scene.metric.on_grid.tensor[jj[keep], ii[keep]]
            flag = np.zeros(len(centres), bool)
        outline = ellipse_outlines(centres, tensor, N_POINTS)  # (k, n, 2) metres
        k = len(outline)
        points = np.column_stack([outline.reshape(-1, 2) * KM, np.full(k * N_POINTS, Z_TOP - 0.05)])
        conn = np.arange(k * N_POINTS).reshape(k, N_POINTS)
        lines = np.column_stack([np.full(k, N_POINTS + 1), conn, conn[:, :1]]).ravel()
        poly = pv.PolyData(points, lines=lines)
        colours = np.where(flag[:, None], np.array(OVERLAP_COLOUR), np.array(ELLIPSE_COLOUR))
        poly.cell_data["rgb"] = (colours * 255).astype(np.uint8)
        self.close()
        self.poly = poly
        self.n_drawn, self.n_overlap = k, int(flag.sum())
        actor = self.plotter.add_mesh(poly, scalars="rgb", rgb=True, line_width=1.5,
                                      name=self.name, lighting=False, reset_camera=False,
                                      render=False, show_scalar_bar=False)
        self._finish(actor)

    def scalars(self):
        return None if self.poly is None else np.asarray(self.poly.points)


class TidesLayer(_tides.TidesLayer, Layer):
    """The M2 current ellipses (section 5), see :mod:`meshviz.ui.tides_layer`."""

    def __init__(self, plotter):
        Layer.__init__(self, plotter)
        self.poly = None


LAYER_CLASSES = {c.name: c for c in (BathymetryLayer, LengthscaleLayer, HparLayer, HperpLayer,
                                     AnisotropyLayer, EllipsesLayer, MeshLayer, BetaLayer,
                                     GammaLayer, BoundaryLayer, TidesLayer)}
assert tuple(LAYER_CLASSES) == LAYER_NAMES


def create_layers(plotter) -> dict[str, Layer]:
    return {name: LAYER_CLASSES[name](plotter) for name in LAYER_NAMES}
