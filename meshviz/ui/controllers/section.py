"""The 3-D prisms window and the vertical section drawn on the map by two clicks.

The extrusion and the section are computed by the prisms window's workers
(:mod:`meshviz.ui.widgets.prismwindow`); this controller opens that window, keeps it fed with the mesh shown,
and draws the section line on the map.
"""

from __future__ import annotations

import numpy as np

from .. import KM


class SectionController:
    """View → 3-D prisms and View → Draw a vertical section."""

    def __init__(self, window):
        self.window = window
        self.prisms = None       #: the PrismWindow, while open
        self.mode = False        #: the next clicks on the map are the section's end points
        self.points: list = []
        self.line = None         #: ((x0, y0), (x1, y1)) projected metres, or None
        self._actor = None

    def open_prisms(self):
        """View → 3-D prisms: the mesh shown, extruded to σ-levels, in its own window."""
        from ..widgets.prismwindow import PrismWindow

        if self.prisms is None:
            self.prisms = PrismWindow(self.window)
        self.prisms.show()
        self.prisms.raise_()
        self.prisms.source_changed()
        return self.prisms

    def source_changed(self) -> None:
        """The mesh shown changed: the prisms window (when open) extrudes the new one."""
        if self.prisms is not None and self.prisms.isVisible():
            self.prisms.source_changed()

    def start_section(self):
        """The next two clicks on the map draw the line of a vertical section."""
        self.mode = True
        self.points = []
        self.window.status("vertical section: click its two end points on the map")

    def click(self, x: float, y: float):
        """One end point of the section (projected metres)."""
        self.points.append((x, y))
        if len(self.points) < 2:
            self.window.status("vertical section: click its second end point")
            return
        self.mode = False
        self.set_section(*self.points[:2])

    def clear_section(self) -> None:
        """Remove the section line from the map."""
        if self._actor is not None:
            self.window.plotter.remove_actor(self._actor, render=False)
            self._actor = None
        self.line = None
        self.window.render_soon()

    def set_section(self, p0, p1):
        """Draw the section line (projected metres) and show the section in the prism window."""
        import pyvista as pv

        plotter = self.window.plotter
        self.line = (tuple(map(float, p0)), tuple(map(float, p1)))
        if self._actor is not None:
            plotter.remove_actor(self._actor, render=False)
        pts = np.array([[p0[0] * KM, p0[1] * KM, 0.45], [p1[0] * KM, p1[1] * KM, 0.45]])
        self._actor = plotter.add_mesh(pv.Line(pts[0], pts[1]), color="magenta",
                                       line_width=3, lighting=False, render=False,
                                       reset_camera=False, name="section")
        self.window.render_soon()
        self.open_prisms().show_section(self.line)

    def close(self) -> None:
        if self.prisms is not None:
            self.prisms.close()
