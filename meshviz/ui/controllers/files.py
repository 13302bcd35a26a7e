"""The File menu of the main window: bathymetry (open, add), parameter files, mesh export, screenshots.

A mixin of :class:`meshviz.ui.app.MainWindow` (it uses the window's state and ``report_error``);
every action reports failures in a dialog and the status bar and returns False, never raising
out of a Qt slot.
"""

from __future__ import annotations

import re

import numpy as np
from qtpy import QtCore, QtGui, QtWidgets

from meshviz.core.errors import MeshvizError, ParameterError, one_line
from meshviz.core.geo.projection import resolve_crs
from meshviz.core.io.atomic import atomic_path

from ..model.paramsio import load_params, save_params
from ..widgets.png import qimage_array, write_png

#: The open dialog's filter for bathymetry grids.
NETCDF_FILTER = "netCDF (*.nc *.nc4 *.grd);;All files (*)"


def export_filter() -> str:
    """The save dialog's filter: one entry per format of the core's registry, by its suffixes."""
    from meshviz.core.io import FORMATS

    rows = [f"{re.split(r'[:,(]| with | in ', f.description)[0].strip()} (*{' *'.join(f.suffixes)})"
            for f in FORMATS.values() if f.suffixes and not f.companion]
    return ";;".join(rows + ["All files (*)"])


class FileActions:
    """File menu actions (mixed into MainWindow)."""

    # -- bathymetry and parameters -----------------------------------------------------------------
    def _ask_open(self, title: str, file_filter: str, then) -> None:
        """Ask for a file to open; ``then(path)`` when one is chosen."""
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, title, "", file_filter)
        if path:
            then(path)

    def _ask_open_bathymetry(self):
        self._ask_open("Open bathymetry", NETCDF_FILTER, self.open_bathymetry)

    def _ask_add_bathymetry(self):
        self._ask_open("Add bathymetry (wins where it has data)", NETCDF_FILTER, self.add_bathymetry)

    def _ask_open_coastline(self):
        self._ask_open("Open coastline (land polygons or coastline lines, lon/lat)",
                       "Vector files (*.shp *.gpkg *.geojson *.json *.gmt);;All files (*)",
                       self.open_coastline)

    def _ask_load_params(self):
        self._ask_open("Load parameters", "TOML (*.toml)", self.load_params_file)

    def load_params_file(self, path) -> bool:
        """Read a parameter file (the core's reader) and apply it; False, with a dialog, when the
        file or one of its values (the CRS too) cannot be used — the current parameters stay."""
        try:
            params = load_params(path)
            # a CRS the file names is checked whether or not the bathymetry has loaded yet; the
            # default one (UTM or polar) needs the grid's box
            box = None if self.prepared is None else self.prepared.bathymetry.bbox
            if params.domain.crs is not None or (params.domain != self.params.domain
                                                 and box is not None):
                try:
                    resolve_crs(params.domain.crs, box)
                except MeshvizError as exc:  # the core's message names the CRS, not the file
                    raise ParameterError(f"{path}: {exc}") from None
        except MeshvizError as exc:
            self.report_error("Cannot load parameters", str(exc))
            return False
        # the grid being read was prepared with the old domain (CRS, grid spacing): read it again
        stale = self.loading.pending if (params.domain != self.params.domain
                                         and self.loading.busy) else None
        self.set_params(params)
        if stale is not None:
            self.loading.restart(stale)  # (set_params may have asked for a reopen meanwhile)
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

    # -- mesh and reports --------------------------------------------------------------------------
    def _ask_export_mesh(self):
        if self.result is None:
            self.report_error("Export mesh", "no mesh yet")
            return
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export mesh", "mesh.nc", export_filter())
        if path:
            self.export_mesh(path)

    def export_mesh(self, path) -> bool:
        """Write the newest finished mesh (the "Mesh this view" region when one is shown; not a
        pass or the sea in view meshed first, which are parts of a mesh being made) as ``meshviz
        mesh`` writes it: the same node and face data and boundary segments
        (:func:`meshviz.core.outputs.run_outputs`), in the format the file name selects."""
        from meshviz.core.outputs import run_outputs

        g = self.mesh.current_geometry()
        r = None if g is None else g.result
        if r is None:
            self.report_error("Export mesh", "no mesh yet")
            return False
        try:
            run_outputs(r).write(path)
        except MeshvizError as exc:
            self.report_error("Cannot export mesh", str(exc))
            return False
        self.status(f"mesh written to {path}")
        return True

    # -- screenshots -------------------------------------------------------------------------------
    def _ask_map_screenshot(self):
        scale, ok = QtWidgets.QInputDialog.getItem(self, "Map screenshot", "scale",
                                                   ["1", "2", "3", "4"], 0, False)
        if not ok:
            return
        caption = QtWidgets.QMessageBox.question(self, "Map screenshot", "Add a caption line?") \
            == QtWidgets.QMessageBox.Yes
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export map screenshot", "map.png", "PNG (*.png)")
        if path:
            self.save_map_screenshot(path, int(scale), caption)

    def _ask_window_screenshot(self):
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export window screenshot", "window.png", "PNG (*.png)")
        if path:
            self.save_window_screenshot(path)

    def vtk_image(self, scale: int = 1) -> np.ndarray:
        """(h, w, 3) uint8 of the VTK view alone at ``scale``×. Layers drawn as textures are
        re-planned at that density first, so a magnified export is not a blown-up texture."""
        from ..layers import CellsLayer

        scale = int(scale)
        rastered = [n for n, lay in self.layers.items()
                    if isinstance(lay, CellsLayer) and lay.visible and "raster" in lay.modes()]
        if scale > 1 and rastered:
            self.refresh(rastered, scale=scale)
            self.wait_idle()
        self.plotter.render()
        img = np.asarray(self.plotter.screenshot(None, return_img=True, scale=scale))
        if scale > 1 and rastered:
            self.refresh(rastered, scale=1.0)
        return img

    def map_image(self, scale: int = 1, caption: bool = False) -> np.ndarray:
        """(h, w, 3) uint8: the map with its graticule labels, colour bars and scale bar at
        ``scale``× (the layout of the screen), and the caption line below when ``caption``."""
        self.wait_idle()
        qimg = self.frame.render_image(self.vtk_image(scale), scale,
                                       self.caption_text() if caption else None)
        return qimage_array(qimg)

    def save_map_screenshot(self, path, scale: int = 1, caption: bool = False) -> bool:
        try:
            img = self.map_image(scale, caption)
            write_png(path, img)
        except (MeshvizError, OSError, RuntimeError, ValueError) as exc:
            self.report_error("Cannot save screenshot", f"{path}: {exc}")
            return False
        self.status(f"map screenshot written to {path} ({img.shape[1]}×{img.shape[0]})")
        return True

    def save_window_screenshot(self, path) -> bool:
        """The whole window (panels too); the map frame is painted in from its own render."""
        self.wait_idle()
        pix = self.grab()
        frame = self.frame.render_image(self.vtk_image(1), 1)
        painter = QtGui.QPainter(pix)
        at = self.frame.mapTo(self, self.frame.used_rect().topLeft())
        painter.drawImage(QtCore.QPointF(at.x(), at.y()), frame)
        painter.end()
        try:
            with atomic_path(path) as tmp:
                if not pix.save(str(tmp), "PNG"):
                    raise OSError("could not write PNG")
        except MeshvizError as exc:
            self.report_error("Cannot save screenshot", one_line(exc))
            return False
        self.status(f"window screenshot written to {path}")
        return True
