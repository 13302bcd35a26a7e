"""``meshviz gui``: open the window, or render one figure headless and return."""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace

from qtpy import QtWidgets

from meshviz.core.errors import MeshvizError, ParameterError
from meshviz.core.params import PRESETS

from . import qtcompat  # noqa: F401 (PySide6 6.12 None-refcount workaround, first
from .cameras import BOOKMARKS
from .layers import MESH_LAYERS

#: Window size of a headless figure (the map frame takes all of it).
HEADLESS_SIZE = (1200, 900)


def _application() -> QtWidgets.QApplication:
    app = QtWidgets.QApplication.instance()
    if app is None:
        app = QtWidgets.QApplication(sys.argv[:1])
    return app


def _check_box(box, what: str):
    if box is None:
        return None
    box = tuple(float(v) for v in box)
    if len(box) != 4 or not (box[0] < box[1] and box[2] < box[3]):
        raise ParameterError(f"{what} must be W E S N with W < E and S < N, got {box}")
    return box


@dataclass(frozen=True)
class LaunchOptions:
    """What ``meshviz gui`` opens, and the figure it renders headless.

    Attributes
    ----------
    preset : {"coarse", "fine"} or None
        Starting parameters (Table 1); ``params_file`` (TOML) overrides them. None: the file's
        ``preset`` key, else coarse.
    bathymetry, bbox, layers, coastline, blend_km
        What the window opens and shows, as :class:`~meshviz.ui.app.WindowOptions` (several
        bathymetries: each later one wins where it has data, :mod:`meshviz.core.inputs.mosaic`).
    params_file : path or None
        TOML with [metric] / [domain] / [mesher] sections (and optional ``preset``).
    camera : str or None
        Bookmark (:data:`meshviz.ui.cameras.BOOKMARKS`).
    screenshot : path or None
        Write a PNG of the map and return 0 without entering the event loop; waits for the mesh
        first when ``layers`` include mesh, beta, gamma or ellipses.
    scale : int
        Screenshot magnification (1–8).
    crs : str or None
        Target CRS (overrides the parameters').
    caption : bool
        Add a caption line (layers, parameters, counts, β, γ) under the screenshot.
    view_bbox : (west, east, south, north) or None
        Degrees: mesh only this region ("Mesh this view"), not the whole map; with no
        ``camera`` the view frames it.
    tides : TideParams or None
        Tidal file and parameters (section 5; overrides the parameters').
    grid_spacing_km : float or None
        Spacing of the projected grid, km (overrides the parameters'; None: theirs, else the
        bathymetry's finest).

    Raises
    ------
    ParameterError
        An unknown preset, layer or camera; a scale not an integer in 1..8 for a screenshot; a
        view box that is not W E S N; ``blend_km`` with one bathymetry.
    """

    preset: str | None = None
    bathymetry: object = None
    bbox: tuple | None = None
    params_file: object = None
    layers: tuple[str, ...] | str | None = None
    camera: str | None = None
    screenshot: object = None
    scale: int = 1
    crs: str | None = None
    caption: bool = False
    view_bbox: tuple | None = None
    tides: object = None
    coastline: object = None
    blend_km: float | None = None
    grid_spacing_km: float | None = None

    def __post_init__(self) -> None:
        from .app import parse_layers

        if self.preset is not None and self.preset not in PRESETS:
            raise ParameterError(f"unknown preset {self.preset!r} (known: {', '.join(PRESETS)})")
        object.__setattr__(self, "layers", parse_layers(self.layers))
        if self.camera is not None and self.camera not in BOOKMARKS:
            raise ParameterError(f"unknown camera {self.camera!r} (known: {', '.join(BOOKMARKS)})")
        if self.screenshot is not None and not (float(self.scale).is_integer() and 1 <= self.scale <= 8):
            raise ParameterError(f"scale must be an integer in 1..8, got {self.scale!r}")
        object.__setattr__(self, "view_bbox", _check_box(self.view_bbox, "the view box"))
        several = isinstance(self.bathymetry, (list, tuple))
        if self.blend_km is not None and not several:
            raise ParameterError("--blend needs two or more --bathymetry files")
        if several:
            object.__setattr__(self, "bathymetry", tuple(str(p) for p in self.bathymetry))

    @property
    def headless(self) -> bool:
        """A screenshot is rendered and the window closed, without the event loop."""
        return self.screenshot is not None

    @property
    def needs_mesh(self) -> bool:
        """A layer shown is drawn from a mesh."""
        return bool(set(self.layers) & set(MESH_LAYERS))


