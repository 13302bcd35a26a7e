"""The meshviz main window: map, docks, status bar; the wiring between panels, workers and layers.

Threads: everything heavy runs off the GUI thread — loading a bathymetry, the metric after a
slider move (:func:`_metric_job`), meshing (:mod:`meshviz.ui.worker`), the level of detail and
ellipses of each layer (:meth:`Layer.job`) — and only its arrays come back; the GUI thread wraps
them into VTK objects and renders (:mod:`meshviz.ui.tasks`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, fields, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
from qtpy import QtCore, QtWidgets

from meshviz.core.bathymetry import default_asset_path, load
from meshviz.core.errors import MeshvizError, ParameterError, one_line
from meshviz.core.metric import MetricField
from meshviz.core.params import FINE, PRESETS, Params
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.projection import resolve_crs
from meshviz.core.tiling import TilingParams

from . import KM, qtcompat  # noqa: F401 (PySide6 6.12 None-refcount workaround, first)
from .cameras import BOOKMARKS, bookmark_box, view_box, zoom_to_box
from .compare import ComparePanel
from .files import FileActions
from .geometry import Piece, around, build_geometry, gauges_of, tile_geometry
from .histogram import HistogramPanel
from .layers import GRID_LAYERS, LAYER_NAMES, Scene, create_layers
from .legend import scale_bar_length
from .mapframe import Decorations, MapFrame
from .panels import InfoPanel, LayerPanel, ParameterPanel
from .picking import element_info, format_info, format_readout, readout
from .region import iter_region_run, region_density, view_region
from .tasks import TaskRunner
from .tides_layer import TidesController
from .worker import MeshRunner

DEFAULT_LAYERS = ("bathymetry", "mesh", "boundary", "graticule")
DEBOUNCE_MS = 300
#: The view is taken as settled this long after the camera last moved (level of detail,
#: ellipses and graticule are then refreshed for it).
VIEW_SETTLE_MS = 150
#: Above this predicted size a parameter change does not start meshing by itself (the fine
#: preset over the whole box takes minutes); the user presses Remesh or "Mesh this view".
AUTO_MESH_LIMIT = 400_000
#: Show a half-resolution preview of the metric layers first when the last full metric took
#: longer than this (s): it costs a quarter of a full one, so it only pays for slow metrics (a
#: large grid, tides); the paper's metric on the bundled grid takes ≈ 0.1 s.
PREVIEW_ABOVE = 0.3
#: Tiling of "Mesh this view": from 150 k predicted elements on, so that a view at the fine
#: parameters uses both cores (a whole-domain run tiles from the core's 400 k).
REGION_TILING = TilingParams(threshold=150_000)
#: Layers that depend on the view (refreshed when it settles).
VIEW_LAYERS = ("mesh", "beta", "gamma", "boundary", "ellipses", "graticule")


def parse_layers(layers) -> tuple[str, ...]:
    """``"a,b"`` or an iterable of names → validated tuple (ParameterError on unknown names)."""
    if layers is None:
        return DEFAULT_LAYERS
    if isinstance(layers, str):
        layers = [s for s in layers.replace(" ", ",").split(",") if s]
    layers = tuple(layers)
    bad = [n for n in layers if n not in LAYER_NAMES]
    if bad:
        raise ParameterError(f"unknown layer(s) {', '.join(bad)} (known: {', '.join(LAYER_NAMES)})")
    return layers


@dataclass(frozen=True)
class MetricUpdate:
    """What the metric worker returns (see :func:`_metric_job`)."""

    prepared: object
    params: object
    metric: object
    values: dict
    predicted: int
    region_predicted: int | None
    seconds: float
    preview: bool = False
    tides: object = None


def _coarse(prepared, f: int = 2):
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


def _metric_job(post, prepared, mp, tides, classes, preview: bool, region):
    """Worker: the metric of ``mp`` (∩ the tidal one of ``tides`` when enabled) and the values of
    the visible grid layers ``classes``.

    With ``preview`` (the bathymetric metric only), the layers are first computed on a
    half-resolution grid (4× fewer nodes) and posted, then at full resolution.
    """
    t0 = time.perf_counter()
    ny, nx = prepared.grid.shape
    if preview and classes and not (tides is not None and tides.enabled):
        small = _coarse(prepared)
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
    mf.on_grid  # noqa: B018 (computed here, off the GUI thread)
    vals = {cls.name: cls.compute(prepared, mf) for cls in classes}
    predicted = int(round(mf.density(prepared.sea_mask)))
    rp = int(round(region_density(prepared, mf, region))) if region is not None else None
    return MetricUpdate(prepared, mp, mf, vals, predicted, rp, time.perf_counter() - t0, False, tides)


def _open_job(post, path, bbox, params, coastline_path=None):
    """Worker: load and prepare a bathymetry file (the sea cut by a coastline file's land when
    one is given; the tides of ``params`` read onto the grid when enabled)."""
    bathy = load(path, bbox)
    coastline = None
    if coastline_path:
        from meshviz.core.coastline import load_coastline

        coastline = load_coastline(coastline_path, bathy.bbox, bathy)
    prepared = prepare(bathy, params, coastline=coastline)
    prepared.sea_mask  # noqa: B018
    return path, prepared, coastline_path, coastline


def _tile_job(post, points, triangles, generation):
    """Worker: a finished tile's wireframe geometry."""
    return tile_geometry(points, triangles), generation


