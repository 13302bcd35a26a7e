"""The parameter panel → the metric of eqs (2)–(7) and the map layers drawn from it.

A slider move gives new :class:`~meshviz.core.params.MetricParams`; a worker computes the metric
and the values of the visible metric layers (:func:`metric_job`), the GUI thread only puts them
on their images. When the metric lands, the mesh controller is told the predicted size and
decides whether to remesh (:meth:`meshviz.ui.controllers.remesh.MeshController.metric_ready`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields, replace
from types import SimpleNamespace

import numpy as np
from qtpy import QtCore

from meshviz.core.metric.paper import MetricField
from meshviz.core.params import FINE, PRESETS, Params
from meshviz.core.region import region_density

from ..layers import GRID_LAYERS
from ..widgets.panels import ParameterPanel

#: Show a half-resolution preview of the metric layers first when the last full metric took
#: longer than this (s): it costs a quarter of a full one, so it only pays for slow metrics (a
#: large grid, tides).
PREVIEW_ABOVE = 0.3


@dataclass(frozen=True)
class MetricUpdate:
    """What the metric worker returns (see :func:`metric_job`)."""

    prepared: object
    params: object
    metric: object
    values: dict
    predicted: int
    region_predicted: int | None
    seconds: float
    preview: bool = False
    tides: object = None


def coarse_stand_in(prepared, f: int = 2):
    """A stand-in for ``prepared`` on every ``f``-th grid node (for a quick preview): the
    grid's node fields (every (ny, nx, …) array) and coordinates decimated."""
    g = prepared.grid
    sl = (slice(None, None, f), slice(None, None, f))
    ny, nx = g.shape
    kw = {}
    for fd in fields(g):
        v = getattr(g, fd.name)
        if fd.name in ("x", "y"):
            kw[fd.name] = v[::f]
        elif isinstance(v, np.ndarray) and v.shape[:2] == (ny, nx):
            kw[fd.name] = v[sl]
    return SimpleNamespace(grid=replace(g, **kw), sea_mask=prepared.sea_mask[sl])


def metric_job(post, prepared, mp, tides, classes, preview: bool, region):
    """Worker: the metric of ``mp`` (∩ the tidal one of ``tides`` when enabled) and the values of
    the visible grid layers ``classes``.

    With ``preview`` (the bathymetric metric only), the layers are first computed on a
    half-resolution grid (4× fewer nodes) and posted, then at full resolution.
    """
    t0 = time.perf_counter()
    ny, nx = prepared.grid.shape
    if preview and classes and not (tides is not None and tides.enabled):
        small = coarse_stand_in(prepared)
        mf2 = MetricField(small.grid, mp)
        vals = {}
        for cls in classes:
            v, clim = cls.compute(small, mf2)
            up = np.repeat(np.repeat(v.reshape(small.grid.shape), 2, 0), 2, 1)[:ny, :nx].ravel()
            up = up.copy()
            up[~prepared.sea_mask.ravel()] = np.nan
            vals[cls.name] = (up, clim)
        post(MetricUpdate(prepared, mp, None, vals, 0, None, time.perf_counter() - t0, True, tides))
    mf = prepared.metric(mp, tides)
    mf.sizes_on_grid  # noqa: B018 (computed here, off the GUI thread)
    vals = {cls.name: cls.compute(prepared, mf) for cls in classes}
    predicted = int(round(mf.density(prepared.sea_mask)))
    rp = int(round(region_density(prepared, mf, region))) if region is not None else None
    return MetricUpdate(prepared, mp, mf, vals, predicted, rp, time.perf_counter() - t0, False, tides)


def fine_prediction_job(post, prepared):
    """Worker: the fine preset's predicted size on this bathymetry (not cached: one number)."""
    return prepared, int(round(MetricField(prepared.grid, FINE.metric).density(prepared.sea_mask)))