def launch(options: LaunchOptions | None = None) -> int:
    """Open the meshviz window, or render one screenshot of the map and return.

    Parameters
    ----------
    options : LaunchOptions, optional
        What to open and show; default: the bundled grid at the coarse preset, in a window.

    Returns
    -------
    int
        The exit code: the QApplication's, or 0 after a screenshot.

    Raises
    ------
    MeshvizError
        Bad parameters or bathymetry; in screenshot mode also a failed mesh.
    """
    from .app import MainWindow, WindowOptions

    o = options or LaunchOptions()
    params = _params(o)
    app = _application()
    # With a view box only the region is meshed: the whole map is not meshed by itself.
    auto = (not o.headless or o.needs_mesh) and o.view_bbox is None
    win = MainWindow(params, WindowOptions(o.bathymetry, o.bbox, o.layers, auto_mesh=auto,
                                           interactive_errors=not o.headless, coastline=o.coastline,
                                           blend_km=o.blend_km))
    if o.headless:  # the figure is the map alone: give it the room of the panels
        for dock in win.docks.values():
            dock.hide()
        win.resize(*HEADLESS_SIZE)
    win.show()
    app.processEvents()
    # the window is on screen; the bathymetry is read meanwhile (its progress on the map)
    if not win.wait_loaded():
        error = win.loading.error or "the bathymetry did not load"
        win.close()
        app.processEvents()
        raise MeshvizError(error)
    if not win.isVisible():  # closed while it loaded
        return 0
    _frame(win, o.camera, o.view_bbox)
    if o.view_bbox is not None and (not o.headless or o.needs_mesh):
        win.mesh_view(o.view_bbox)
    if not o.headless:
        return app.exec()
    try:
        _screenshot(app, win, o)
    finally:
        win.close()
        app.processEvents()
    return 0


def _params(o: LaunchOptions):
    """The parameters to start from: the preset or the parameter file, then the options'
    tides, CRS and grid spacing."""
    from .model.paramsio import load_params

    params = load_params(o.params_file, o.preset) if o.params_file else PRESETS[o.preset or "coarse"]
    if o.tides is not None:
        params = replace(params, tides=o.tides)
    if o.crs:
        params = replace(params, domain=replace(params.domain, crs=o.crs))
    if o.grid_spacing_km is not None:
        params = replace(params, domain=replace(params.domain, grid_spacing=float(o.grid_spacing_km) * 1e3))
    return params


def _screenshot(app, win, o: LaunchOptions) -> None:
    """Wait for what the figure shows (the mesh, when a layer needs one), frame it and write
    the PNG."""
    from .widgets.png import write_png

    if o.needs_mesh:
        if o.view_bbox is None:
            win.start_mesh()
        win.wait_for_mesh()
        if win.result is None:
            raise MeshvizError(win.errors[-1] if win.errors else "meshing did not finish")
    app.processEvents()
    _frame(win, o.camera, o.view_bbox)
    win.wait_idle()
    write_png(o.screenshot, win.map_image(int(o.scale), caption=o.caption))


def _frame(win, camera, view_bbox) -> None:
    if camera is None and view_bbox is not None:
        from .cameras import lonlat_box_to_xy

        win.frame_box(lonlat_box_to_xy(win.prepared.projector, view_bbox))
    else:
        win.set_camera(camera or "full")
