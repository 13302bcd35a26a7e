"""Fields on the projected grid (depth, ‖∇D/D‖⁻¹, h∥, h⊥, r), land masked.

Drawn as one ``vtkImageActor`` each (a texture, nearest-neighbour), which renders in a few ms
even with a software OpenGL. The values and colour range are computed by a worker
(:meth:`GridLayer.compute`, also called for every visible grid layer by the metric task after a
slider move); the GUI thread only rewrites the image's point array.
"""

from __future__ import annotations

import numpy as np

from .. import KM
from ..widgets.colormaps import resolve
from .base import LAND_GREY, NODATA_COLOUR, Z_GRID, Layer, Legend, same


class GridLayer(Layer):
    """A field on the projected grid, land (outside the sea polygon) masked."""

    has_legend = True

    log_scale = False
    land_colour = None  # None: land transparent
    fmt = "{:.3g}"
    depends_on_metric = True

    def __init__(self, plotter):
        super().__init__(plotter)
        self.grid = None
        self.lut = None
        self.clim_shown = None
        self.key = None  # (prepared, metric) the image shows
        self._origin = None

    # -- worker side (class methods: no layer state) ----------------------------------------------
    @classmethod
    def values(cls, prepared, metric) -> np.ndarray:
        raise NotImplementedError

    @classmethod
    def clim(cls, v: np.ndarray, prepared, metric) -> tuple[float, float]:
        f = v[np.isfinite(v)]
        if f.size == 0:
            return (0.0, 1.0)
        lo, hi = np.percentile(f, [1, 99])
        return (float(lo), float(hi if hi > lo else lo + 1e-9))

    @classmethod
    def compute(cls, prepared, metric) -> tuple[np.ndarray, tuple[float, float]]:
        """(ny·nx,) values with land and non-finite values as NaN, and the colour range."""
        v = np.asarray(cls.values(prepared, metric), float).ravel().copy()
        v[~prepared.sea_mask.ravel()] = np.nan
        v[~np.isfinite(v)] = np.nan
        return v, cls.clim(v, prepared, metric)

    def job(self, scene):
        key = (scene.prepared, scene.metric if self.depends_on_metric else None)
        if same(key, self.key) or (self.depends_on_metric and scene.metric is None):
            return None
        return _grid_job, (type(self), scene.prepared, scene.metric, key)

    # -- GUI side ----------------------------------------------------------------------------------
    def apply(self, output) -> None:
        prepared, values, clim, key = output
        self.show(prepared, values, clim, key)

    def show(self, prepared, values: np.ndarray, clim, key=None) -> None:
        """Put ``values`` (ny·nx) on the image (GUI thread)."""
        import pyvista as pv
        from vtkmodules.vtkRenderingCore import vtkImageActor

        g = prepared.grid
        ny, nx = g.shape
        if self.grid is None or self.grid.dimensions[:2] != (nx, ny) or self._origin != g.x[0]:
            self.close()
            img = pv.ImageData(dimensions=(nx, ny, 1), spacing=(g.dx * KM, g.dy * KM, 1.0),
                               origin=(g.x[0] * KM, g.y[0] * KM, Z_GRID))
            img.point_data["values"] = np.full(nx * ny, np.nan)
            img.point_data.active_scalars_name = "values"
            self.grid, self._origin = img, g.x[0]
        self.grid.point_data["values"][:] = values
        self.grid.Modified()
        self.clim_shown = clim
        self.key = key
        if not self.actors:
            self.lut = self._make_lut(clim)
            actor = vtkImageActor()
            actor.GetMapper().SetInputData(self.grid)
            prop = actor.GetProperty()
            prop.SetLookupTable(self.lut)
            prop.UseLookupTableScalarRangeOn()
            prop.SetInterpolationTypeToNearest()
            self._add(actor)
        else:
            self.lut.scalar_range = clim
            self.lut.Modified()

    def _make_lut(self, clim):
        import pyvista as pv

        lut = pv.LookupTable(cmap=resolve(self.cmap))
        if self.log_scale:
            lut.log_scale = True
        lut.scalar_range = clim
        if self.land_colour is None:
            lut.nan_color = (1.0, 1.0, 1.0)
            lut.nan_opacity = 0.0
        else:  # land below the range, no data NaN (BathymetryLayer.compute)
            lut.below_range_color = self.land_colour
            lut.nan_color = NODATA_COLOUR
        return lut

    def set_cmap(self, name: str) -> None:
        super().set_cmap(name)
        if self.actors:
            self.lut = self._make_lut(tuple(self.clim_shown))
            self.actors[0].GetProperty().SetLookupTable(self.lut)

    def legend(self):
        if not (self.visible and self.actors and self.clim_shown):
            return None
        sw = (("land", self.land_colour), ("no data", NODATA_COLOUR)) if self.land_colour else ()
        return Legend(self.label, self.cmap, tuple(self.clim_shown), self.log_scale, self.fmt, sw)

    def close(self) -> None:
        super().close()
        self.grid = None
        self.key = None

    def scalars(self):
        return None if self.grid is None else np.array(self.grid.point_data["values"])


