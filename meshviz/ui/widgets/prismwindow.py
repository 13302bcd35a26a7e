"""View → 3-D prisms: the mesh shown extruded to σ-levels, a vertical section, VTU export.

The extrusion (:mod:`meshviz.core.extrude`) of the elements in the map's view runs on a worker,
which also builds the prisms' outer surface (surface and seabed triangles, and the σ-layer quads
along the sub-mesh's boundary) as plain arrays; this window only wraps them. Vertical
exaggeration is applied here, to the display only; the VTU file holds true metres.
"""

from __future__ import annotations

import numpy as np
from qtpy import QtCore, QtWidgets

from meshviz.core.errors import MeshvizError, ParameterError
from meshviz.core.extrude import ExtrudeParams, column_hc, extrude, section, write_prisms

from .. import KM
from .colormaps import resolve

#: Elements extruded at most (those whose centroid is in the map's view).
MAX_COLUMNS = 200_000
COLOURINGS = {"depth": ("column depth D (m)", "deep"),
              "thickness": ("sigma-layer thickness (m)", "matter"),
              "hc": ("HC/s (eq. 4 at the seabed / s)", "RdYlGn_r")}


def prism_source(result, view_box_m=None):
    """(points (n, 2), triangles (m, 3), depth (n,), s, depth_min) of the elements of ``result``
    whose centroid is inside ``view_box_m`` (all when None), renumbered; depth from the
    bathymetry (bilinear on the projected grid)."""
    mesh = result.mesh
    tri = mesh.triangles
    if view_box_m is not None:
        c = mesh.points[tri].mean(axis=1)
        x0, x1, y0, y1 = view_box_m
        tri = tri[(c[:, 0] >= x0) & (c[:, 0] <= x1) & (c[:, 1] >= y0) & (c[:, 1] <= y1)]
    if len(tri) == 0:
        raise ParameterError("no element of the mesh is in view")
    if len(tri) > MAX_COLUMNS:
        raise ParameterError(f"{len(tri):,} elements in view: zoom in (at most {MAX_COLUMNS:,} "
                             f"columns are extruded)")
    used, inv = np.unique(tri, return_inverse=True)
    pts = mesh.points[used]
    depth = result.prepared.grid.sample(pts)[0]
    mp = result.params.metric
    return pts, inv.reshape(-1, 3).astype(np.int64), depth, float(mp.s), float(mp.depth_min)


def _surface(prisms, triangles: np.ndarray, hc_over_s: np.ndarray) -> dict:
    """Outer surface of the prisms: top and bottom triangles, side quads on the boundary."""
    n, N, m = prisms.n_surface, prisms.levels, len(triangles)
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    owner = np.tile(np.arange(m), 3)
    key = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    _, first, count = np.unique(key, return_index=True, return_counts=True)
    b = first[count == 1]
    be, bo = e[b], owner[b]
    k = np.repeat(np.arange(N), len(be))
    a_, b_ = np.tile(be[:, 0], N), np.tile(be[:, 1], N)
    quads = np.stack([a_ + k * n, b_ + k * n, b_ + (k + 1) * n, a_ + (k + 1) * n], axis=1)
    col = np.tile(bo, N)
    th = prisms.thickness.reshape(N, m)
    return {
        "top": triangles + N * n, "bottom": triangles[:, ::-1].copy(),
        "quads": quads,
        "thickness": np.concatenate([th[-1], th[0], th[k, col]]),
        "hc": np.concatenate([hc_over_s, hc_over_s, hc_over_s[col]]),
    }


def _prisms_job(post, result, view_box_m, params: ExtrudeParams):
    pts, tri, depth, s, depth_min = prism_source(result, view_box_m)
    prisms = extrude(pts, tri, depth, params)
    hc = column_hc(tri, depth, depth_min) / s
    return {"prisms": prisms, "triangles": tri, "hc": hc, "surface": _surface(prisms, tri, hc),
            "result": result, "s": s}