class MetricController:
    """The "Parameters" dock and the metric of the values it shows."""

    def __init__(self, window, auto_mesh: bool):
        self.window = window
        self.panel = ParameterPanel(window.params.metric)
        self.panel.setFixedWidth(340)
        self.panel.auto.setChecked(auto_mesh)
        self.panel.params_changed.connect(self.set_metric_params)
        self.panel.min_dt_changed.connect(self.set_min_dt)
        self.panel.set_min_dt(window.params.mesher.min_dt)
        self.panel.invalid.connect(lambda m: window.status(f"invalid parameters: {m}", error=True))
        self.panel.preset_requested.connect(self.apply_preset)
        window.add_dock("Parameters", self.panel, QtCore.Qt.LeftDockWidgetArea)
        self.metric_field = None   #: the metric of the current parameters, once computed
        self.predicted = None      #: its density integral over the sea (elements)
        self.region_predicted = None
        self.last_metric_seconds = None
        self.last_preview_seconds = None
        self.metric_seconds = 0.0  #: the worker's time for the last full metric
        self._param_t0 = None

    @property
    def auto(self) -> bool:
        """Remesh by itself after a change ("remesh automatically on change")."""
        return self.panel.auto.isChecked()

    def reset(self) -> None:
        """A new bathymetry: no metric yet (:meth:`start` computes it)."""
        self.metric_field = None
        self.predicted = self.region_predicted = None
        self.panel.set_fine_prediction(None)

    def start(self) -> None:
        """The metric of the current parameters on the new bathymetry, and the fine preset's
        predicted size there (workers)."""
        w = self.window
        w.tasks.submit("fine-prediction", fine_prediction_job, w.prepared,
                       on_done=self._on_fine_prediction)
        self.submit()

    def _on_fine_prediction(self, output) -> None:
        prepared, n = output
        if prepared is self.window.prepared:
            self.panel.set_fine_prediction(n)

    def set_metric_params(self, mp) -> None:
        """Apply new metric parameters: the metric by a worker, the mesh after it (debounced)."""
        w = self.window
        self._param_t0 = time.perf_counter()
        w.params = replace(w.params, metric=mp)
        w.mesh.parameters_changed()
        self.submit()

    def set_min_dt(self, seconds) -> None:
        """A time step the mesh must allow (None: none): the mesher's parameter, then a remesh."""
        w = self.window
        w.params = replace(w.params, mesher=replace(w.params.mesher, min_dt=seconds))
        w.mesh.parameters_changed()

    def submit(self) -> None:
        """Compute the metric of the current parameters (and its visible layers) on a worker."""
        w = self.window
        if w.prepared is None:
            return
        if self._param_t0 is None:
            self._param_t0 = time.perf_counter()
        classes = [type(w.layers[n]) for n in GRID_LAYERS
                   if w.layers[n].visible and w.layers[n].depends_on_metric]
        preview = self.metric_seconds > PREVIEW_ABOVE
        w.tasks.submit("metric", metric_job, w.prepared, w.params.metric, w.params.tides,
                       classes, preview, w.mesh.region, on_partial=self._on_metric,
                       on_done=self._on_metric, on_error=lambda m: w.report_error("Metric", m))

    def _on_metric(self, upd: MetricUpdate) -> None:
        w = self.window
        if (upd.prepared is not w.prepared or upd.params != w.params.metric
                or upd.tides != w.params.tides):
            return  # parameters changed meanwhile: a newer request is on its way
        for name, (v, clim) in upd.values.items():
            key = None if upd.preview else (w.prepared, upd.metric)
            w.layers[name].show(w.prepared, v, clim, key)
        if upd.preview:
            w.plotter.render()  # drawn now: the figure below times the change to this
            if self._param_t0 is not None:
                self.last_preview_seconds = time.perf_counter() - self._param_t0
            return
        self.metric_field = upd.metric
        self.predicted = upd.predicted
        self.region_predicted = upd.region_predicted
        self.metric_seconds = upd.seconds
        w.refresh(GRID_LAYERS + (("ellipses",) if w.result is None else ()))
        w.plotter.render()
        t0, self._param_t0 = self._param_t0, None
        self.last_metric_seconds = time.perf_counter() - t0 if t0 is not None else upd.seconds
        w.metric_shown.emit(self.last_metric_seconds)
        w.mesh.metric_ready(self.last_metric_seconds)

    def apply_preset(self, name: str) -> None:
        """Table 1's column ``name``; the tidal file and its parameters are kept."""
        self.set_params(replace(PRESETS[name], tides=self.window.params.tides))

    def set_params(self, params: Params) -> None:
        """All parameters (a preset, a parameter file): a new domain reopens the bathymetry."""
        w = self.window
        domain_changed = params.domain != w.params.domain
        w.params = params
        if domain_changed and w.prepared is not None:
            w.reopen_bathymetry()
        self.panel.set_min_dt(params.mesher.min_dt)
        self.panel.set_params(params.metric, emit=True)
