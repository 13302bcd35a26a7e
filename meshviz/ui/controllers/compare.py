"""Compare two parameter sets: keep the mesh shown as A or B, show current / A / B, save a report.

The panel (:class:`~meshviz.ui.widgets.comparepanel.ComparePanel`) only emits requests; this controller keeps
the two meshes (their :class:`~meshviz.ui.model.geometry.MeshGeometry`) and which one the map shows,
with both histograms overlaid (:meth:`meshviz.ui.widgets.histogram.HistogramPanel.set_overlays`).
"""

from __future__ import annotations

import json

from qtpy import QtCore, QtWidgets

from meshviz.core.errors import MeshvizError, one_line
from meshviz.core.io.atomic import atomic_path

from ..widgets.comparepanel import SLOTS, ComparePanel


class CompareController:
    """The "Compare" dock: slots A and B and what the map shows."""

    def __init__(self, window):
        self.window = window
        self.slots = {name: None for name in SLOTS}
        self.showing = "current"
        self.panel = ComparePanel()
        self.panel.setFixedWidth(320)
        self.panel.keep_requested.connect(self.keep_slot)
        self.panel.show_requested.connect(self.show_slot)
        self.panel.save_requested.connect(self.ask_save_report)
        window.add_dock("Compare", self.panel, QtCore.Qt.RightDockWidgetArea)

    def reset(self) -> None:
        """A new bathymetry: nothing kept, the current mesh shown."""
        self.slots = {name: None for name in SLOTS}
        for k in self.slots:
            self.panel.set_slot(k, None)
        self.show_current()

    def shown(self):
        """The geometry of the slot the map shows, or None when it shows the current mesh."""
        return self.slots.get(self.showing) if self.showing in self.slots else None

    def show_current(self) -> None:
        """Back to the current mesh (a new one landed), without redrawing."""
        self.showing = "current"
        self.panel.set_showing("current")

    def keep_slot(self, name: str) -> None:
        """Keep the mesh shown now as A or B."""
        w = self.window
        g = w.mesh.current_geometry()
        if g is None:
            w.report_error("Compare", "no mesh yet")
            return
        self.slots[name] = g
        self.panel.set_slot(name, g)
        w.hist_panel.set_overlays(self.slots)

    def show_slot(self, name: str) -> None:
        """Show the current mesh, A or B on the map and in the histograms."""
        w = self.window
        if name != "current" and self.slots.get(name) is None:
            return
        self.showing = name
        self.panel.set_showing(name)
        w.set_pieces()
        g = w.shown_geometry()
        if g is not None:
            w.hist_panel.show_geometry(g, keep_previous=False,
                                       title="" if name == "current" else f"mesh {name}")
        w.hist_panel.set_overlays(self.slots)
        w.mesh.update_stale()  # A / B are not dimmed; the current mesh may be

    def ask_save_report(self, name: str):
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self.window, f"Save report of {name}",
                                                        f"report_{name}.json", "JSON (*.json)")
        if path:
            self.save_slot_report(name, path)

    def save_slot_report(self, name: str, path) -> bool:
        """Write the report.json (the CLI's layout) of the mesh kept as ``name`` ("A" / "B")."""
        from meshviz.core.gauges.report import build_report

        w = self.window
        g = self.slots.get(name)
        if g is None:
            w.report_error("Save report", f"nothing kept as {name}")
            return False
        try:
            report = build_report(g.result)
            with atomic_path(path) as tmp:
                tmp.write_text(json.dumps(report, indent=2, allow_nan=False))
        except (MeshvizError, OSError, ValueError) as exc:
            w.report_error("Cannot save report", f"{path}: {one_line(exc)}")
            return False
        w.status(f"report of {name} written to {path}")
        return True
