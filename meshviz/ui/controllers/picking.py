"""The mouse on the map: the cursor readout in the status bar and the picked element.

A move updates the readout (lon/lat, the metric there, β of the element under it); a click
(press and release within 3 pixels) picks the element, highlights it and describes it in the
"Element" dock — or, while a vertical section is being drawn, gives the section its end points.
"""

from __future__ import annotations

import numpy as np
from qtpy import QtCore

from .. import KM
from ..model.describe import element_info, format_info, format_readout, readout
from ..widgets.panels import InfoPanel, StatusLine


class PickingController:
    """Mouse observers on the map's interactor, the readout label and the "Element" dock."""

    def __init__(self, window):
        self.window = window
        self.picked = None   #: element_info of the picked element, or None
        self.cursor = None   #: readout under the cursor, or None
        self._highlight = None
        self._press_pos = None
        self.info_panel = InfoPanel()
        self.info_panel.setFixedWidth(320)
        window.add_dock("Element", self.info_panel, QtCore.Qt.RightDockWidgetArea)
        self.readout_label = StatusLine()  # repainted as the mouse moves, never laid out again
        self.readout_label.setObjectName("cursorReadout")
        self.readout_label.setFixedWidth(460)
        window.statusBar().addPermanentWidget(self.readout_label)

    def attach(self, plotter) -> None:
        """Listen to the mouse on the map's view (once it exists)."""
        iren = plotter.iren
        iren.add_observer("LeftButtonPressEvent", self._on_press)
        iren.add_observer("LeftButtonReleaseEvent", self._on_release)
        iren.add_observer("MouseMoveEvent", self._on_mouse_move)

    def reset(self) -> None:
        self.clear_highlight()
        self.picked = None

    # -- the readout -------------------------------------------------------------------------------
    def _world_xy(self):
        """The map point under the mouse, projected metres."""
        plotter = self.window.plotter
        pos = plotter.iren.interactor.GetEventPosition()
        ren = plotter.renderer
        ren.SetDisplayPoint(pos[0], pos[1], 0.0)
        ren.DisplayToWorld()
        x, y, z, w = ren.GetWorldPoint()
        if w:
            x, y = x / w, y / w
        return x / KM, y / KM

    def _on_mouse_move(self, obj, event):
        if self.window.prepared is None:
            return
        self._read(*self._world_xy())

    def _read(self, x: float, y: float):
        w = self.window
        self.cursor = readout(w.prepared, w.metrics.metric_field, w.shown_geometry(), x, y)
        self.readout_label.setText(format_readout(self.cursor))
        return self.cursor

    def readout_at_lonlat(self, lon: float, lat: float) -> dict | None:
        """What the status bar shows with the cursor at (lon, lat) degrees."""
        x, y = self.window.prepared.projector.forward(np.array([lon]), np.array([lat]))
        return self._read(float(x[0]), float(y[0]))

    # -- clicks ------------------------------------------------------------------------------------
    def _on_press(self, obj, event):
        self._press_pos = self.window.plotter.iren.interactor.GetEventPosition()

    def _on_release(self, obj, event):
        pos = self.window.plotter.iren.interactor.GetEventPosition()
        p0 = self._press_pos
        if p0 is not None and abs(pos[0] - p0[0]) + abs(pos[1] - p0[1]) <= 3:
            x, y = self._world_xy()
            section = self.window.section
            if section.mode:
                section.click(x, y)
            else:
                self.pick_xy(x, y)
        self._press_pos = None

    def pick_xy(self, x: float, y: float):
        """Pick the element containing (x, y) projected metres; highlight it and describe it."""
        w = self.window
        g = w.shown_geometry()
        if g is None or g.locator is None:
            return None
        e = g.locator.locate((x, y))
        self.clear_highlight()
        if e is None:
            self.info_panel.setText("no element here")
            self.picked = None
            w.render_soon()
            return None
        info = element_info(g.result, e)
        if g.dt is not None:  # the cfl layer's Δt_e, s
            info["dt"] = float(g.dt[e])
        self.picked = info
        self.info_panel.setText(format_info(info))
        import pyvista as pv

        tri = g.result.mesh.points[g.result.mesh.triangles[e]] * KM
        pts = np.column_stack([tri, np.full(3, 0.4)])
        poly = pv.PolyData(pts, faces=[3, 0, 1, 2])
        self._highlight = w.plotter.add_mesh(poly, color="magenta", opacity=0.8,
                                             show_edges=True, edge_color="black",
                                             line_width=3, lighting=False,
                                             reset_camera=False, render=False, name="picked")
        w.render_soon()
        return info

    def clear_highlight(self) -> None:
        if self._highlight is not None:
            self.window.plotter.remove_actor(self._highlight, render=False)
            self._highlight = None
