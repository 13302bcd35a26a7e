"""``meshviz gui``: open the window, or render one figure headless and return."""

from __future__ import annotations

import sys
from dataclasses import replace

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


def launch(preset=None, bathymetry=None, bbox=None, params_file=None, layers=None,
           camera=None, screenshot=None, scale=1, crs=None, caption=False, view_bbox=None,
           tides=None, coastline=None, blend_km=None, grid_spacing_km=None) -> int:
    """Open the meshviz window, or render one screenshot of the map and return.

    Parameters
    ----------
    preset : {"coarse", "fine"}, optional
        Starting parameters (Table 1); ``params_file`` (TOML) overrides them. Default: the
        file's ``preset`` key, else coarse.
    bathymetry : path or sequence of paths, optional
        netCDF bathymetry, or several blended in priority order (the first sets the domain,
        each later one wins where it has data, :mod:`meshviz.core.inputs.mosaic`); default: the
        bundled ETOPO-5 cut.
    bbox : (west, east, south, north), optional
        Degrees: the part of the bathymetry loaded (the whole map).
    params_file : path, optional
        TOML with [metric] / [domain] / [mesher] sections (and optional ``preset``).
    layers : str or iterable of str, optional
        Layers shown (comma-separated or a list); default bathymetry, mesh, boundary, graticule.
    camera : str, optional
        Bookmark (:data:`meshviz.ui.cameras.BOOKMARKS`).
    screenshot : path, optional
        Write a PNG of the map and return 0 without entering the event loop; waits for the mesh
        first when ``layers`` include mesh, beta, gamma or ellipses.
    scale : int
        Screenshot magnification (1–4).
    crs : str, optional
        Target CRS (overrides the parameters').
    caption : bool
        Add a caption line (layers, parameters, counts, β, γ) under the screenshot.
    view_bbox : (west, east, south, north), optional
        Degrees: mesh only this region ("Mesh this view"), not the whole map; with no
        ``camera`` the view frames it.
    tides : TideParams, optional
        Tidal file and parameters (section 5; overrides the parameters').
    coastline : path, optional
        Land polygons or coastline lines cutting the sea (see :mod:`meshviz.core.inputs.coastline`).
    blend_km : float, optional
        With several bathymetries: the band over which a later one fades in, km (None: 3 cells
        of the coarser grid; 0: a hard switch).
    grid_spacing_km : float, optional
        Spacing of the projected grid, km (overrides the parameters'; None: theirs, else the
        bathymetry's finest).

    Returns
    -------
    int
        The exit code: the QApplication's, or 0 after a screenshot.

    Raises
    ------
    MeshvizError
        Bad preset, parameters, layers, camera, box or bathymetry; in screenshot mode also a
        failed mesh.
    """
    from .app import MainWindow, parse_layers
    from .widgets.png import write_png

    if preset is not None and preset not in PRESETS:
        raise ParameterError(f"unknown preset {preset!r} (known: {', '.join(PRESETS)})")
    from .model.paramsio import load_params

    params = load_params(params_file, preset) if params_file else PRESETS[preset or "coarse"]
    if tides is not None:
        params = replace(params, tides=tides)
    if crs:
        params = replace(params, domain=replace(params.domain, crs=crs))
    if grid_spacing_km is not None:
        params = replace(params, domain=replace(params.domain, grid_spacing=float(grid_spacing_km) * 1e3))
    shown = parse_layers(layers)
    if camera is not None and camera not in BOOKMARKS:
        raise ParameterError(f"unknown camera {camera!r} (known: {', '.join(BOOKMARKS)})")
    if screenshot is not None and not (float(scale).is_integer() and 1 <= scale <= 8):
        raise ParameterError(f"scale must be an integer in 1..8, got {scale!r}")
    view_bbox = _check_box(view_bbox, "the view box")
    app = _application()
    headless = screenshot is not None
    needs_mesh = bool(set(shown) & set(MESH_LAYERS))
    # With a view box only the region is meshed: the whole map is not meshed by itself.
    auto = (not headless or needs_mesh) and view_bbox is None
    if blend_km is not None and not isinstance(bathymetry, (list, tuple)):
        raise ParameterError("--blend needs two or more --bathymetry files")
    if isinstance(bathymetry, (list, tuple)):
        bathymetry = tuple(str(p) for p in bathymetry)
    win = MainWindow(params, bathymetry, bbox, shown, auto_mesh=auto, interactive_errors=not headless,
                     coastline=coastline, blend_km=blend_km)
    if headless:  # the figure is the map alone: give it the room of the panels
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
    _frame(win, camera, view_bbox)
    if view_bbox is not None and (not headless or needs_mesh):
        win.mesh_view(view_bbox)
    if not headless:
        return app.exec()
    try:
        if needs_mesh:
            if view_bbox is None:
                win.start_mesh()
            win.wait_for_mesh()
            if win.result is None:
                raise MeshvizError(win.errors[-1] if win.errors else "meshing did not finish")
        app.processEvents()
        _frame(win, camera, view_bbox)
        win.wait_idle()
        write_png(screenshot, win.map_image(int(scale), caption=caption))
    finally:
        win.close()
        app.processEvents()
    return 0


def _frame(win, camera, view_bbox) -> None:
    if camera is None and view_bbox is not None:
        from .cameras import lonlat_box_to_xy

        win.frame_box(lonlat_box_to_xy(win.prepared.projector, view_bbox))
    else:
        win.set_camera(camera or "full")