def _grid_job(post, cls, prepared, metric, key):
    values, clim = cls.compute(prepared, metric)
    return prepared, values, clim, key


class BathymetryLayer(GridLayer):
    """Depth D on a log scale (5 m to the deepest): a shelf sea's structure lies in its first
    200 m, which a linear 0–5700 m scale paints in one colour. Land is grey; where the
    bathymetry has no data (grid nodes beyond its lon/lat box, missing values) is
    :data:`~meshviz.ui.layers.base.NODATA_COLOUR`."""

    name = "bathymetry"
    label = "depth D (m)"
    fmt = "{:.0f}"
    default_cmap = "deep"
    default_visible = True
    land_colour = LAND_GREY
    log_scale = True
    depends_on_metric = False
    MIN_DEPTH = 5.0

    #: The value land takes: below the colour range, so the lookup table paints it grey.
    LAND = 1.0

    @classmethod
    def values(cls, prepared, metric):
        return np.maximum(prepared.grid.depth, cls.MIN_DEPTH)

    @classmethod
    def clim(cls, v, prepared, metric):
        f = v[np.isfinite(v) & (v >= cls.MIN_DEPTH)]
        return (cls.MIN_DEPTH, float(max(f.max(), 2 * cls.MIN_DEPTH)) if f.size else 10.0)

    @classmethod
    def compute(cls, prepared, metric):
        """(ny·nx,) depth over the sea, :attr:`LAND` on land, NaN where there is no data."""
        v = np.asarray(cls.values(prepared, metric), float).ravel().copy()
        v[~prepared.sea_mask.ravel()] = cls.LAND
        v[~data_mask(prepared).ravel()] = np.nan
        return v, cls.clim(v, prepared, metric)


def data_mask(prepared) -> np.ndarray:
    """(ny, nx) bool: grid nodes where the bathymetry has a value — inside its lon/lat box (the
    projected grid is the box's projected bounding rectangle, so its corners are beyond the
    data) and not a missing value."""
    g = prepared.grid
    w, e, s, n = prepared.bathymetry.bbox
    X, Y = np.meshgrid(g.x, g.y)
    lon, lat = prepared.projector.inverse(X.ravel(), Y.ravel())
    c = 0.5 * (w + e)
    lon = c + ((lon - c + 180.0) % 360.0 - 180.0)  # next to the box's longitudes
    tol = 1e-9
    inside = (lon >= w - tol) & (lon <= e + tol) & (lat >= s - tol) & (lat <= n + tol)
    return inside.reshape(g.shape) & np.isfinite(g.elevation)


class LengthscaleLayer(GridLayer):
    """‖∇D/D‖⁻¹ with D floored at depth_min (Fig. 3), km, log scale."""

    name = "lengthscale"
    label = "D/|grad D| (km)"
    default_cmap = "thermal"
    log_scale = True

    @classmethod
    def values(cls, prepared, metric):
        v = metric.sizes_on_grid.lengthscale * KM
        return np.where(np.isfinite(v) & (v > 0), v, np.nan)

    @classmethod
    def clim(cls, v, prepared, metric):
        f = v[np.isfinite(v) & (v > 0)]
        if f.size == 0:
            return (0.1, 1000.0)
        lo, hi = np.percentile(f, [0.5, 99.5])
        return (float(max(lo, 1e-3)), float(max(hi, lo * 10)))


def metric_params(metric):
    """The MetricParams of a metric: its own, or the bathymetric part's of a tidal metric."""
    return getattr(metric, "metric_params", None) or metric.params


class SizeLayer(GridLayer):
    """One of the metric's element sizes on the grid (eq. 2's h∥ or h⊥), km, on the colour range
    the metric allows it."""

    default_cmap = "haline"
    #: The size drawn: an attribute of the metric's ``sizes_on_grid``.
    size = "h_par"

    @classmethod
    def values(cls, prepared, metric):
        return getattr(metric.sizes_on_grid, cls.size) * KM

    @classmethod
    def smallest(cls, metric, h_min: float) -> float:
        """The smallest value of this size the metric allows, m (``h_min``: eq. 6's)."""
        return h_min

    @classmethod
    def clim(cls, v, prepared, metric):
        lo, hi = metric.size_bounds
        return (cls.smallest(metric, lo) * KM, hi * KM)


class HparLayer(SizeLayer):
    name = "hpar"
    label = "h_par (km)"
    size = "h_par"


class HperpLayer(SizeLayer):
    name = "hperp"
    label = "h_perp (km)"
    size = "h_perp"

    @classmethod
    def smallest(cls, metric, h_min: float) -> float:
        return h_min / metric_params(metric).max_anisotropy


class AnisotropyLayer(GridLayer):
    name = "anisotropy"
    label = "anisotropy r = h_par/h_perp"
    default_cmap = "matter"

    @classmethod
    def values(cls, prepared, metric):
        return metric.sizes_on_grid.anisotropy

    @classmethod
    def clim(cls, v, prepared, metric):
        return (1.0, float(max(metric_params(metric).max_anisotropy, 1.0 + 1e-6)))
