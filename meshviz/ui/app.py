"""The meshviz main window and :func:`launch` (the ``meshviz gui`` entry point)."""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from meshviz.core.bathymetry import default_asset_path, load
from meshviz.core.errors import MeshvizError, ParameterError
from meshviz.core.params import PRESETS, Params
from meshviz.core.pipeline import prepare

from . import KM, qtcompat  # noqa: F401 (PySide6 6.12 None-refcount workaround, first)
from .cameras import BOOKMARKS, bookmark_box, view_box, zoom_to_box
from .histogram import HistogramPanel
from .layers import GRID_LAYERS, LAYER_NAMES, MESH_LAYERS, Scene, create_layers
from .panels import InfoPanel, LayerPanel, ParameterPanel
from .paramsio import load_params, save_params
from .picking import TriangleLocator, element_info, format_info
from .tides_layer import TidesController
from .worker import MeshRunner

DEFAULT_LAYERS = ("bathymetry", "mesh", "boundary")
DEBOUNCE_MS = 300
#: Above this predicted size a parameter change does not start meshing by itself: the fine
#: preset (≈ 4.4 M elements from ETOPO-5) takes minutes and 2 GB; the user presses Remesh.
AUTO_MESH_LIMIT = 400_000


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


class MainWindow(QtWidgets.QMainWindow):
    """Map view (pyvistaqt), parameter / layer / histogram / info docks, status bar."""

    mesh_shown = QtCore.Signal(object)   # RunResult just drawn
    metric_shown = QtCore.Signal(float)  # seconds the metric-layer update took

    def __init__(self, params: Params | None = None, bathymetry=None, bbox=None, layers=None,
                 auto_mesh: bool = True, interactive_errors: bool = True, coastline=None):
        super().__init__()
        from pyvistaqt import QtInteractor

        self.setWindowTitle("meshviz")
        self.resize(1400, 900)
        self.params = params or PRESETS["coarse"]
        self.bbox = bbox
        self.coastline_path = None if coastline is None else str(coastline)
        self.interactive_errors = interactive_errors
        self.errors: list[str] = []
        self.prepared = None
        self.metric_field = None
        self.result = None
        self.previous_result = None
        self.locator = None
        self.picked = None
        self._highlight = None
        self.last_metric_seconds = None

        self.plotter = QtInteractor(self, auto_update=False, multi_samples=0)
        self.plotter.set_background("white")
        self.plotter.enable_parallel_projection()
        self.plotter.enable_2d_style()
        self.setCentralWidget(self.plotter)
        self.layers = create_layers(self.plotter)
        visible = parse_layers(layers)
        for name, layer in self.layers.items():
            layer.visible = name in visible

        self.runner = MeshRunner(self)
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_mesh)
        self.runner.failed.connect(self._on_mesh_failed)
        self.runner.busy_changed.connect(self._on_busy)
        self.debounce = QtCore.QTimer(self)
        self.debounce.setSingleShot(True)
        self.debounce.setInterval(DEBOUNCE_MS)
        self.debounce.timeout.connect(self.start_mesh)

        self._build_docks(auto_mesh)
        self._build_status()
        self._build_menu()
        self._install_picking()
        self.open_bathymetry(bathymetry if bathymetry is not None else default_asset_path(),
                             raise_errors=True)

    # ================================================================ construction =============
    def _build_docks(self, auto_mesh):
        self.param_panel = ParameterPanel(self.params.metric)
        self.param_panel.auto.setChecked(auto_mesh)
        self.param_panel.params_changed.connect(self.set_metric_params)
        self.param_panel.invalid.connect(lambda m: self.status(f"invalid parameters: {m}", error=True))
        self.param_panel.preset_requested.connect(self.apply_preset)
        self.param_panel.remesh_requested.connect(self.start_mesh)
        self.layer_panel = LayerPanel(self.layers)
        self.layer_panel.visibility_changed.connect(self.set_layer_visible)
        self.layer_panel.opacity_changed.connect(self.set_layer_opacity)
        self.layer_panel.cmap_changed.connect(self.set_layer_cmap)
        self.hist_panel = HistogramPanel()
        self.info_panel = InfoPanel()
        # fixed dock widths: the map view keeps its size when the panels' texts change
        for w in (self.hist_panel, self.info_panel):
            w.setFixedWidth(320)
        for w in (self.param_panel, self.layer_panel):
            w.setFixedWidth(340)
        self.docks = {}
        for title, w, area in (("Parameters", self.param_panel, QtCore.Qt.LeftDockWidgetArea),
                               ("Layers", self.layer_panel, QtCore.Qt.LeftDockWidgetArea),
                               ("Histograms", self.hist_panel, QtCore.Qt.RightDockWidgetArea),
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
        self.progress = QtWidgets.QProgressBar()
        self.progress.setMaximumWidth(220)
        self.progress.setVisible(False)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.cancel_button.clicked.connect(self.cancel_mesh)
        sb.addWidget(self.status_label, 1)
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
        for title, dock in self.docks.items():
            vm.addAction(dock.toggleViewAction())

    def _install_picking(self):
        iren = self.plotter.iren
        self._press_pos = None
        iren.add_observer("LeftButtonPressEvent", self._on_press)
        iren.add_observer("LeftButtonReleaseEvent", self._on_release)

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
    def open_bathymetry(self, path, bbox=None, raise_errors: bool = False) -> bool:
        """Load and prepare a bathymetry file; on failure keep the current one (False)."""
        bbox = bbox if bbox is not None else self.bbox
        QtWidgets.QApplication.setOverrideCursor(QtCore.Qt.WaitCursor)
        try:
            bathy = load(path, bbox)
            coastline = None
            if self.coastline_path:
                from meshviz.core.coastline import load_coastline

                coastline = load_coastline(self.coastline_path, bathy.bbox, bathy)
            prepared = prepare(bathy, self.params, coastline=coastline)
            _warm_projector(prepared.projector)
        except (MeshvizError, OSError, ValueError) as exc:
            if raise_errors and self.prepared is None:
                raise
            self.report_error("Cannot open bathymetry", f"{path}: {exc}" if str(path) not in str(exc) else str(exc))
            return False
        finally:
            QtWidgets.QApplication.restoreOverrideCursor()
        self.runner.cancel()
        for layer in self.layers.values():
            layer.close()
            if hasattr(layer, "grid"):
                layer.grid = None
        self.prepared = prepared
        self.result = self.previous_result = None
        self.locator = None
        self._clear_highlight()
        self.hist_panel.beta.clear()
        self.hist_panel.gamma.clear()
        self.bathymetry_path = str(path)
        self.metric_field = prepared.metric(self.params.metric, self.params.tides)
        self._update_layers(GRID_LAYERS + ("ellipses", "boundary", "tides"))
        self.set_camera("full", render=False)
        self.plotter.render()
        self.status(f"{Path(path).name}: grid {prepared.grid.shape[1]}×{prepared.grid.shape[0]}, "
                    f"{len(prepared.sea.rings)} rings")
        if self.param_panel.auto.isChecked():
            self.schedule_mesh()
        return True

    def scene(self) -> Scene:
        vb = view_box(self.plotter) if self.result is not None else None
        return Scene(self.prepared, self.metric_field, self.result, vb)

    def _update_layers(self, names) -> None:
        sc = self.scene()
        for n in names:
            layer = self.layers[n]
            if layer.visible or layer.actors:
                layer.update(sc)
                layer._dirty = False
            else:
                layer._dirty = True
        self._layout_bars()

    def _layout_bars(self) -> None:
        # stack the visible scalar bars along the right edge
        slots = [(0.86, 0.06), (0.86, 0.53), (0.72, 0.06), (0.72, 0.53), (0.58, 0.06), (0.58, 0.53)]
        i = 0
        for n in LAYER_NAMES:
            bar = self.layers[n]._bar()
            if bar is None:
                continue
            if self.layers[n].visible and i < len(slots):
                bar.SetPosition(*slots[i])
                bar.SetVisibility(True)
                i += 1
            else:
                bar.SetVisibility(False)

    # ================================================================ parameters ================
    def set_metric_params(self, mp) -> None:
        """Apply new metric parameters: metric layers now (GUI thread), the mesh debounced."""
        t0 = time.perf_counter()
        self.params = replace(self.params, metric=mp)
        self.metric_field = self.prepared.metric(mp, self.params.tides)
        names = GRID_LAYERS + (("ellipses",) if self.result is None else ())
        self._update_layers(names)
        self.plotter.render()
        self.last_metric_seconds = time.perf_counter() - t0
        pred = int(round(self.metric_field.density(self.prepared.sea_mask)))
        big = pred > AUTO_MESH_LIMIT
        self.status(f"metric updated in {1e3 * self.last_metric_seconds:.0f} ms; "
                    f"predicted ≈ {pred:,} elements"
                    + ("; too large to remesh automatically — press Remesh" if big else ""))
        self.metric_shown.emit(self.last_metric_seconds)
        if self.param_panel.auto.isChecked():
            if big:
                self.cancel_mesh()
            else:
                self.schedule_mesh()

    def apply_preset(self, name: str) -> None:
        self.set_params(PRESETS[name])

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
        self.debounce.stop()
        self.progress.setRange(0, 0)
        gen = self.runner.start(self.prepared, self.params)
        self.status(f"meshing (run {gen})…")
        return gen

    def cancel_mesh(self) -> None:
        self.debounce.stop()
        if self.runner.busy:
            self.runner.cancel()
            self.status("meshing cancelled")

    def _on_busy(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)

    def _on_progress(self, prog) -> None:
        if prog.total:
            self.progress.setRange(0, prog.total)
            self.progress.setValue(min(prog.step, prog.total))
        self.status(f"{prog.message}  ({prog.seconds:.1f} s)")

    def _on_mesh(self, result) -> None:
        self.previous_result = self.result
        self.result = result
        self.locator = None
        self._clear_highlight()
        self._update_layers(("mesh", "beta", "gamma", "boundary", "ellipses"))
        self.hist_panel.show_result(result)
        self.plotter.render()
        q = result.quality
        self.status(f"mesh: {result.mesh.n_vertices:,} vertices, {result.mesh.n_elements:,} "
                    f"elements, β {q.beta.mean():.3f}, γ {q.gamma.mean():.3f} "
                    f"({result.seconds.get('run', 0):.1f} s)")
        self.mesh_shown.emit(result)

    def _on_mesh_failed(self, message: str) -> None:
        self.report_error("Meshing failed", message)

    # ================================================================ layers ====================
    def set_layer_visible(self, name: str, on: bool) -> None:
        layer = self.layers[name]
        layer.set_visible(on)
        if on and (getattr(layer, "_dirty", True) or not layer.actors):
            layer.update(self.scene())
            layer._dirty = False
        self.layer_panel.set_checked(name, on)
        self._layout_bars()
        self.plotter.render()

    def set_layer_opacity(self, name: str, value: float) -> None:
        self.layers[name].set_opacity(value)
        self.plotter.render()

    def set_layer_cmap(self, name: str, cmap: str) -> None:
        layer = self.layers[name]
        layer.set_cmap(cmap)
        if not layer.actors and layer.visible:
            layer.update(self.scene())
        self._layout_bars()
        self.plotter.render()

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
        if self.result is not None and self.layers["ellipses"].visible:
            self.layers["ellipses"].update(self.scene())  # decimation follows the view
        if render:
            self.plotter.render()

    # ================================================================ picking ===================
    def _on_press(self, obj, event):
        self._press_pos = self.plotter.iren.interactor.GetEventPosition()

    def _on_release(self, obj, event):
        pos = self.plotter.iren.interactor.GetEventPosition()
        if self._press_pos is not None and abs(pos[0] - self._press_pos[0]) + abs(pos[1] - self._press_pos[1]) <= 3:
            ren = self.plotter.renderer
            ren.SetDisplayPoint(pos[0], pos[1], 0.0)
            ren.DisplayToWorld()
            x, y, z, w = ren.GetWorldPoint()
            if w:
                x, y = x / w, y / w
            self.pick_xy(x / KM, y / KM)
        self._press_pos = None

    def pick_xy(self, x: float, y: float):
        """Pick the element containing (x, y) projected metres; highlight it and describe it."""
        if self.result is None:
            return None
        if self.locator is None:
            self.locator = TriangleLocator(self.result.mesh.points, self.result.mesh.triangles)
        e = self.locator.locate((x, y))
        self._clear_highlight()
        if e is None:
            self.info_panel.setText("no element here")
            self.picked = None
            self.plotter.render()
            return None
        info = element_info(self.result, e)
        self.picked = info
        self.info_panel.setText(format_info(info))
        import pyvista as pv

        tri = self.result.mesh.points[self.result.mesh.triangles[e]] * KM
        pts = np.column_stack([tri, np.full(3, 0.4)])
        poly = pv.PolyData(pts, faces=[3, 0, 1, 2])
        self._highlight = self.plotter.add_mesh(poly, color="magenta", opacity=0.8,
                                                show_edges=True, edge_color="black",
                                                line_width=3, lighting=False,
                                                reset_camera=False, render=False, name="picked")
        self.plotter.render()
        return info

    def _clear_highlight(self):
        if self._highlight is not None:
            self.plotter.remove_actor(self._highlight, render=False)
            self._highlight = None

    # ================================================================ files =====================
    def _ask_open_bathymetry(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open bathymetry", "",
                                                        "netCDF (*.nc *.nc4 *.grd);;All files (*)")
        if path:
            self.open_bathymetry(path)

    def _ask_open_coastline(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(
            self, "Open coastline (land polygons or coastline lines, lon/lat)", "",
            "Vector files (*.shp *.gpkg *.geojson *.json *.gmt);;All files (*)")
        if path:
            self.open_coastline(path)

    def open_coastline(self, path) -> bool:
        """Cut the sea with the land of a coastline file (None: back to the 0 m isobath);
        on failure keep the current sea (False)."""
        previous = self.coastline_path
        self.coastline_path = None if path is None else str(path)
        if self.open_bathymetry(self.bathymetry_path):
            return True
        self.coastline_path = previous
        return False

    def _ask_load_params(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Load parameters", "", "TOML (*.toml)")
        if path:
            self.load_params_file(path)

    def load_params_file(self, path) -> bool:
        try:
            params = load_params(path)
        except MeshvizError as exc:
            self.report_error("Cannot load parameters", str(exc))
            return False
        self.set_params(params)
        self.status(f"parameters loaded from {path}")
        return True

    def _ask_save_params(self):
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Save parameters", "params.toml", "TOML (*.toml)")
        if path:
            self.save_params_file(path)

    def save_params_file(self, path) -> bool:
        try:
            save_params(path, self.params)
        except MeshvizError as exc:
            self.report_error("Cannot save parameters", str(exc))
            return False
        self.status(f"parameters saved to {path}")
        return True

    def _ask_export_mesh(self):
        if self.result is None:
            self.report_error("Export mesh", "no mesh yet")
            return
        path, _ = QtWidgets.QFileDialog.getSaveFileName(
            self, "Export mesh", "mesh.nc", "UGRID netCDF (*.nc);;Gmsh (*.msh);;VTK (*.vtu)")
        if path:
            self.export_mesh(path)

    def export_mesh(self, path) -> bool:
        from meshviz.core.io import write_mesh

        r = self.result
        if r is None:
            self.report_error("Export mesh", "no mesh yet")
            return False
        try:
            write_mesh(path, r.mesh, node_data={"metric": r.metric.tensor_at(r.mesh.points)},
                       face_data={"beta": r.quality.beta})
        except MeshvizError as exc:
            self.report_error("Cannot export mesh", str(exc))
            return False
        self.status(f"mesh written to {path}")
        return True

    def _ask_map_screenshot(self):
        scale, ok = QtWidgets.QInputDialog.getItem(self, "Map screenshot", "scale", ["1", "2", "4"], 0, False)
        if not ok:
            return
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export map screenshot", "map.png", "PNG (*.png)")
        if path:
            self.save_map_screenshot(path, int(scale))

    def _ask_window_screenshot(self):
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export window screenshot", "window.png", "PNG (*.png)")
        if path:
            self.save_window_screenshot(path)

    def map_image(self, scale: int = 1) -> np.ndarray:
        """(h, w, 3) uint8 image of the map view at ``scale``×."""
        self.plotter.render()
        return np.asarray(self.plotter.screenshot(None, return_img=True, scale=int(scale)))

    def save_map_screenshot(self, path, scale: int = 1) -> bool:
        try:
            img = self.map_image(scale)
            _write_png(path, img)
        except (OSError, RuntimeError, ValueError) as exc:
            self.report_error("Cannot save screenshot", f"{path}: {exc}")
            return False
        self.status(f"map screenshot written to {path} ({img.shape[1]}×{img.shape[0]})")
        return True

    def save_window_screenshot(self, path) -> bool:
        """The whole window (panels too); the GL map view is painted in from its own render."""
        pix = self.grab()
        img = self.map_image(1)
        qimg = QtGui.QImage(img.tobytes(), img.shape[1], img.shape[0], 3 * img.shape[1],
                            QtGui.QImage.Format_RGB888)
        painter = QtGui.QPainter(pix)
        geo = self.plotter.geometry()
        painter.drawImage(QtCore.QRectF(geo.x(), geo.y(), geo.width(), geo.height()), qimg)
        painter.end()
        ok = pix.save(str(path), "PNG")
        if not ok:
            self.report_error("Cannot save screenshot", f"{path}: could not write PNG")
            return False
        self.status(f"window screenshot written to {path}")
        return True

    # ================================================================ lifetime ==================
    def wait_for_mesh(self, timeout_s: float = 600.0) -> bool:
        """Process events until no mesh is pending (True) or the timeout (False)."""
        app = QtWidgets.QApplication.instance()
        t0 = time.perf_counter()
        while self.debounce.isActive() or self.runner.busy:
            app.processEvents(QtCore.QEventLoop.AllEvents, 50)
            time.sleep(0.01)
            if time.perf_counter() - t0 > timeout_s:
                return False
        app.processEvents()
        return True

    def closeEvent(self, event):  # noqa: N802
        self.debounce.stop()
        self.runner.cancel()
        self.runner.wait(5_000)  # a job inside a long MMG pass is a daemon thread: exit anyway
        for layer in self.layers.values():
            layer.close()
        self.plotter.close()
        super().closeEvent(event)


def _warm_projector(projector) -> None:
    """Create the projector's cached pyproj transformers on the GUI thread.

    Creating a pyproj Transformer for the first time on a QThreadPool thread crashed inside
    PROJ's ``proj_create`` (segfault, pyproj.libs libproj 9.5); built here once, the worker only
    uses them.
    """
    projector.forward(np.array([0.0]), np.array([50.0]))
    x, y = projector.forward(np.array([0.0]), np.array([50.0]))
    projector.inverse(x, y)
    try:
        projector.scale_factor(np.array([0.0]), np.array([50.0]))
    except Exception:  # noqa: BLE001 (best effort)
        pass


def _write_png(path, img: np.ndarray) -> None:
    img = np.ascontiguousarray(img[..., :3], dtype=np.uint8)
    h, w = img.shape[:2]
    qimg = QtGui.QImage(img.tobytes(), w, h, 3 * w, QtGui.QImage.Format_RGB888)
    if not qimg.save(str(path), "PNG"):
        raise OSError("could not write PNG")


def _application() -> QtWidgets.QApplication:
    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
    return app


def launch(preset=None, bathymetry=None, bbox=None, params_file=None, layers=None,
           camera=None, screenshot=None, scale=1, crs=None, tides=None, coastline=None) -> int:
    """Open the meshviz window, or render one screenshot of the map view and return.

    Parameters
    ----------
    preset : {"coarse", "fine"}, optional
        Starting parameters (Table 1); ``params_file`` (TOML) overrides them. Default: the
        file's ``preset`` key, else coarse.
    bathymetry : path, optional
        netCDF bathymetry; default: the bundled ETOPO-5 cut.
    bbox : (west, east, south, north), optional
        Degrees.
    params_file : path, optional
        TOML with [metric] / [domain] / [mesher] sections (and optional ``preset``).
    layers : str or iterable of str, optional
        Layers shown (comma-separated or a list); default bathymetry, mesh, boundary.
    camera : str, optional
        Bookmark: full, hebrides, anton-dohrn, irish-sea.
    screenshot : path, optional
        Write a PNG of the map view and return 0 without entering the event loop; waits for the
        mesh first when ``layers`` include mesh, beta, gamma or ellipses.
    scale : int
        Screenshot magnification (1, 2, 4).
    crs : str, optional
        Target CRS (overrides the parameters').
    tides : TideParams, optional
        Tidal file and parameters (section 5; overrides the parameters').
    coastline : path, optional
        Land polygons or coastline lines cutting the sea (see :mod:`meshviz.core.coastline`).

    Returns
    -------
    int
        The exit code: the QApplication's, or 0 after a screenshot.

    Raises
    ------
    MeshvizError
        Bad preset, parameters, layers, camera or bathymetry; in screenshot mode also a failed mesh.
    """
    if preset is not None and preset not in PRESETS:
        raise ParameterError(f"unknown preset {preset!r} (known: {', '.join(PRESETS)})")
    params = load_params(params_file, preset) if params_file else PRESETS[preset or "coarse"]
    if tides is not None:
        params = replace(params, tides=tides)
    if crs:
        params = replace(params, domain=replace(params.domain, crs=crs))
    shown = parse_layers(layers)
    if camera is not None and camera not in BOOKMARKS:
        raise ParameterError(f"unknown camera {camera!r} (known: {', '.join(BOOKMARKS)})")
    if screenshot is not None and int(scale) < 1:
        raise ParameterError(f"scale must be a positive integer, got {scale!r}")
    app = _application()
    headless = screenshot is not None
    needs_mesh = bool(set(shown) & set(MESH_LAYERS))
    win = MainWindow(params, bathymetry, bbox, shown, auto_mesh=not headless or needs_mesh,
                     interactive_errors=not headless, coastline=coastline)
    win.show()
    app.processEvents()
    win.set_camera(camera or "full")
    if not headless:
        return app.exec()
    try:
        if needs_mesh:
            win.start_mesh()
            win.wait_for_mesh()
            if win.result is None:
                raise MeshvizError(win.errors[-1] if win.errors else "meshing did not finish")
        app.processEvents()
        win.set_camera(camera or "full")
        img = win.map_image(int(scale))
        _write_png(screenshot, img)
    finally:
        win.close()
        app.processEvents()
    return 0
