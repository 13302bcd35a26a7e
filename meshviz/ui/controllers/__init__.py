"""The main window's controllers, one per concern, in the manner of
:class:`meshviz.ui.controllers.tidepanel.TidesController`.

Each controller owns its widgets' signals and its worker jobs and keeps its own state; the
window (:class:`meshviz.ui.app.MainWindow`) builds them, wires them together and holds what they
share (the parameters, the prepared bathymetry, the map and its layers, the task runner):

- :mod:`.loading` — opening a bathymetry or a coastline in the background;
- :mod:`.metric` — the parameter panel → the metric and its map layers;
- :mod:`.mesh` — meshing the whole sea, a view or tiles; the live remesh after a slider step;
  what is stale;
- :mod:`.compare` — keeping meshes as A / B and showing them;
- :mod:`.picking` — the cursor readout and the picked element;
- :mod:`.section` — the 3-D prisms window and the vertical section line.
"""

from __future__ import annotations

from qtpy import QtCore


def single_shot(parent, ms: int, slot) -> QtCore.QTimer:
    """A single-shot QTimer of ``ms`` milliseconds calling ``slot`` (not started)."""
    t = QtCore.QTimer(parent)
    t.setSingleShot(True)
    t.setInterval(ms)
    t.timeout.connect(slot)
    return t