def _fine_prediction_job(post, prepared):
    """Worker: the fine preset's predicted size on this bathymetry (not cached: one number)."""
    return prepared, int(round(MetricField(prepared.grid, FINE.metric).density(prepared.sea_mask)))


class MainWindow(FileActions, QtWidgets.QMainWindow):
    """Map view (pyvistaqt in a :class:`MapFrame`), parameter / layer / histogram / compare /
    element docks, status bar with the cursor readout."""

    mesh_shown = QtCore.Signal(object)   # RunResult just drawn
    metric_shown = QtCore.Signal(float)  # seconds from a parameter change to its metric layers

    def __init__(self, params: Params | None = None, bathymetry=None, bbox=None, layers=None,
                 auto_mesh: bool = True, interactive_errors: bool = True, coastline=None):
        super().__init__()
        self.setWindowTitle("meshviz")
        self.resize(1400, 900)
        self.params = params or PRESETS["coarse"]
        self.bbox = bbox
        self.coastline_path = None if coastline is None else str(coastline)
        self.coastline = None  # the loaded Coastline (its land cuts the sea)
        self.interactive_errors = interactive_errors
        self.errors: list[str] = []
        self.prepared = None
        self.metric_field = None
        self.predicted = None
        self.full_geometry = None      # last full mesh
        self.region = None             # lon/lat box of "Mesh this view"
        self.region_geometry = None
        self.around_piece = None       # the full mesh dimmed around the region
        self.slots = {"A": None, "B": None}
        self.showing = "current"
        self.pieces: tuple = ()
        self.tile_pieces: list = []    # tiles of the running tiled mesh, drawn as they finish
        self.picked = None
        self._highlight = None
        self._section_actor = None
        self.section_mode = False
        self.section_points: list = []
        self.section_line = None
        self.prisms = None
        self.last_metric_seconds = None
        self.last_preview_seconds = None
        self._metric_seconds = 0.0
        self._param_t0 = None
        self._cam_state = None
        self.bathymetry_path = None

        self.frame = MapFrame(self)
        self.plotter = self.frame.plotter
        self.plotter.set_background("white")
        self.plotter.enable_parallel_projection()
        self.plotter.enable_2d_style()
        self.setCentralWidget(self.frame)
        self.frame.provider = self.decorations
        self.layers = create_layers(self.plotter)
        visible = parse_layers(layers)
        for name, layer in self.layers.items():
            layer.visible = name in visible

        self.tasks = TaskRunner(self)
        # automatic tiling, as the CLI's default: above its threshold (400 k predicted elements)
        # a run is split into tiles meshed in parallel
        self.runner = MeshRunner(self, tiling=TilingParams())
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_mesh)
        self.runner.failed.connect(self._on_mesh_failed)
        self.runner.busy_changed.connect(self._on_busy)
        self.debounce = _timer(self, DEBOUNCE_MS, self.start_mesh)
        self.view_timer = _timer(self, VIEW_SETTLE_MS, self._view_settled)
        self.render_timer = _timer(self, 0, self.plotter.render)

        self._build_docks(auto_mesh)
        self._build_status()
        self._build_menu()
        self._install_observers()
        self.open_bathymetry(bathymetry if bathymetry is not None else default_asset_path(),
                             raise_errors=True, wait=True)

    # ================================================================ construction =============
    def _build_docks(self, auto_mesh):
        self.param_panel = ParameterPanel(self.params.metric)
        self.param_panel.auto.setChecked(auto_mesh)
        self.param_panel.params_changed.connect(self.set_metric_params)
        self.param_panel.invalid.connect(lambda m: self.status(f"invalid parameters: {m}", error=True))
        self.param_panel.preset_requested.connect(self.apply_preset)
        self.param_panel.remesh_requested.connect(self.start_mesh)
        self.view_button = QtWidgets.QPushButton("Mesh this view")
        self.view_button.setObjectName("meshView")
        self.view_button.setToolTip("mesh only the visible region at the current parameters; "
                                    "the rest keeps the last full mesh, dimmer")
        self.view_button.clicked.connect(lambda: self.mesh_view())
        self.clear_view_button = QtWidgets.QPushButton("Full mesh")
        self.clear_view_button.setToolTip("drop the view mesh and mesh the whole domain")
        self.clear_view_button.clicked.connect(self.clear_region)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(self.view_button)
        row.addWidget(self.clear_view_button)
        self.param_panel.layout().insertLayout(2, row)
        self.layer_panel = LayerPanel(self.layers)
        self.layer_panel.visibility_changed.connect(self.set_layer_visible)
        self.layer_panel.opacity_changed.connect(self.set_layer_opacity)
        self.layer_panel.cmap_changed.connect(self.set_layer_cmap)
        self.hist_panel = HistogramPanel()
        self.info_panel = InfoPanel()
        self.compare_panel = ComparePanel()
        self.compare_panel.keep_requested.connect(self.keep_slot)
        self.compare_panel.show_requested.connect(self.show_slot)
        self.compare_panel.save_requested.connect(self._ask_save_slot_report)
        # fixed dock widths: the map view keeps its size when the panels' texts change
        for w in (self.hist_panel, self.info_panel, self.compare_panel):
            w.setFixedWidth(320)
        for w in (self.param_panel, self.layer_panel):
            w.setFixedWidth(340)
        self.docks = {}
        for title, w, area in (("Parameters", self.param_panel, QtCore.Qt.LeftDockWidgetArea),
                               ("Layers", self.layer_panel, QtCore.Qt.LeftDockWidgetArea),
                               ("Histograms", self.hist_panel, QtCore.Qt.RightDockWidgetArea),
                               ("Compare", self.compare_panel, QtCore.Qt.RightDockWidgetArea),
                               ("Element", self.info_panel, QtCore.Qt.RightDockWidgetArea)):
            dock = QtWidgets.QDockWidget(title, self)
            dock.setObjectName(f"dock_{title}")
            dock.setWidget(w)
            self.addDockWidget(area, dock)
            self.docks[title] = dock
        self.tides = TidesController(self)  # section 5: tidal_fraction, open a tidal file

    def _build_status(self):
        sb = self.statusBar()
        self.status_label = QtWidgets.QLabel("")
        self.readout_label = QtWidgets.QLabel("")
        self.readout_label.setObjectName("cursorReadout")
        self.readout_label.setMinimumWidth(420)
        self.progress = QtWidgets.QProgressBar()
        self.progress.setMaximumWidth(220)
        self.progress.setVisible(False)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.cancel_button.clicked.connect(self.cancel_mesh)
        sb.addWidget(self.status_label, 1)
        sb.addPermanentWidget(self.readout_label)
        sb.addPermanentWidget(self.progress)
        sb.addPermanentWidget(self.cancel_button)

    def _build_menu(self):
        mb = self.menuBar()
        fm = mb.addMenu("&File")
        for text, slot in (("Open bathymetry…", self._ask_open_bathymetry),
                           ("Open coastline…", self._ask_open_coastline),
                           ("Open tidal file…", self.tides.ask_open),
                           ("Load parameters…", self._ask_load_params),
                           ("Save parameters…", self._ask_save_params),
                           ("Export mesh…", self._ask_export_mesh),
                           ("Export map screenshot…", self._ask_map_screenshot),
                           ("Export window screenshot…", self._ask_window_screenshot)):
            fm.addAction(text, slot)
        fm.addSeparator()
        fm.addAction("Quit", self.close)
        vm = mb.addMenu("&View")
        for name in BOOKMARKS:
            vm.addAction(f"Camera: {name}", lambda n=name: self.set_camera(n))
        vm.addSeparator()
        vm.addAction("Mesh this view", lambda: self.mesh_view())
        vm.addAction("3-D prisms", self.open_prisms)
        vm.addAction("Draw a vertical section", self.start_section)
        vm.addSeparator()
        for title, dock in self.docks.items():
            vm.addAction(dock.toggleViewAction())

    def _install_observers(self):
        iren = self.plotter.iren
        self._press_pos = None
        iren.add_observer("LeftButtonPressEvent", self._on_press)
        iren.add_observer("LeftButtonReleaseEvent", self._on_release)
        iren.add_observer("MouseMoveEvent", self._on_mouse_move)
        self.plotter.ren_win.AddObserver("StartEvent", self._before_render)

    # ================================================================ status / errors ==========
    def status(self, text: str, error: bool = False) -> None:
        self.status_label.setText(text)
        self.status_label.setStyleSheet("color: #c00000;" if error else "")

    def report_error(self, title: str, message: str) -> None:
        self.errors.append(message)
        self.status(f"{title}: {message.splitlines()[0]}", error=True)
        if self.interactive_errors:
            QtWidgets.QMessageBox.critical(self, title, message)

    # ================================================================ data ======================
    def open_bathymetry(self, path, bbox=None, raise_errors: bool = False, wait: bool = False) -> bool:
        """Load and prepare a bathymetry file in the background; on failure keep the current one.

        ``wait`` blocks until it is ready (the first one, in the constructor) and returns whether
        it loaded; otherwise returns True once the request is made.
        """
        return self._open(path, bbox if bbox is not None else self.bbox, self.coastline_path,
                          raise_errors, wait)

    def open_coastline(self, path, wait: bool = False) -> bool:
        """Cut the sea with the land of a coastline file (None: back to the 0 m isobath), in the
        background; a failure is reported and keeps the current sea."""
        return self._open(self.bathymetry_path, self.bbox, None if path is None else str(path),
                          False, wait)

    def _open(self, path, bbox, coastline_path, raise_errors: bool, wait: bool) -> bool:
        params = self.params
        if wait:
            try:
                out = _open_job(None, path, bbox, params, coastline_path)
            except (MeshvizError, OSError, ValueError) as exc:
                if raise_errors and self.prepared is None:
                    raise
                self._open_failed(path, coastline_path, f"{type(exc).__name__}: {one_line(exc)}")
                return False
            self._opened(out)
            return True
        self.status(f"opening {coastline_path or path}…")
        self.tasks.submit("open", _open_job, path, bbox, params, coastline_path, on_done=self._opened,
                          on_error=lambda m: self._open_failed(path, coastline_path, m))
        return True

    def _open_failed(self, path, coastline_path, message: str) -> None:
        coast = coastline_path is not None and coastline_path != self.coastline_path
        what = coastline_path if coast else path
        text = message if str(what) in message else f"{what}: {message}"
        self.report_error("Cannot open coastline" if coast else "Cannot open bathymetry", text)

    def _opened(self, output) -> None:
        path, prepared, self.coastline_path, self.coastline = output
        _warm_projector(prepared.projector)
        self.runner.cancel()
        self.tasks.cancel()
        self.debounce.stop()
        for layer in self.layers.values():
            layer.close()
        self.prepared = prepared
        self.metric_field = None
        self.full_geometry = self.region_geometry = self.around_piece = None
        self.region = None
        self.slots = {"A": None, "B": None}
        for k in self.slots:
            self.compare_panel.set_slot(k, None)
        self.showing = "current"
        self.pieces = ()
        self._clear_highlight()
        self.hist_panel.clear()
        self.bathymetry_path = str(path)
        self.set_camera("full", render=False)
        self.status(f"{Path(path).name}: grid {prepared.grid.shape[1]}×{prepared.grid.shape[0]}, "
                    f"{len(prepared.sea.rings)} rings")
        self._refresh(("bathymetry", "boundary", "graticule", "tides"))
        self.param_panel.set_fine_prediction(None)
        self.tasks.submit("fine-prediction", _fine_prediction_job, prepared,
                          on_done=self._on_fine_prediction)
        self._submit_metric()

    def _on_fine_prediction(self, output) -> None:
        prepared, n = output
        if prepared is self.prepared:
            self.param_panel.set_fine_prediction(n)

    @property
    def result(self):
        """The newest mesh shown (a region when one is shown), or None."""
        g = self.shown_geometry()
        return None if g is None else g.result

    def shown_geometry(self):
        """The geometry whose histograms and gauges are shown (newest piece on the map)."""
        if self.showing in self.slots and self.slots[self.showing] is not None:
            return self.slots[self.showing]
        return self.region_geometry or self.full_geometry

    def view_box_km(self):
        return tuple(v * KM for v in view_box(self.plotter))

    def scene(self, scale: float = 1.0) -> Scene:
        return Scene(self.prepared, self.metric_field, self.pieces, self.result, self.view_box_km(),
                     tuple(self.plotter.window_size), scale)

    def _refresh(self, names=None, scale: float = 1.0) -> None:
        """Bring the visible layers ``names`` up to date: cheap parts now, the rest by workers."""
        if self.prepared is None:
            return
        sc = self.scene(scale)
        for n in names or LAYER_NAMES:
            layer = self.layers[n]
            if not layer.visible:
                continue
            # the wireframe also draws the finished tiles of a running tiled mesh
            sn = replace(sc, pieces=sc.pieces + tuple(self.tile_pieces)) if n == "mesh" and self.tile_pieces else sc
            layer.update(sn)
            job = layer.job(sn)
            if job is not None:
                fn, args = job
                self.tasks.submit(f"layer:{n}", fn, *args,
                                  on_done=lambda out, n=n: self._apply_layer(n, out),
                                  on_error=lambda m, n=n: self.report_error(f"Layer {n}", m))
        self.render_soon()

    def _apply_layer(self, name: str, output) -> None:
        self.layers[name].apply(output)
        self.render_soon()

    def render_soon(self) -> None:
        """Render once after the current events (coalesces several layer updates)."""
        self.render_timer.start()
        self.frame.update()

    def wait_idle(self, timeout_s: float = 60.0) -> bool:
        """Process events until no background computation is running (tests, exports)."""
        ok = self.tasks.wait(timeout_s)
        QtWidgets.QApplication.instance().processEvents()
        if self.render_timer.isActive():
            self.render_timer.stop()
            self.plotter.render()
        return ok

    # ================================================================ decorations ==============
    def decorations(self) -> Decorations:
        if self.prepared is None:
            return Decorations()
        vb = self.view_box_km()
        legends = [lg for n in LAYER_NAMES if (lg := self.layers[n].legend()) is not None]
        w_px = self.plotter.window_size[0]
        cx, cy = 0.5 * (vb[0] + vb[1]) / KM, 0.5 * (vb[2] + vb[3]) / KM
        k = _x_scale(self.prepared.projector, cx, cy)
        km, px = scale_bar_length(vb[1] - vb[0], w_px, k)
        return Decorations(self.layers["graticule"].labels(vb), legends, km, px)

    def caption_text(self) -> str:
        """Layers, parameters, counts, β and γ of what the map shows (export captions)."""
        mp = self.params.metric
        shown = [n for n in LAYER_NAMES if self.layers[n].visible]
        parts = [f"layers: {', '.join(shown)}",
                 f"D*={mp.D_star:g} m, h*={mp.h_star / 1e3:g} km, s={mp.s:g}, "
                 f"h_min={mp.h_min / 1e3:g} km, h_max={mp.h_max / 1e3:g} km, "
                 f"depth_min={mp.depth_min:g} m, max r={mp.max_anisotropy:g}"]
        g = self.shown_geometry()
        if g is not None:
            r = g.result
            q = gauges_of(r)
            where = ("view mesh " + _box_text(self.region) if g is self.region_geometry and self.region
                     else f"mesh {self.showing}" if self.showing != "current" else "mesh")
            if r.params.metric != mp:
                where += " (other parameters)"
            parts.append(f"{where}: {r.mesh.n_vertices:,} vertices, {r.mesh.n_elements:,} elements, "
                         f"β {q.beta.mean():.3f}, γ {q.gamma.mean():.3f}"
                         + (f" ({q.label} metric)" if q.label else ""))
        return "  |  ".join(parts)

    # ================================================================ parameters ================
    def set_metric_params(self, mp) -> None:
        """Apply new metric parameters: the metric by a worker, the mesh after it (debounced)."""
        self._param_t0 = time.perf_counter()
        self.params = replace(self.params, metric=mp)
        if self.param_panel.auto.isChecked():
            self.cancel_mesh(quiet=True)
        self._submit_metric()

    def _submit_metric(self) -> None:
        if self.prepared is None:
            return
        if self._param_t0 is None:
            self._param_t0 = time.perf_counter()
        classes = [type(self.layers[n]) for n in GRID_LAYERS
                   if self.layers[n].visible and self.layers[n].depends_on_metric]
        preview = self._metric_seconds > PREVIEW_ABOVE
        self.tasks.submit("metric", _metric_job, self.prepared, self.params.metric, self.params.tides,
                          classes, preview, self.region, on_partial=self._on_metric,
                          on_done=self._on_metric, on_error=lambda m: self.report_error("Metric", m))

    def _on_metric(self, upd: MetricUpdate) -> None:
        if (upd.prepared is not self.prepared or upd.params != self.params.metric
                or upd.tides != self.params.tides):
            return  # parameters changed meanwhile: a newer request is on its way
        for name, (v, clim) in upd.values.items():
            key = None if upd.preview else (self.prepared, upd.metric)
            self.layers[name].show(self.prepared, v, clim, key)
        if upd.preview:
            self.plotter.render()
            if self._param_t0 is not None:
                self.last_preview_seconds = time.perf_counter() - self._param_t0
            return
        self.metric_field = upd.metric
        self.predicted = upd.predicted
        self._metric_seconds = upd.seconds
        self._refresh(GRID_LAYERS + (("ellipses",) if self.result is None else ()))
        self.plotter.render()
        t0, self._param_t0 = self._param_t0, None
        self.last_metric_seconds = time.perf_counter() - t0 if t0 is not None else upd.seconds
        pred = upd.region_predicted if self.region is not None and upd.region_predicted is not None \
            else upd.predicted
        big = pred > AUTO_MESH_LIMIT
        what = "in view" if self.region is not None else ""
        self.status(f"metric updated in {1e3 * self.last_metric_seconds:.0f} ms; "
                    f"predicted ≈ {pred:,} elements {what}".rstrip()
                    + ("; too large to remesh automatically — press Remesh or Mesh this view"
                       if big else ""))
        self.metric_shown.emit(self.last_metric_seconds)
        if self.param_panel.auto.isChecked() and not big:
            self.schedule_mesh()

    def apply_preset(self, name: str) -> None:
        """Table 1's column ``name``; the tidal file and its parameters are kept."""
        self.set_params(replace(PRESETS[name], tides=self.params.tides))

    def set_params(self, params: Params) -> None:
        domain_changed = params.domain != self.params.domain
        self.params = params
        if domain_changed and self.prepared is not None:
            self.open_bathymetry(self.bathymetry_path)
        self.param_panel.set_params(params.metric, emit=True)

    # ================================================================ meshing ===================
    def schedule_mesh(self) -> None:
        """(Re)start the debounce timer; a running mesh is cancelled at once."""
        self.runner.cancel()
        self.debounce.start()

    def start_mesh(self) -> int:
        """Mesh the view region when one is set, else the whole domain (in the background)."""
        self.debounce.stop()
        if self.region is not None:
            return self.mesh_view(self.region)
        prepared, params, tiling = self.prepared, self.params, self.runner.tiling
        self.progress.setRange(0, 0)
        gen = self.runner.start("full", (prepared, params, None),
                                lambda cancel: iter_run(prepared, params, cancel, tiling=tiling),
                                build_geometry)
        self.status(f"meshing (run {gen})…")
        return gen

    def mesh_view(self, box=None) -> int:
        """Mesh only ``box`` (W, E, S, N degrees; default: the visible region) at the current
        parameters; the rest of the map keeps the last full mesh, dimmer. Returns the job's
        generation (0 when the view cannot be meshed)."""
        self.debounce.stop()
        try:
            box = tuple(float(v) for v in box) if box is not None else view_region(
                self.prepared, view_box(self.plotter))
            self.prepared.bathymetry.subset(box)  # refuses a box holding < 2 × 2 nodes
        except MeshvizError as exc:
            self.report_error("Mesh this view", str(exc))
            return 0
        self.region = box
        prepared, params, full = self.prepared, self.params, self.full_geometry
        land = None if self.coastline is None else self.coastline.land

        def finish(result):
            return build_geometry(result), (around(full, box) if full is not None else None)

        self.progress.setRange(0, 0)
        gen = self.runner.start("region", (prepared, params, box),
                                lambda cancel: iter_region_run(prepared, params, box, cancel, land=land,
                                                               tiling=REGION_TILING),
                                finish)
        self.status(f"meshing the view {_box_text(box)} (run {gen})…")
        return gen

    def clear_region(self) -> None:
        """Drop the view mesh; mesh the whole domain again."""
        self.region = None
        self.region_geometry = self.around_piece = None
        self._set_pieces()
        self.start_mesh()

    def cancel_mesh(self, quiet: bool = False) -> None:
        self.debounce.stop()
        if self.runner.busy:
            self.runner.cancel()
            if not quiet:
                self.status("meshing cancelled")

    def _on_busy(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        if not busy and self.tile_pieces:
            self.tile_pieces = []
            self._set_pieces()

    def _on_progress(self, prog) -> None:
        if prog.total:
            self.progress.setRange(0, prog.total)
            self.progress.setValue(min(prog.step, prog.total))
        self.status(f"{prog.message}  ({prog.seconds:.1f} s)")
        data = prog.data if isinstance(prog.data, dict) else {}
        if prog.stage == "tile" and "triangles" in data and data.get("round") == 1:
            gen = self.runner.generation
            self.tasks.submit(f"tile:{gen}:{data.get('tile')}", _tile_job, data["points"],
                              data["triangles"], gen, on_done=self._on_tile)

    def _on_tile(self, output) -> None:
        """A finished round-1 tile of the running mesh: draw its wireframe now."""
        geom, gen = output
        if gen != self.runner.generation or not self.runner.busy:
            return
        self.tile_pieces.append(Piece(geom))
        self._set_pieces()

    def _on_mesh(self, fin) -> None:
        prepared, params, box = fin.request
        if prepared is not self.prepared:
            return
        if fin.kind == "full":
            self.full_geometry = fin.payload
            self.region = None
            self.region_geometry = self.around_piece = None
            geom = self.full_geometry
        else:
            geom, self.around_piece = fin.payload
            self.region_geometry = geom
        previous = self.hist_panel.geometry_shown
        self.showing = "current"
        self.compare_panel.set_showing("current")
        self._set_pieces()
        self.hist_panel.show_geometry(geom, keep_previous=previous is not None,
                                      title=("view " + _box_text(box)) if box else "")
        self._clear_highlight()
        r = geom.result
        q = gauges_of(r)
        self.status(f"{'view ' if box else ''}mesh: {r.mesh.n_vertices:,} vertices, "
                    f"{r.mesh.n_elements:,} elements, β {q.beta.mean():.3f}, γ {q.gamma.mean():.3f} "
                    f"({fin.seconds:.1f} s)")
        self.mesh_shown.emit(r)

    def _set_pieces(self) -> None:
        """The meshes on the map for what is shown (current / A / B), and their layers."""
        if self.showing in self.slots and self.slots[self.showing] is not None:
            pieces = (Piece(self.slots[self.showing]),)
        elif self.region_geometry is not None:
            pieces = tuple(p for p in (self.around_piece, Piece(self.region_geometry)) if p is not None)
        elif self.full_geometry is not None:
            pieces = (Piece(self.full_geometry),)
        else:
            pieces = ()
        self.pieces = pieces
        self._refresh(("mesh", "beta", "gamma", "boundary", "ellipses"))
        if self.prisms is not None and self.prisms.isVisible():
            self.prisms.source_changed()

    def _on_mesh_failed(self, message: str) -> None:
        self.report_error("Meshing failed", message)

    # ================================================================ compare ===================
    def keep_slot(self, name: str) -> None:
        """Keep the mesh shown now as A or B."""
        g = self.region_geometry or self.full_geometry
        if g is None:
            self.report_error("Compare", "no mesh yet")
            return
        self.slots[name] = g
        self.compare_panel.set_slot(name, g)
        self.hist_panel.set_overlays(self.slots)

    def show_slot(self, name: str) -> None:
        """Show the current mesh, A or B on the map and in the histograms."""
        if name != "current" and self.slots.get(name) is None:
            return
        self.showing = name
        self.compare_panel.set_showing(name)
        self._set_pieces()
        g = self.shown_geometry()
        if g is not None:
            self.hist_panel.show_geometry(g, keep_previous=False,
                                          title="" if name == "current" else f"mesh {name}")
        self.hist_panel.set_overlays(self.slots)

    # ================================================================ layers ====================
    def set_layer_visible(self, name: str, on: bool) -> None:
        layer = self.layers[name]
        layer.set_visible(on)
        self.layer_panel.set_checked(name, on)
        if on:
            self._refresh((name,))
        self.render_soon()

    def set_layer_opacity(self, name: str, value: float) -> None:
        self.layers[name].set_opacity(value)
        self.render_soon()

    def set_layer_cmap(self, name: str, cmap: str) -> None:
        self.layers[name].set_cmap(cmap)
        self._refresh((name,))

    def show_only(self, names) -> None:
        names = parse_layers(names)
        for n in LAYER_NAMES:
            self.set_layer_visible(n, n in names)

    # ================================================================ camera ====================
    def set_camera(self, name: str, render: bool = True) -> None:
        if name not in BOOKMARKS:
            raise ParameterError(f"unknown camera {name!r} (known: {', '.join(BOOKMARKS)})")
        self.camera_name = name
        zoom_to_box(self.plotter, bookmark_box(name, self.prepared))
        self._view_settled()
        if render:
            self.plotter.render()

    def _camera_state(self):
        cam = self.plotter.camera
        return (cam.GetFocalPoint(), cam.GetParallelScale(), tuple(self.plotter.window_size))

    def _before_render(self, obj, event) -> None:
        state = self._camera_state()
        if state != self._cam_state:
            self._cam_state = state
            self.view_timer.start()

    def _view_settled(self) -> None:
        self.view_timer.stop()
        self._cam_state = self._camera_state()
        self._refresh(VIEW_LAYERS)

    # ================================================================ picking ===================
    def _world_xy(self):
        """The map point under the mouse, projected metres."""
        pos = self.plotter.iren.interactor.GetEventPosition()
        ren = self.plotter.renderer
        ren.SetDisplayPoint(pos[0], pos[1], 0.0)
        ren.DisplayToWorld()
        x, y, z, w = ren.GetWorldPoint()
        if w:
            x, y = x / w, y / w
        return x / KM, y / KM

    def _on_mouse_move(self, obj, event):
        if self.prepared is None:
            return
        x, y = self._world_xy()
        self.cursor = readout(self.prepared, self.metric_field, self.shown_geometry(), x, y)
        self.readout_label.setText(format_readout(self.cursor))

    def readout_at_lonlat(self, lon: float, lat: float) -> dict | None:
        """What the status bar shows with the cursor at (lon, lat) degrees."""
        x, y = self.prepared.projector.forward(np.array([lon]), np.array([lat]))
        self.cursor = readout(self.prepared, self.metric_field, self.shown_geometry(), float(x[0]), float(y[0]))
        self.readout_label.setText(format_readout(self.cursor))
        return self.cursor

    def _on_press(self, obj, event):
        self._press_pos = self.plotter.iren.interactor.GetEventPosition()

    def _on_release(self, obj, event):
        pos = self.plotter.iren.interactor.GetEventPosition()
        if self._press_pos is not None and abs(pos[0] - self._press_pos[0]) + abs(pos[1] - self._press_pos[1]) <= 3:
            x, y = self._world_xy()
            if self.section_mode:
                self.section_click(x, y)
            else:
                self.pick_xy(x, y)
        self._press_pos = None

    def pick_xy(self, x: float, y: float):
        """Pick the element containing (x, y) projected metres; highlight it and describe it."""
        g = self.shown_geometry()
        if g is None:
            return None
        e = g.locator.locate((x, y))
        self._clear_highlight()
        if e is None:
            self.info_panel.setText("no element here")
            self.picked = None
            self.render_soon()
            return None
        info = element_info(g.result, e)
        self.picked = info
        self.info_panel.setText(format_info(info))
        import pyvista as pv

        tri = g.result.mesh.points[g.result.mesh.triangles[e]] * KM
        pts = np.column_stack([tri, np.full(3, 0.4)])
        poly = pv.PolyData(pts, faces=[3, 0, 1, 2])
        self._highlight = self.plotter.add_mesh(poly, color="magenta", opacity=0.8,
                                                show_edges=True, edge_color="black",
                                                line_width=3, lighting=False,
                                                reset_camera=False, render=False, name="picked")
        self.render_soon()
        return info

    def _clear_highlight(self):
        if self._highlight is not None:
            self.plotter.remove_actor(self._highlight, render=False)
            self._highlight = None

    # ================================================================ prisms / section =========
    def open_prisms(self):
        """View → 3-D prisms: the mesh shown, extruded to σ-levels, in its own window."""
        from .prisms import PrismWindow

        if self.prisms is None:
            self.prisms = PrismWindow(self)
        self.prisms.show()
        self.prisms.raise_()
        self.prisms.source_changed()
        return self.prisms

    def start_section(self):
        """The next two clicks on the map draw the line of a vertical section."""
        self.section_mode = True
        self.section_points = []
        self.status("vertical section: click its two end points on the map")

    def section_click(self, x: float, y: float):
        self.section_points.append((x, y))
        if len(self.section_points) < 2:
            self.status("vertical section: click its second end point")
            return
        self.section_mode = False
        self.set_section(*self.section_points[:2])

    def clear_section(self) -> None:
        """Remove the section line from the map."""
        if self._section_actor is not None:
            self.plotter.remove_actor(self._section_actor, render=False)
            self._section_actor = None
        self.section_line = None
        self.render_soon()

    def set_section(self, p0, p1):
        """Draw the section line (projected metres) and show the section in the prism window."""
        import pyvista as pv

        self.section_line = (tuple(map(float, p0)), tuple(map(float, p1)))
        if self._section_actor is not None:
            self.plotter.remove_actor(self._section_actor, render=False)
        pts = np.array([[p0[0] * KM, p0[1] * KM, 0.45], [p1[0] * KM, p1[1] * KM, 0.45]])
        self._section_actor = self.plotter.add_mesh(pv.Line(pts[0], pts[1]), color="magenta",
                                                    line_width=3, lighting=False, render=False,
                                                    reset_camera=False, name="section")
        self.render_soon()
        self.open_prisms().show_section(self.section_line)

    # ================================================================ lifetime ==================
    def wait_for_mesh(self, timeout_s: float = 600.0) -> bool:
        """Process events until no mesh or computation is pending (True) or the timeout (False)."""
        app = QtWidgets.QApplication.instance()
        t0 = time.perf_counter()
        while self.debounce.isActive() or self.runner.busy or self.tasks.busy():
            app.processEvents(QtCore.QEventLoop.AllEvents, 50)
            time.sleep(0.01)
            if time.perf_counter() - t0 > timeout_s:
                return False
        return self.wait_idle(max(1.0, timeout_s - (time.perf_counter() - t0)))

    def closeEvent(self, event):  # noqa: N802
        self.debounce.stop()
        self.view_timer.stop()
        self.runner.cancel()
        self.tasks.cancel()
        if self.prisms is not None:
            self.prisms.close()
        for layer in self.layers.values():
            layer.close()
        self.plotter.close()
        super().closeEvent(event)


def _timer(parent, ms: int, slot) -> QtCore.QTimer:
    t = QtCore.QTimer(parent)
    t.setSingleShot(True)
    t.setInterval(ms)
    t.timeout.connect(slot)
    return t


def _box_text(box) -> str:
    w, e, s, n = box
    return f"{w:.2f}…{e:.2f}°E {s:.2f}…{n:.2f}°N"


def _x_scale(projector, x: float, y: float) -> float:
    """Projected metres per true metre along the screen's x axis at (x, y) projected metres:
    a projected step (dx, 0) is the true step J⁻¹ (dx, 0), J the projection's Jacobian (any CRS,
    conformal or not). 1 where it cannot be evaluated."""
    try:
        lon, lat = projector.inverse(np.array([x]), np.array([y]))
        inv = np.linalg.inv(projector.jacobian(lon, lat)[0])
        k = 1.0 / float(np.hypot(inv[0, 0], inv[1, 0]))
    except (ValueError, np.linalg.LinAlgError):
        return 1.0
    return k if np.isfinite(k) and k > 0 else 1.0


def _warm_projector(projector) -> None:
    """Create the projector's cached pyproj transformers on the GUI thread.

    Creating a pyproj Transformer for the first time on a QThreadPool thread crashed inside
    PROJ's ``proj_create`` (segfault, pyproj.libs libproj 9.5); built here once, the workers
    only use them.
    """
    x, y = projector.forward(np.array([0.0]), np.array([50.0]))
    projector.inverse(x, y)
    projector.jacobian(np.array([0.0]), np.array([50.0]))


def check_crs(params: Params, bbox) -> None:
    """Raise ParameterError when ``params.domain.crs`` cannot be used for ``bbox``."""
    resolve_crs(params.domain.crs, bbox)