def _section_job(post, data, line):
    p = data["prisms"]
    n = p.n_surface
    sec = section(p.points[:n, :2], data["triangles"], p.depth, p.sigma, line[0], line[1])
    col = sec.column
    thickness = p.thickness.reshape(p.levels, -1)[sec.layer, col]
    depth = p.depth[data["triangles"][col]].mean(axis=1)
    return {"section": sec, "thickness": thickness, "hc": data["hc"][col], "depth": depth}


class PrismWindow(QtWidgets.QMainWindow):
    """3-D prisms (top) and a vertical section (bottom) of the main window's mesh."""

    def __init__(self, main):
        super().__init__(main)
        from pyvistaqt import QtInteractor

        self.main = main
        self.setWindowTitle("meshviz — prisms")
        self.resize(1000, 800)
        self.data = None
        self.section_data = None
        self.line = None
        self.closed = False
        bar = QtWidgets.QToolBar("prisms", self)
        self.addToolBar(bar)
        self.levels = QtWidgets.QSpinBox()
        self.levels.setRange(1, 100)
        self.levels.setValue(10)
        self.levels.setPrefix("σ-levels ")
        self.stretch = QtWidgets.QDoubleSpinBox()
        self.stretch.setRange(0.0, 10.0)
        self.stretch.setSingleStep(0.5)
        self.stretch.setPrefix("bed refinement θ ")
        self.exaggeration = QtWidgets.QDoubleSpinBox()
        self.exaggeration.setRange(1.0, 2000.0)
        self.exaggeration.setValue(50.0)
        self.exaggeration.setPrefix("vertical ×")
        self.colour = QtWidgets.QComboBox()
        self.colour.addItems(list(COLOURINGS))
        self.export_button = QtWidgets.QPushButton("Export VTU…")
        for w in (self.levels, self.stretch, self.exaggeration, self.colour, self.export_button):
            bar.addWidget(w)
        self.levels.valueChanged.connect(lambda _: self.source_changed())
        self.stretch.valueChanged.connect(lambda _: self.source_changed())
        self.exaggeration.valueChanged.connect(lambda _: self.redraw())
        self.colour.currentTextChanged.connect(lambda _: self.redraw())
        self.export_button.clicked.connect(self._ask_export)
        split = QtWidgets.QSplitter(QtCore.Qt.Vertical)
        self.view3d = QtInteractor(split, auto_update=False, multi_samples=0)
        self.view_section = QtInteractor(split, auto_update=False, multi_samples=0)
        for v in (self.view3d, self.view_section):
            v.set_background("white")
            split.addWidget(v)
        self.view_section.enable_parallel_projection()
        self.view_section.enable_2d_style()
        split.setSizes([520, 280])
        self.setCentralWidget(split)
        self.message = QtWidgets.QLabel("")
        self.statusBar().addWidget(self.message, 1)

    # -- data --------------------------------------------------------------------------------------
    def params(self) -> ExtrudeParams:
        return ExtrudeParams(levels=int(self.levels.value()), stretch=float(self.stretch.value()))

    def source_changed(self) -> None:
        """Extrude the main window's mesh in its view (worker)."""
        if self.closed:
            return
        r = self.main.result
        if r is None:
            self.message.setText("no mesh yet")
            return
        vb = tuple(v / KM for v in self.main.view_box_km())
        self.message.setText("extruding…")
        self.main.tasks.submit("prisms", _prisms_job, r, vb, self.params(),
                               on_done=self._on_prisms, on_error=self._on_error)

    def show_section(self, line) -> None:
        """Show the vertical section along ``line`` ((x0, y0), (x1, y1)) projected metres."""
        self.line = line
        if self.data is not None:
            self.main.tasks.submit("section", _section_job, self.data, line,
                                   on_done=self._on_section, on_error=self._on_error)

    def _on_error(self, message: str) -> None:
        self.message.setText(message.splitlines()[0])

    def _on_prisms(self, data) -> None:
        if self.closed:
            return
        self.data = data
        p = data["prisms"]
        self.message.setText(f"{len(data['triangles']):,} columns × {p.levels} σ-layers = "
                             f"{len(p.wedges):,} prisms; depth {p.depth.min():.0f}–{p.depth.max():.0f} m; "
                             f"s = {data['s']:g}")
        self.redraw(reset=True)
        if self.line is not None:
            self.show_section(self.line)

    def _on_section(self, data) -> None:
        if self.closed:
            return
        self.section_data = data
        self.redraw_section(reset=True)

    # -- drawing -----------------------------------------------------------------------------------
    def _values(self, which: str, surf: dict, p) -> tuple[np.ndarray, bool]:
        """Per-cell values of the colouring and whether they are per point."""
        if which == "depth":
            return np.tile(p.depth, p.levels + 1), True
        return surf["thickness" if which == "thickness" else "hc"], False

    def redraw(self, reset: bool = False) -> None:
        import pyvista as pv

        if self.data is None:
            return
        p, surf = self.data["prisms"], self.data["surface"]
        ex = float(self.exaggeration.value())
        xyz = np.column_stack([p.points[:, :2] * KM, p.points[:, 2] * KM * ex])
        faces = np.concatenate([
            np.column_stack([np.full(len(surf["top"]), 3), surf["top"]]).ravel(),
            np.column_stack([np.full(len(surf["bottom"]), 3), surf["bottom"]]).ravel(),
            np.column_stack([np.full(len(surf["quads"]), 4), surf["quads"]]).ravel()])
        poly = pv.PolyData(xyz, faces=faces)
        which = self.colour.currentText()
        values, per_point = self._values(which, surf, p)
        title, cmap = COLOURINGS[which]
        (poly.point_data if per_point else poly.cell_data)[title] = values
        pl = self.view3d
        pl.clear()
        clim = _clim(values, which)
        pl.add_mesh(poly, scalars=title, cmap=resolve(cmap), show_edges=len(p.wedges) < 60_000,
                    edge_color=(0.3, 0.3, 0.3), line_width=0.5, lighting=True,
                    log_scale=which == "depth", clim=clim,
                    scalar_bar_args={"title": title, "vertical": True, "position_x": 0.86,
                                     "position_y": 0.1, "height": 0.8, "color": "black",
                                     "title_font_size": 12, "label_font_size": 11,
                                     "fmt": label_format(*clim)})
        # (VTK's text font has no σ)
        pl.add_text(f"{len(self.data['triangles']):,} columns x {p.levels} sigma-layers, vertical "
                    f"exaggeration x{ex:g}", position="upper_left", font_size=9, color="black")
        if reset:  # from the south-south-west, 35° above the horizon
            pl.view_xy()
            pl.camera.Elevation(-55)
            pl.camera.Azimuth(15)
            pl.reset_camera()
            pl.camera.Zoom(1.3)
        pl.render()
        self.redraw_section()

    def redraw_section(self, reset: bool = False) -> None:
        import pyvista as pv

        pl = self.view_section
        d = self.section_data
        if d is None or self.data is None:
            return
        sec = d["section"]
        ex = float(self.exaggeration.value())
        q = sec.quads
        pl.clear()
        if len(q) == 0:
            pl.add_text("the line crosses no element in view", font_size=9, color="black")
            pl.render()
            return
        xyz = np.column_stack([q[..., 0].ravel() * KM, q[..., 1].ravel() * KM * ex, np.zeros(q.size // 2)])
        faces = np.column_stack([np.full(len(q), 4), np.arange(4 * len(q)).reshape(-1, 4)]).ravel()
        poly = pv.PolyData(xyz, faces=faces)
        which = self.colour.currentText()
        values = {"depth": d["depth"], "thickness": d["thickness"], "hc": d["hc"]}[which]
        title, cmap = COLOURINGS[which]
        poly.cell_data[title] = values
        pl.add_mesh(poly, scalars=title, cmap=resolve(cmap), show_edges=True, edge_color="black",
                    line_width=0.5, lighting=False, log_scale=which == "depth",
                    clim=_clim(values, which), show_scalar_bar=False)
        zmin = float(q[..., 1].min())
        pl.add_text(f"section {sec.length / 1e3:.0f} km, {len(q) // self.data['prisms'].levels} columns "
                    f"crossed, seabed down to {-zmin:.0f} m, vertical x{ex:g}",
                    position="upper_left", font_size=9, color="black")
        if reset:  # the section's box filling the panel
            pl.view_xy()
            x0, x1, y0, y1 = xyz[:, 0].min(), xyz[:, 0].max(), xyz[:, 1].min(), xyz[:, 1].max()
            cam = pl.camera
            cam.SetFocalPoint(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0)
            cam.SetPosition(0.5 * (x0 + x1), 0.5 * (y0 + y1), 10.0 * max(x1 - x0, y1 - y0) + 1.0)
            w, h = pl.window_size
            cam.SetParallelScale(0.62 * max(y1 - y0, (x1 - x0) * max(h, 1) / max(w, 1)))
            pl.renderer.ResetCameraClippingRange()
        pl.render()

    # -- export ------------------------------------------------------------------------------------
    def _ask_export(self):
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export prisms", "prisms.vtu", "VTK (*.vtu)")
        if path:
            self.export_vtu(path)

    def export_vtu(self, path) -> bool:
        """Write the prisms shown as VTU wedge cells (VTK_WEDGE = 13), true metres."""
        if self.data is None:
            self.main.report_error("Export prisms", "no prisms yet")
            return False
        try:
            write_prisms(path, self.data["prisms"], self.data["hc"], self.data["result"].mesh.crs)
        except MeshvizError as exc:
            self.main.report_error("Cannot export prisms", str(exc))
            return False
        self.message.setText(f"prisms written to {path}")
        return True

    def image(self) -> np.ndarray:
        """(h, w, 3) uint8 of the 3-D view."""
        self.view3d.render()
        return np.asarray(self.view3d.screenshot(None, return_img=True))

    def save_screenshot(self, path) -> None:
        """The 3-D view above the section, as one PNG (figures)."""
        from .png import write_png

        top = self.image()
        self.view_section.render()
        bottom = np.asarray(self.view_section.screenshot(None, return_img=True))
        w = max(top.shape[1], bottom.shape[1])
        pad = lambda a: np.pad(a[..., :3], ((0, 0), (0, w - a.shape[1]), (0, 0)), constant_values=255)  # noqa: E731
        write_png(path, np.concatenate([pad(top), pad(bottom)]))

    def closeEvent(self, event):  # noqa: N802
        self.closed = True
        for channel in ("prisms", "section"):
            self.main.tasks.cancel(channel)
        self.view3d.close()
        self.view_section.close()
        self.main.section.prisms = None  # a new window next time (these views are gone)
        super().closeEvent(event)


def label_format(lo: float, hi: float) -> str:
    """The colour bar's printf format for values in [lo, hi]: whole numbers from 100 up, else
    one or two decimals (VTK's default "%-#6.3g" printed "342." and "2.39e+03")."""
    top = max(abs(lo), abs(hi))
    return "%.0f" if top >= 100 else "%.1f" if top >= 10 else "%.2f"


def _clim(values: np.ndarray, which: str):
    f = values[np.isfinite(values)]
    if f.size == 0:
        return (0.0, 1.0)
    if which == "hc":
        return (0.0, max(2.0, float(np.percentile(f, 99))))
    lo, hi = float(f.min()), float(f.max())
    if which == "depth":
        lo = max(lo, 1.0)
    return (lo, hi if hi > lo else lo + 1.0)

