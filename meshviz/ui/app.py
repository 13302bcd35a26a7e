"""The meshviz main window: the map, its layers and camera, the docks and the status bar, and the
wiring between the controllers (:mod:`meshviz.ui.controllers`).

Threads: everything heavy runs off the GUI thread — loading a bathymetry
(:mod:`~meshviz.ui.controllers.loading`), the metric after a slider move
(:mod:`~meshviz.ui.controllers.metricfield`), meshing (:mod:`~meshviz.ui.controllers.remesh`,
:mod:`meshviz.ui.workers.meshrunner`), the level of detail and ellipses of each layer (:meth:`Layer.job`) —
and only its arrays come back; the GUI thread wraps them into VTK objects and renders
(:mod:`meshviz.ui.workers.channels`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

from qtpy import QtCore, QtWidgets

from meshviz.core.errors import ParameterError
from meshviz.core.params import PRESETS, Params

from . import KM, qtcompat  # noqa: F401 (PySide6 6.12 None-refcount workaround, first
from .cameras import BOOKMARKS, bookmark_box, fill_box, view_box, zoom_to_box
from .controllers import single_shot
from .controllers.compare import CompareController
from .controllers.files import FileActions
from .controllers.loading import LoadController, as_sources, sources_text
from .controllers.metricfield import MetricController
from .controllers.picking import PickingController
from .controllers.remesh import MeshController, box_text
from .controllers.section import SectionController
from .controllers.tidepanel import TidesController
from .layers import LAYER_NAMES, NODATA_COLOUR, Scene, create_layers
from .model import memory
from .model.chart import north_angle, x_scale
from .model.geometry import Piece, gauges_of
from .model.labels import describe_params, differences
from .widgets.histogram import HistogramPanel
from .widgets.legend import scale_bar_length
from .widgets.mapframe import Decorations, MapFrame
from .widgets.panels import LayerPanel, StatusLine
from .workers.channels import TaskRunner

DEFAULT_LAYERS = ("bathymetry", "mesh", "boundary", "graticule")
#: The view is taken as settled this long after the camera last moved (level of detail,
#: ellipses and graticule are then refreshed for it).
VIEW_SETTLE_MS = 150
#: Layers that depend on the view (refreshed when it settles).
VIEW_LAYERS = ("mesh", "beta", "gamma", "hc", "cfl", "boundary", "ellipses", "graticule")
#: Renders asked for by layer updates come at least this far apart (s): with a software OpenGL
#: each takes CPU from the meshing beside it. Panning and zooming render at once.
RENDER_GAP_S = 0.25
#: Layers drawn from the meshes shown (refreshed when they change).
MESH_VIEW_LAYERS = ("mesh", "beta", "gamma", "hc", "cfl", "boundary", "ellipses")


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
class WindowOptions:
    """What a :class:`MainWindow` opens first and how it behaves.

    Attributes
    ----------
    bathymetry : path, sequence of paths, or None
        netCDF bathymetry, or several blended in priority order (the first sets the domain);
        None: the bundled ETOPO-5 cut.
    bbox : (west, east, south, north) or None
        Degrees: the part of the bathymetry loaded (the whole map); None: all of it.
    layers : str, iterable of str, or None
        The layers shown ("a,b" or names; validated into a tuple); None: :data:`DEFAULT_LAYERS`.
    auto_mesh : bool
        Mesh by itself once the bathymetry is loaded and after each parameter change.
    interactive_errors : bool
        Errors in a dialog; else in the status bar and :attr:`MainWindow.errors` only.
    coastline : path or None
        Land polygons or coastline lines cutting the sea (see :mod:`meshviz.core.inputs.coastline`).
    blend_km : float or None
        With several bathymetries: the band over which a later one fades in, km (None: 3 cells
        of the coarser grid; 0: a hard switch).

    Raises
    ------
    ParameterError
        An unknown layer.
    """

    bathymetry: object = None
    bbox: tuple | None = None
    layers: tuple[str, ...] | str | None = None
    auto_mesh: bool = True
    interactive_errors: bool = True
    coastline: object = None
    blend_km: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "layers", parse_layers(self.layers))


class MainWindow(FileActions, QtWidgets.QMainWindow):
    """Map view (pyvistaqt in a :class:`MapFrame`), parameter / layer / histogram / compare /
    element / tide docks, status bar with the cursor readout.

    The constructor returns at once, with the window's panels: pyvista / VTK are imported and
    the bathymetry is read on threads meanwhile, and the map's VTK view is made when its import
    is done (:meth:`build_map`; :meth:`wait_loaded` waits for both).
    """

    mesh_shown = QtCore.Signal(object)   # RunResult just drawn
    view_shown = QtCore.Signal(object)   # ViewResult (the sea in view meshed first) just drawn
    metric_shown = QtCore.Signal(float)  # seconds from a parameter change to its metric layers

    def __init__(self, params: Params | None = None, options: WindowOptions | None = None):
        super().__init__()
        o = options or WindowOptions()
        memory.tune()  # RSS flat over remeshes (glibc: meshviz.ui.model.memory)
        self.setWindowTitle("meshviz")
        self.resize(1400, 900)
        self.params = params or PRESETS["coarse"]
        self.bbox = o.bbox
        self.coastline_path = None if o.coastline is None else str(o.coastline)
        self.coastline = None  # the loaded Coastline (its land cuts the sea)
        self.bathymetry_path = None  # the first (base) of the sources shown
        self.bathymetry_paths: tuple[str, ...] = ()  # the sources shown, in priority order
        self.prepared = None
        self.interactive_errors = o.interactive_errors
        self.errors: list[str] = []
        self.pieces: tuple = ()
        self.camera_name = "full"
        self._cam_state = None
        self.docks: dict[str, QtWidgets.QDockWidget] = {}

        self.frame = MapFrame(self)
        self.setCentralWidget(self.frame)
        self.frame.prefetch()  # pyvista / VTK imported on a thread; the view is made once it is
        self._opened_early = None  # a bathymetry that was ready before the view
        self.layers = create_layers(None)
        for name, layer in self.layers.items():
            layer.visible = name in o.layers
        self._colour_bar_room()
        self.tasks = TaskRunner(self)
        self.view_timer = single_shot(self, VIEW_SETTLE_MS, self._view_settled)
        self.render_timer = single_shot(self, 0, lambda: self.plotter is not None and self.plotter.render())
        self._last_render = 0.0
        self.status_label = StatusLine()  # a new text repaints it, and lays nothing out
        self.statusBar().addWidget(self.status_label, 1)

        # the controllers, each with its docks and status-bar widgets (in this order)
        self.metrics = MetricController(self, o.auto_mesh)  # (not "metric": a QPaintDevice virtual)
        self.param_panel = self.metrics.panel
        self._build_layer_dock()
        self.hist_panel = HistogramPanel()
        self.hist_panel.setFixedWidth(320)
        self.add_dock("Histograms", self.hist_panel, QtCore.Qt.RightDockWidgetArea)
        self.compare = CompareController(self)
        self.picking = PickingController(self)
        self.mesh = MeshController(self)
        self.section = SectionController(self)
        self.loading = LoadController(self)
        self.tides = TidesController(self)  # section 5: tidal_fraction, open a tidal file
        # a fixed height: Cancel and the progress bars coming and going would resize (render) the map
        bar = self.statusBar()
        bar.setFixedHeight(max(bar.sizeHint().height(), self.mesh.cancel_button.sizeHint().height() + 6))
        self._build_menu()
        self.frame.provider = self.decorations
        # None: the bundled grid; several files: blended (meshviz gui --bathymetry A --bathymetry B)
        self.loading.open(o.bathymetry, self.bbox, self.coastline_path,
                          blend=None if o.blend_km is None else float(o.blend_km) * 1e3)
        self.map_timer = QtCore.QTimer(self)
        self.map_timer.setInterval(30)
        self.map_timer.timeout.connect(lambda: self.frame.view_imported() and self.build_map())
        self.map_timer.start()

    @property
    def plotter(self):
        """The map's VTK view (pyvistaqt QtInteractor); None until :meth:`build_map`."""
        return self.frame.plotter

    def build_map(self) -> None:
        """Make the map's VTK view (GUI thread): when its import has finished on its thread, or
        at once when a caller needs it (``wait_*``)."""
        self.map_timer.stop()
        if self.plotter is not None:
            return
        pl = self.frame.build_view()
        # beyond the grid is no data: the layers' no-data colour, so the map past its edge is not blank
        pl.set_background(NODATA_COLOUR)
        pl.enable_parallel_projection()
        pl.enable_2d_style()
        # drawing order is enough for layers at fixed heights; OIT costs frames (docs/performance.md)
        pl.renderer.SetUseOIT(False)
        for layer in self.layers.values():
            layer.plotter = pl
        pl.ren_win.AddObserver("StartEvent", self._before_render)
        pl.ren_win.AddObserver("EndEvent", lambda *a: setattr(self, "_last_render", time.perf_counter()))
        self.picking.attach(pl)
        if self._opened_early is not None:
            args, self._opened_early = self._opened_early, None
            self.bathymetry_opened(*args)

    # ================================================================ construction =============
    def add_dock(self, title: str, widget, area) -> QtWidgets.QDockWidget:
        """Put ``widget`` in a dock titled ``title`` (View menu toggles it), inside a scroll
        area: content taller than the dock scrolls instead of making the window grow."""
        dock = QtWidgets.QDockWidget(title, self)
        dock.setObjectName(f"dock_{title}")
        scroll = QtWidgets.QScrollArea()
        scroll.setWidgetResizable(True)
        scroll.setFrameShape(QtWidgets.QFrame.NoFrame)
        scroll.setHorizontalScrollBarPolicy(QtCore.Qt.ScrollBarAlwaysOff)
        scroll.setWidget(widget)
        dock.setWidget(scroll)
        self.addDockWidget(area, dock)
        self.docks[title] = dock
        return dock

    def _build_layer_dock(self) -> None:
        self.layer_panel = LayerPanel(self.layers)
        self.layer_panel.setFixedWidth(340)
        self.layer_panel.visibility_changed.connect(self.set_layer_visible)
        self.layer_panel.opacity_changed.connect(self.set_layer_opacity)
        self.layer_panel.cmap_changed.connect(self.set_layer_cmap)
        self.add_dock("Layers", self.layer_panel, QtCore.Qt.LeftDockWidgetArea)

    def _build_menu(self) -> None:
        mb = self.menuBar()
        fm = mb.addMenu("&File")
        for text, slot in (("Open bathymetry…", self._ask_open_bathymetry),
                           ("Add bathymetry…", self._ask_add_bathymetry),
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
        vm.addAction("Mesh this view", lambda: self.mesh.mesh_view())
        vm.addAction("3-D prisms", self.section.open_prisms)
        vm.addAction("Draw a vertical section", self.section.start_section)
        vm.addSeparator()
        for dock in self.docks.values():
            vm.addAction(dock.toggleViewAction())

    # ================================================================ status / errors ==========
    def status(self, text: str, error: bool = False) -> None:
        self.status_label.setText(text, error)

    def report_error(self, title: str, message: str) -> None:
        self.errors.append(message)
        self.status(f"{title}: {message.splitlines()[0]}", error=True)
        if self.interactive_errors:
            QtWidgets.QMessageBox.critical(self, title, message)

    # ================================================================ data ======================
    def open_bathymetry(self, path, bbox=None, raise_errors: bool = False, wait: bool = False) -> bool:
        """Load and prepare a bathymetry file (None: the bundled ETOPO-5 cut) in the background;
        on failure keep the current one.

        ``wait`` blocks until it is ready and returns whether it loaded; otherwise returns True
        once the request is made (:class:`~meshviz.ui.controllers.loading.LoadController`).
        """
        return self.loading.open(path, bbox if bbox is not None else self.bbox, self.coastline_path,
                                 raise_errors, wait)

    def add_bathymetry(self, path, blend_km: float | None = None, wait: bool = False) -> bool:
        """Blend a further bathymetry file over the sources shown, in the background: it wins
        where it has data, over a band of ``blend_km`` km (None: 3 cells of the coarser grid;
        0: a hard switch), through the core's mosaic (:mod:`meshviz.core.inputs.mosaic`). A failure
        is reported in one dialog and keeps everything as it is."""
        if self.prepared is None:
            return self.open_bathymetry(path, wait=wait)
        return self.loading.open((*self.bathymetry_paths, str(path)), self._sources_bbox(),
                                 self.coastline_path, False, wait,
                                 None if blend_km is None else float(blend_km) * 1e3)

    def reopen_bathymetry(self, wait: bool = False) -> bool:
        """Read the sources shown again (a new domain: CRS, grid spacing)."""
        return self.loading.open(self.bathymetry_paths or None, self._sources_bbox(),
                                 self.coastline_path, False, wait, self.loading.blend)

    def _sources_bbox(self):
        """The region the sources shown were read with (the window's own before any)."""
        return self.loading.bbox if self.bathymetry_paths else self.bbox

    def open_coastline(self, path, wait: bool = False) -> bool:
        """Cut the sea with the land of a coastline file (None: back to the 0 m isobath), in the
        background; a failure is reported and keeps the current sea."""
        return self.loading.open(self.bathymetry_paths or None, self._sources_bbox(),
                                 None if path is None else str(path), False, wait,
                                 self.loading.blend)

    def bathymetry_opened(self, path, prepared, coastline_path, coastline) -> None:
        """A bathymetry (and coastline) is prepared: everything starts again from it (once the
        map's view exists). ``path``: the file, or the sources blended in priority order."""
        if self.plotter is None:
            self._opened_early = (path, prepared, coastline_path, coastline)
            return
        self.mesh.stop()
        self.tasks.cancel()
        for layer in self.layers.values():
            layer.close()
        self.prepared = prepared
        self.bathymetry_paths = tuple(str(p) for p in as_sources(path))
        self.bathymetry_path = self.bathymetry_paths[0]
        self.coastline_path, self.coastline = coastline_path, coastline
        self.metrics.reset()
        self.mesh.reset()
        self.compare.reset()
        self.picking.reset()
        self.hist_panel.clear()
        self.pieces = ()
        self.set_camera(self.camera_name, render=False)
        names = sources_text(self.bathymetry_paths)
        self.setWindowTitle(f"meshviz — {names}")
        self.status(f"{names}: grid {prepared.grid.shape[1]}×{prepared.grid.shape[0]}, "
                    f"{len(prepared.sea.rings)} rings")
        self.loading.show_warnings()  # what the readers and the blend warned about
        self.refresh(("bathymetry", "boundary", "graticule", "tides"))
        self.metrics.start()

    def wait_loaded(self, timeout_s: float = 300.0) -> bool:
        """Process events until the bathymetry being opened is ready; True when one is loaded."""
        self.build_map()
        app = QtWidgets.QApplication.instance()
        end = time.perf_counter() + timeout_s
        while self.loading.busy and time.perf_counter() < end:
            app.processEvents(QtCore.QEventLoop.AllEvents, 50)
            time.sleep(0.005)
        return self.prepared is not None and not self.loading.busy

    # ================================================================ what is shown =============
    @property
    def result(self):
        """The newest mesh shown (a region when one is shown), or None."""
        g = self.shown_geometry()
        return None if g is None else g.result

    def shown_geometry(self):
        """The geometry whose histograms and gauges are shown (newest piece on the map)."""
        return self.compare.shown() or self.mesh.shown_geometry()

    def set_pieces(self) -> None:
        """The meshes on the map for what is shown (current / A / B), and their layers."""
        slot = self.compare.shown()
        self.pieces = (Piece(slot),) if slot is not None else self.mesh.pieces()
        self.refresh(MESH_VIEW_LAYERS)
        self.section.source_changed()

    def view_box_km(self):
        return tuple(v * KM for v in view_box(self.plotter))

    def scene(self, scale: float = 1.0) -> Scene:
        return Scene(self.prepared, self.metrics.metric_field, self.pieces, self.result,
                     self.view_box_km(), tuple(self.plotter.window_size), scale)

    def refresh(self, names=None, scale: float = 1.0) -> None:
        """Bring the visible layers ``names`` up to date: cheap parts now, the rest by workers."""
        if self.prepared is None or self.plotter is None:
            return
        sc = self.scene(scale)
        extra = self.mesh.extra_pieces()
        for n in names or LAYER_NAMES:
            layer = self.layers[n]
            if not layer.visible:
                continue
            # the wireframe also draws the finished tiles of a running tiled mesh
            sn = replace(sc, pieces=sc.pieces + extra) if n == "mesh" and extra else sc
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
        """Render once after the current events (coalesces several layer updates), and not
        sooner than :data:`RENDER_GAP_S` after the last render."""
        self.frame.update()
        if not self.render_timer.isActive():
            wait = self._last_render + RENDER_GAP_S - time.perf_counter()
            self.render_timer.start(max(0, int(1e3 * wait)))

    # ================================================================ layers ====================
    def set_layer_visible(self, name: str, on: bool) -> None:
        layer = self.layers[name]
        layer.set_visible(on)
        self.layer_panel.set_checked(name, on)
        self._colour_bar_room()
        if on:
            self.refresh((name,))
        self.render_soon()

    def _colour_bar_room(self) -> None:
        """One column of colour bars beside the map for up to two, else two (the map takes the
        rest of the room)."""
        bars = sum(lay.visible and lay.has_legend for lay in self.layers.values())
        self.frame.set_columns(1 if bars <= 2 else 2)

    def set_layer_opacity(self, name: str, value: float) -> None:
        self.layers[name].set_opacity(value)
        self.render_soon()

    def set_layer_cmap(self, name: str, cmap: str) -> None:
        self.layers[name].set_cmap(cmap)
        self.refresh((name,))

    def show_only(self, names) -> None:
        names = parse_layers(names)
        for n in LAYER_NAMES:
            self.set_layer_visible(n, n in names)

    # ================================================================ camera ====================
    def set_camera(self, name: str, render: bool = True) -> None:
        """Frame the bookmark ``name``; before the bathymetry is loaded, once it is."""
        if name not in BOOKMARKS:
            raise ParameterError(f"unknown camera {name!r} (known: {', '.join(BOOKMARKS)})")
        self.camera_name = name
        if self.prepared is None or self.plotter is None:
            return
        # the whole sea is framed without a margin (beyond its box the grid may end)
        self.frame_box(bookmark_box(name, self.prepared), 0.0 if name == "full" else 0.03, render)

    def frame_box(self, box_m, margin: float = 0.03, render: bool = True) -> None:
        """Show the projected box ``box_m`` (x0, x1, y0, y1 metres) and ``margin`` of it around,
        the map filling the room beside the docks: the box is widened (or heightened) to the
        room's shape, within the grid as far as the grid reaches and beyond it (drawn as no
        data) where the grid is narrower than the room."""
        g = self.prepared.grid if self.prepared is not None else None
        limit = (g.x[0], g.x[-1], g.y[0], g.y[-1]) if g is not None else None
        aspect = self.frame.room_aspect()
        box = fill_box(fill_box(box_m, margin, aspect, limit), 0.0, aspect)
        self.frame.set_aspect(None)
        zoom_to_box(self.plotter, box, 0.0)
        self._view_settled()
        if render:
            self.plotter.render()

    def _camera_state(self):
        cam = self.plotter.camera
        return (cam.GetFocalPoint(), cam.GetParallelScale(), tuple(self.plotter.window_size))

    def _before_render(self, obj, event) -> None:
        # a camera set before any data keeps VTK's default clipping range (0.01–1000 m): every layer clipped
        self.plotter.renderer.ResetCameraClippingRange()
        state = self._camera_state()
        if state != self._cam_state:
            self._cam_state = state
            self.view_timer.start()

    def _view_settled(self) -> None:
        self.view_timer.stop()
        self._cam_state = self._camera_state()
        self.refresh(VIEW_LAYERS)
        self.mesh.view_changed()

    # ================================================================ decorations ==============
    def decorations(self) -> Decorations:
        if self.prepared is None or self.plotter is None:
            return Decorations(banner=self.loading.banner or "preparing the map…")
        vb = self.view_box_km()
        legends = [lg for n in LAYER_NAMES if (lg := self.layers[n].legend()) is not None]
        w_px = self.plotter.window_size[0]
        cx, cy = 0.5 * (vb[0] + vb[1]) / KM, 0.5 * (vb[2] + vb[3]) / KM
        k = x_scale(self.prepared.projector, cx, cy)
        km, px = scale_bar_length(vb[1] - vb[0], w_px, k)
        banner, kind = self.mesh.banner()
        return Decorations(self.layers["graticule"].labels(vb), legends, km, px, banner, kind,
                           north_angle(self.prepared.projector, cx, cy))

    def caption_text(self) -> str:
        """Layers, parameters (tides too), counts, β and γ of what the map shows (export
        captions); a mesh made with other parameters says which."""
        shown = [n for n in LAYER_NAMES if self.layers[n].visible]
        parts = [f"layers: {', '.join(shown)}", describe_params(self.params)]
        g = self.shown_geometry()
        if g is not None:
            r = g.result
            q = gauges_of(r)
            region = self.mesh.region
            where = ("view mesh " + box_text(region) if g is self.mesh.region_geometry and region
                     else f"mesh {self.compare.showing}" if self.compare.showing != "current" else "mesh")
            if g is self.mesh.pass_geometry:
                where += f" (pass {r.number}{'' if r.final else ', not final'})"
            diff = differences(r.params, self.params)
            if diff:
                where += " (other parameters: " + ", ".join(diff) + ")"
            parts.append(f"{where}: {r.mesh.n_vertices:,} vertices, {r.mesh.n_elements:,} elements, "
                         f"β {q.beta.mean():.3f}, γ {q.gamma.mean():.3f}"
                         + (f" ({q.label} metric)" if q.label else ""))
        return "  |  ".join(parts)

    # ================================================================ lifetime ==================
    def wait_idle(self, timeout_s: float = 60.0) -> bool:
        """Process events until no background computation is running (tests, exports)."""
        self.build_map()
        ok = self.tasks.wait(timeout_s)
        QtWidgets.QApplication.instance().processEvents()
        if self.render_timer.isActive():
            self.render_timer.stop()
            self.plotter.render()
        return ok

    def wait_for_mesh(self, timeout_s: float = 600.0) -> bool:
        """Process events until no mesh or computation is pending (True) or the timeout (False)."""
        self.build_map()
        app = QtWidgets.QApplication.instance()
        t0 = time.perf_counter()
        while self.mesh.busy or self.tasks.busy():
            app.processEvents(QtCore.QEventLoop.AllEvents, 50)
            time.sleep(0.01)
            if time.perf_counter() - t0 > timeout_s:
                return False
        return self.wait_idle(max(1.0, timeout_s - (time.perf_counter() - t0)))

    def closeEvent(self, event):  # noqa: N802
        self.map_timer.stop()
        self.mesh.stop()
        self.view_timer.stop()
        self.tasks.cancel()
        self.section.close()
        if self.plotter is not None:
            for layer in self.layers.values():
                layer.close()
            self.plotter.close()
        super().closeEvent(event)


#: Names kept on the window — the tests, :func:`meshviz.ui.launch.launch`, the scripts and the
#: issue's check drive the window by them — each forwarded to the controller that holds it.
FORWARDED = {
    **{n: f"metrics.{n}" for n in ("metric_field", "predicted", "set_metric_params", "apply_preset",
                                   "set_params", "last_metric_seconds", "last_preview_seconds")},
    "_metric_seconds": "metrics.metric_seconds",
    **{n: f"mesh.{n}" for n in ("runner", "debounce", "full_geometry", "region", "region_geometry",
                                 "tile_pieces", "start_mesh", "mesh_view", "clear_region",
                                 "cancel_mesh", "schedule_mesh", "cancel_button")},
    **{n: f"compare.{n}" for n in ("slots", "keep_slot", "show_slot", "save_slot_report")},
    **{n: f"picking.{n}" for n in ("picked", "pick_xy", "readout_at_lonlat", "info_panel",
                                    "readout_label", "_on_press", "_on_release")},
    **{n: f"section.{n}" for n in ("prisms", "open_prisms", "start_section", "set_section",
                                    "clear_section")},
    "section_click": "section.click",
    "section_line": "section.line",
}


def _forward(path: str) -> property:
    ctrl, attr = path.split(".")
    return property(lambda self: getattr(getattr(self, ctrl), attr),
                    lambda self, value: setattr(getattr(self, ctrl), attr, value),
                    doc=f"``{path}`` (kept on the window).")


for _name, _path in FORWARDED.items():
    setattr(MainWindow, _name, _forward(_path))
