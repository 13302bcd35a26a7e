"""Meshing from the window: the whole sea, a view ("Mesh this view") or tiles, on a worker; the
live remesh after a slider step; what is stale.

The mesh controller owns the :class:`~meshviz.ui.workers.meshrunner.MeshRunner`, the debounce timer that
starts a mesh after a parameter change, the buttons of the Parameters dock that start one, and
the progress bar and Cancel button of the status bar. It keeps the meshes shown: the last full
mesh, a view mesh with the full one dimmed around it, the tiles of a tiled run as they finish,
and the passes of a warm remesh as they land.

**The view first.** A parameter change meshes the part of the sea in view first
(:func:`~meshviz.core.remesh.iter_view_first`, on its own runner: the patch of the mesh shown
around the view, meshed as a cold run meshes the sea against its frozen rim) and shows it at once,
the rest of the previous mesh dimmed around it; the whole sea is meshed from scratch beside it
(:func:`~meshviz.core.pipeline.iter_run`, its thread and MMG2D children at a lower CPU priority,
so that the view's work goes first) and replaces both when it lands. While a slider is dragged,
the view follows the values it passes (one view job at a time, the newest values next) and the
whole sea waits for the drag to end. A pan or zoom while the whole sea is meshed makes the new
view the next one meshed.

**The whole view.** When the view holds most of the sea (:data:`~meshviz.core.remesh.VIEW_SHARE`)
the first thing worth showing is the whole sea: a slider step remeshes it *warm* (``iter_warm``:
MMG2D started from the mesh shown) and shows each pass as it lands, dimmed and marked "pass k,
not final" (:mod:`meshviz.ui.model.landed`); a new value supersedes the job at its next landed pass.

**Stale.** Until the mesh for the panel's values lands, what is shown is named in the banner,
the histograms and the stats in the same words (:func:`~meshviz.ui.model.labels.shown_labels`).
"""

from __future__ import annotations

import time
from types import SimpleNamespace

from qtpy import QtWidgets

from meshviz.core.errors import MeshvizError
from meshviz.core.meshing.estimate import estimate_run
from meshviz.core.meshing.tiling import TilingParams, tile_count
from meshviz.core.progress import ColdStart, Heartbeat, MeshLanded, TileDone
from meshviz.core.region import iter_region_run, view_region
from meshviz.core.remesh import view_patch

from ..cameras import view_box
from ..model import memory
from ..model.geometry import Piece, around, around_elements, build_geometry, gauges_of, tile_geometry
from ..model.labels import describe_tides, shown_labels, stale_banner
from ..model.landed import as_previous, pass_job
from ..workers.meshrunner import MeshRunner
from ..workers.offprocess import cold_job, view_job, warm_job
from . import single_shot

#: Milliseconds after the metric of a parameter change lands before meshing starts (a slider
#: drag gives one mesh, not one per step).
DEBOUNCE_MS = 300
#: Above this predicted size a parameter change does not start meshing by itself (the fine
#: preset over the whole box takes minutes), and "Full mesh" / "Remesh" ask first with the
#: predicted cost (:mod:`meshviz.core.meshing.estimate`).
AUTO_MESH_LIMIT = 400_000
#: Tiling of "Mesh this view": from 150 k predicted elements on, so that a view at the fine
#: parameters uses both cores (a whole-domain run tiles from the core's 400 k).
REGION_TILING = TilingParams(threshold=150_000)
#: Seconds between two "still running" messages in the status bar.
HEARTBEAT_S = 2.0
#: CPU niceness of the whole-sea job's thread and its MMG2D children while a view job may run
#: beside it (Linux: per thread, inherited by the children it forks).
SEA_NICE = 5


def _lower_priority() -> None:
    """Lower this thread's CPU priority (and its future children's) by :data:`SEA_NICE`."""
    import os
    import threading

    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), SEA_NICE)
    except (AttributeError, OSError):  # not Linux, or not allowed: the same priority, slower view
        pass


def _view_finish(base):
    """The view job's last step, on its thread: the patch's geometry and the base mesh dimmed
    around it."""
    def finish(result):
        return build_geometry(result), around_elements(base, result.replaced)

    return finish


def box_text(box) -> str:
    """'W…E°E S…N°N' of a lon/lat box (degrees)."""
    w, e, s, n = box
    return f"{w:.2f}…{e:.2f}°E {s:.2f}…{n:.2f}°N"


def _tile_job(post, points, triangles, generation):
    """Worker: a finished tile's wireframe geometry."""
    return tile_geometry(points, triangles), generation


class MeshController:
    """Meshing jobs and the meshes they give (see the module docstring)."""

    def __init__(self, window):
        self.window = window
        # automatic tiling, as the CLI's default: above its threshold (400 k predicted elements)
        # a run is split into tiles meshed in parallel
        self.runner = runner = MeshRunner(window, tiling=TilingParams())
        runner.progress.connect(self._on_progress)
        runner.finished.connect(self._on_mesh)
        runner.failed.connect(self._on_failed)
        runner.cancelled.connect(self.update_stale)
        runner.busy_changed.connect(self._on_busy)
        self.debounce = single_shot(window, DEBOUNCE_MS, self.start_mesh)
        self.full_geometry = None      # last full mesh
        self.region = None             # lon/lat box of "Mesh this view"
        self.region_geometry = None
        self.around_piece = None       # the full mesh dimmed around the region
        self.tile_pieces: list = []    # tiles of the running tiled mesh, drawn as they finish
        self.pass_geometry = None      # the newest landed pass of a warm job, while it runs
        self.landed = None             # its mesh and parameters, as soon as it lands
        self.warm = False              # the running job is a warm remesh
        self.superseded = False        # the parameters changed while it ran
        self.pending = False           # a start waits for the running job's next pass
        self.last_start = None         # (kind, "warm" / "cold") of the last job started
        self._beat_shown = 0.0
        self.warm_failure = None       # the last warm remesh's error, retried cold
        self.view_runner = MeshRunner(window)
        self.view_runner.finished.connect(self._on_view)
        self.view_runner.failed.connect(self._on_view_failed)
        self.view_geometry = None      # the sea in view meshed first (a ViewResult's geometry)
        self.view_around = None        # the full mesh dimmed around it
        self.view_pending = False      # newer values (or a new view) wait for the running view job
        window.param_panel.released.connect(self._released)
        self._build_buttons(window.param_panel)
        self.progress = QtWidgets.QProgressBar()
        self.progress.setFixedWidth(220)
        self.progress.setVisible(False)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.setVisible(False)
        self.cancel_button.clicked.connect(lambda: self.cancel_mesh(view=True))
        window.statusBar().addPermanentWidget(self.progress)
        window.statusBar().addPermanentWidget(self.cancel_button)

    def _build_buttons(self, panel) -> None:
        panel.remesh_requested.connect(self.remesh)
        self.view_button = QtWidgets.QPushButton("Mesh this view")
        self.view_button.setObjectName("meshView")
        self.view_button.setToolTip("mesh only the visible region at the current parameters; "
                                    "the rest keeps the last full mesh, dimmer")
        self.view_button.clicked.connect(lambda: self.mesh_view())
        self.clear_view_button = QtWidgets.QPushButton("Full mesh")
        self.clear_view_button.setObjectName("fullMesh")
        self.clear_view_button.setToolTip("drop the view mesh and mesh the whole domain (above "
                                          f"{AUTO_MESH_LIMIT:,} predicted elements it asks first)")
        self.clear_view_button.clicked.connect(self.full_mesh)
        row = QtWidgets.QHBoxLayout()
        row.addWidget(self.view_button)
        row.addWidget(self.clear_view_button)
        panel.layout().insertLayout(2, row)

    # -- state -------------------------------------------------------------------------------------
    def reset(self) -> None:
        """A new bathymetry: no mesh, nothing running."""
        self.stop()
        self.full_geometry = self.region_geometry = self.around_piece = None
        self.region = None
        self.tile_pieces = []
        self._forget_passes()

    def _forget_passes(self) -> None:
        self.pass_geometry = self.landed = None
        self.superseded = self.pending = False
        self._forget_view()

    def _forget_view(self) -> None:
        self.view_geometry = self.view_around = None
        self.view_pending = False
        self.view_runner.cancel()

    def stop(self) -> None:
        """Stop the running jobs and the pending start (no message)."""
        self.debounce.stop()
        self.pending = False
        self.runner.cancel()
        self.view_runner.cancel()

    @property
    def busy(self) -> bool:
        return self.debounce.isActive() or self.runner.busy or self.pending or self.view_runner.busy

    def current_geometry(self):
        """The newest finished mesh of the current run: the view mesh when one is shown, else
        the full one (what Compare keeps)."""
        return self.region_geometry or self.full_geometry

    def shown_geometry(self):
        """The newest mesh on the map: a landed pass of a warm job, the sea in view meshed
        first, else the finished one."""
        return self.pass_geometry or self.view_geometry or self.current_geometry()

    def pieces(self) -> tuple:
        """What the map draws of the current meshes: the newest landed pass, the sea in view
        meshed first with the full mesh dimmed around it, the full mesh, or the "Mesh this
        view" region with the full one dimmed around it."""
        if self.pass_geometry is not None:
            return (Piece(self.pass_geometry),)
        if self.view_geometry is not None:
            return (self.view_around, Piece(self.view_geometry))
        if self.region_geometry is not None:
            return tuple(p for p in (self.around_piece, Piece(self.region_geometry)) if p is not None)
        if self.full_geometry is not None:
            return (Piece(self.full_geometry),)
        return ()

    def extra_pieces(self) -> tuple:
        """Pieces the wireframe draws over the others while a job runs (finished tiles)."""
        return tuple(self.tile_pieces)

    # -- what is stale -----------------------------------------------------------------------------
    def stale(self) -> bool:
        """The mesh shown is not the finished mesh of the panel's parameters."""
        w = self.window
        if w.compare.shown() is not None:
            return False  # A / B are shown on purpose (the banner still names their values)
        g = self.shown_geometry()
        if g is None:
            return False
        return g is self.pass_geometry or g is self.view_geometry or g.result.params.metric != w.params.metric \
            or g.result.params.tides != w.params.tides

    def labels(self):
        """What is on the map in words (:class:`~meshviz.ui.model.labels.ShownLabels`), for the
        banner, the histograms and the stats alike; None when nothing is shown."""
        w = self.window
        g = self.shown_geometry()
        if g is None:
            return None
        made = g.result.params
        if g is self.pass_geometry:
            r = g.result
            return shown_labels("pass", made, w.params, r.number, r.final, self._doing())
        if g is self.view_geometry:
            return shown_labels("view", made, w.params, doing=self._doing(view=True))
        return shown_labels("mesh", made, w.params, doing=self._doing())

    def banner(self) -> tuple[str | None, str]:
        """(text, kind) of the map's banner: what the mesh shown was made with when that is not
        the panel's values, the pass shown of a running warm job, the view meshed first;
        (None, "") otherwise."""
        w = self.window
        slot = w.compare.shown()
        if slot is not None:
            text = stale_banner(slot.result.params, w.params)
            if not text:
                return None, ""
            return f"mesh {w.compare.showing} — " + text.removeprefix("mesh of the "), "info"
        lab = self.labels()
        return (None, "") if lab is None or lab.banner is None else (lab.banner, lab.kind)

    def _doing(self, view: bool = False) -> str:
        """What happens next to a stale mesh (the banner's last words)."""
        w, m = self.window, self.window.metrics
        if view and (self.runner.busy or self.debounce.isActive() or self.pending):
            return "meshing the whole sea…"
        if self.busy or w.tasks.busy("metric"):
            return "meshing the new values…"
        pred = m.region_predicted if self.region is not None and m.region_predicted is not None \
            else m.predicted
        if pred is not None and pred > AUTO_MESH_LIMIT:
            return f"≈ {pred:,} elements: too large to remesh automatically, press Remesh"
        return "press Remesh" if not m.auto else ""

    def update_stale(self) -> None:
        """Dim the mesh layers while what is in colour is not of the panel's values, and name
        what is shown in the banner, the histograms and the stats."""
        w = self.window
        lab = self.labels() if w.compare.shown() is None else None
        for layer in w.layers.values():
            layer.set_stale(lab is not None and lab.dim)
        w.hist_panel.set_state(None if lab is None else lab.note, None if lab is None else lab.banner)
        w.render_soon()

    # -- after a parameter change ------------------------------------------------------------------
    def _progressive(self) -> bool:
        """The running job lands its passes one by one (a warm remesh that did not fall back
        to a cold run)."""
        return self.runner.busy and self.warm

    def parameters_changed(self) -> None:
        """New parameters were set. With automatic remeshing the sea in view is meshed first
        (:meth:`request_view`) when it can be; a running warm job is superseded at its next
        landed pass (its work is kept); any other running job is cancelled now."""
        if self.window.metrics.auto:
            if self._progressive():
                self.superseded = True
                self.debounce.stop()
            else:
                self.cancel_mesh(quiet=True)
            self.request_view()
        self.update_stale()

    # -- the view first ----------------------------------------------------------------------------
    def _view_base(self):
        """The geometry of the finished whole-sea mesh a view job cuts its patch from, and the
        patch's elements for the view now; (None, None) when the view cannot go first (no mesh of
        this bathymetry, a "Mesh this view" region, other domain parameters, the view holding
        most of the sea)."""
        w = self.window
        full = self.full_geometry
        if full is None or full.result.prepared is not w.prepared or self.region is not None \
                or w.plotter is None or full.result.params.domain != w.params.domain:
            return None, None
        replaced = view_patch(full.result, view_box(w.plotter))
        return (full, replaced) if replaced is not None else (None, None)

    def view_first(self) -> bool:
        """Whether a parameter change meshes the sea in view first (else the whole sea at once)."""
        return self._view_base()[0] is not None

    def request_view(self) -> int:
        """Mesh the sea in view at the panel's values first (:func:`~meshviz.core.remesh.iter_view_first`),
        or, while a view job runs, once it lands (one job at a time, the newest values next).
        Returns the job's generation (0: not started)."""
        full, _ = self._view_base()
        if full is None:
            return 0
        if self.view_runner.busy:
            self.view_pending = True
            return self.view_runner.generation
        self.view_pending = False
        w = self.window
        params, box = w.params, view_box(w.plotter)
        base = full.result
        return self.view_runner.start("view", (w.prepared, params, box),
                                      lambda cancel: view_job(base, params, box, cancel),
                                      _view_finish(full))

    def view_changed(self) -> None:
        """The map's view settled after a pan or zoom: while the whole sea of the panel's values
        is being meshed, the new view is meshed first."""
        if self.view_geometry is None and not self.runner.busy:
            return
        g = self.view_geometry
        if g is not None and tuple(g.result.view_box) == tuple(view_box(self.window.plotter)):
            return
        if self.runner.busy or self.debounce.isActive() or self.pending:
            self.request_view()

    def _on_view(self, fin) -> None:
        """A view job landed: show it, the rest of the full mesh dimmed around it; start the
        next one when newer values (or a new view) wait."""
        w = self.window
        prepared, params, box = fin.request
        full = self.full_geometry
        geom, around_piece = fin.payload
        if prepared is not w.prepared or full is None or geom.result.base is not full.result:
            return  # a newer whole-sea mesh landed meanwhile
        self.view_geometry, self.view_around = geom, around_piece
        w.compare.show_current()
        w.set_pieces()
        w.hist_panel.show_geometry(geom, keep_previous=True, title="the sea in view")
        w.picking.clear_highlight()
        q = gauges_of(geom.result)
        w.status(f"the sea in view: {geom.result.mesh.n_elements:,} elements, β {q.beta.mean():.3f}, "
                 f"γ {q.gamma.mean():.3f} ({fin.seconds:.2f} s); the whole sea follows")
        self.update_stale()
        w.view_shown.emit(geom.result)
        if self.view_pending:
            self.request_view()

    def _on_view_failed(self, message: str) -> None:
        """A view that cannot go first is no error: the whole sea follows as it would."""
        self.view_pending = False
        self.window.status(f"the sea in view is meshed with the rest ({message.splitlines()[0]})")
        self.update_stale()

    def _released(self) -> None:
        """A slider was let go: the whole sea of the last values now (the drag deferred it)."""
        w = self.window
        if w.metrics.auto and not self.runner.busy and not w.tasks.busy("metric") and self.stale():
            self.schedule_mesh()

    def metric_ready(self, seconds: float) -> None:
        """The metric of the current parameters is on the map: say what it predicts, and mesh
        it (debounced) when remeshing is automatic and the prediction is within the limit."""
        w, m = self.window, self.window.metrics
        pred = m.region_predicted if self.region is not None and m.region_predicted is not None \
            else m.predicted
        big = pred > AUTO_MESH_LIMIT
        what = "in view" if self.region is not None else ""
        w.status(f"metric updated in {1e3 * seconds:.0f} ms; "
                 f"predicted ≈ {pred:,} elements {what}".rstrip()
                 + (f" ({describe_tides(w.params)})" if w.params.tides.enabled else "")
                 + ("; too large to remesh automatically — press Remesh or Mesh this view"
                    if big else ""))
        if m.auto and not big:
            self.schedule_mesh()
        self.update_stale()

    def schedule_mesh(self) -> None:
        """Mesh the whole sea of the panel's values: at once for the first mesh of a bathymetry
        and after a step when the view went first (the view job runs beside it); after the
        debounce on the warm path; after the release while a slider is held. A running cold
        mesh is cancelled at once (a warm one is superseded at its next pass)."""
        if not self._progressive():
            self.runner.cancel()
        if self.window.param_panel.dragging:
            self.debounce.stop()  # the whole sea waits for the release (:meth:`_released`)
            return
        first = self.full_geometry is None or self.full_geometry.result.prepared is not self.window.prepared
        if first or (self.view_first() and not self._progressive()):
            self.start_mesh()  # nothing to wait for: the first mesh of a bathymetry, or after a step
            return
        self.debounce.start()

    # -- starting ----------------------------------------------------------------------------------
    def remesh(self) -> int:
        """The Remesh button: the view when one is meshed, else the whole domain (asking first
        above the automatic limit)."""
        if self.region is not None:
            return self.mesh_view(self.region)
        return self.full_mesh(keep_region=True)

    def full_mesh(self, keep_region: bool = False) -> int:
        """The "Full mesh" button: drop the view mesh and mesh the whole domain. Above
        :data:`AUTO_MESH_LIMIT` predicted elements it asks first, with the predicted size, time
        and memory (:meth:`estimate`); returns the job's generation (0: not started)."""
        est = self.estimate()
        if est is not None and est.elements > AUTO_MESH_LIMIT and not self._confirm(est):
            self.window.status("full mesh not started (" + est.text().splitlines()[0] + ")")
            return 0
        if not keep_region:
            self.region = None
            self.region_geometry = self.around_piece = None
            self.window.set_pieces()
        return self.start_mesh(force_cold=est is not None and est.elements > AUTO_MESH_LIMIT)

    def clear_region(self) -> None:
        """Drop the view mesh; mesh the whole domain again (as "Full mesh")."""
        self.full_mesh()

    def estimate(self):
        """The predicted cost of meshing the whole sea at the current parameters
        (:class:`~meshviz.core.meshing.estimate.RunEstimate`), or None before a bathymetry is loaded."""
        w = self.window
        if w.prepared is None:
            return None
        mf = w.prepared.metric(w.params.metric, w.params.tides)
        n = w.prepared.predicted_elements(w.params.metric, w.params.tides)
        tiling = self.runner.tiling or TilingParams()
        return estimate_run(n, w.params.mesher.max_passes, tile_count(mf, tiling, n), tiling.workers)

    def _confirm(self, est) -> bool:
        w = self.window
        text = f"Mesh the whole domain?\n\n{est.text()}"
        self.question = text
        if not w.interactive_errors:  # headless: never start a run of this size unasked
            return False
        box = QtWidgets.QMessageBox
        return box.question(w, "Full mesh", text, box.Yes | box.No, box.No) == box.Yes

    def start_mesh(self, force_cold: bool = False) -> int:
        """Mesh the view region when one is set, else the whole domain (in the background):
        warm from the newest mesh shown when there is one (a slider step), else cold. While a
        superseded warm job runs, the start waits for its next landed pass."""
        self.debounce.stop()
        if self.region is not None:
            return self.mesh_view(self.region)
        w = self.window
        if self._progressive() and self.superseded:
            self.pending = True  # started by _on_pass, from the mesh that lands next
            self.update_stale()
            return self.runner.generation
        self.pending = False
        prepared, params, tiling = w.prepared, w.params, self.runner.tiling
        view_first = self.view_first()
        base = None if force_cold or view_first else self._warm_base()
        self.superseded = False
        self.progress.setRange(0, 0)
        if base is not None:
            self.warm = True
            self.last_start = ("full", "warm")
            landed = self.landed

            def make(cancel):  # on the job's thread; the job itself in a child process
                previous = as_previous(base, landed) if landed is not None else base
                return warm_job(previous, params, tiling, cancel)

            gen = self.runner.start("full", (prepared, params, None), make, build_geometry)
            w.status(f"remeshing warm from the mesh shown (run {gen})…")
        else:
            self.warm = False
            self.last_start = ("full", "cold")

            def cold(cancel):  # on the job's thread; the job itself in a child process
                if view_first:
                    _lower_priority()  # the view's job goes first (the child inherits it)
                return cold_job(prepared, params, tiling, cancel)

            gen = self.runner.start("full", (prepared, params, None), cold, build_geometry)
            w.status(f"meshing the whole sea (run {gen})…")
        self.update_stale()
        return gen

    def _warm_base(self):
        """The RunResult a warm job starts from: the last full mesh — or, when a pass of a later
        job has landed (:attr:`landed`), that pass in its place (:func:`~meshviz.ui.model.landed.as_previous`,
        on the job's thread); None for a cold start (no mesh of this bathymetry yet, a
        prediction above the automatic limit, tiles asked for)."""
        w, m = self.window, self.window.metrics
        full = self.full_geometry
        if full is None or full.result.prepared is not w.prepared:
            return None
        tiles = self.runner.tiling.tiles if self.runner.tiling is not None else None
        if (m.predicted is not None and m.predicted > AUTO_MESH_LIMIT) or (tiles or 1) > 1:
            return None  # a run in tiles (by size, or asked for) starts cold
        if self.landed is not None and self.landed.base is not full.result:
            self.landed = None  # a pass of a job before the last finished mesh
        return full.result

    def mesh_view(self, box=None) -> int:
        """Mesh only ``box`` (W, E, S, N degrees; default: the visible region) at the current
        parameters; the rest of the map keeps the last full mesh, dimmer. Returns the job's
        generation (0 when the view cannot be meshed)."""
        w = self.window
        self.debounce.stop()
        self.pending = False
        try:
            box = tuple(float(v) for v in box) if box is not None else view_region(
                w.prepared, view_box(w.plotter))
            w.prepared.bathymetry.subset(box)  # refuses a box holding < 2 × 2 nodes
        except MeshvizError as exc:
            w.report_error("Mesh this view", str(exc))
            return 0
        self.region = box
        self._forget_passes()
        prepared, params, full = w.prepared, w.params, self.full_geometry
        land = None if w.coastline is None else w.coastline.land

        def finish(result):
            return build_geometry(result), (around(full, box) if full is not None else None)

        self.progress.setRange(0, 0)
        self.warm = False
        self.last_start = ("region", "cold")
        gen = self.runner.start("region", (prepared, params, box),
                                lambda cancel: iter_region_run(prepared, params, box, cancel, land=land,
                                                               tiling=REGION_TILING),
                                finish)
        w.status(f"meshing the view {box_text(box)} (run {gen})…")
        self.update_stale()
        return gen

    def cancel_mesh(self, quiet: bool = False, view: bool = False) -> None:
        """Stop the whole-sea job (and, with ``view``, the view job): the Cancel button."""
        self.debounce.stop()
        self.pending = False
        if view:
            self.view_runner.cancel()
            self.view_pending = False
        if self.runner.busy:
            self.runner.cancel()
            # a pass that landed just before is not drawn after the click: the map stays as the
            # user saw it (the pass is still kept as the next warm start)
            self.window.tasks.cancel("pass")
            if not quiet:
                self.window.status("meshing cancelled")
        self.update_stale()

    # -- while it runs -----------------------------------------------------------------------------
    def _on_busy(self, busy: bool) -> None:
        self.progress.setVisible(busy)
        self.cancel_button.setVisible(busy)
        if not busy and self.tile_pieces:
            self.tile_pieces = []
            self.window.set_pieces()

    def _on_progress(self, prog) -> None:
        w = self.window
        if prog.total:
            # a QProgressBar repaints the window at once on a new value: only on a change
            if self.progress.maximum() != prog.total:
                self.progress.setRange(0, prog.total)
            if self.progress.value() != min(prog.step, prog.total):
                self.progress.setValue(min(prog.step, prog.total))
        # a repaint composites the whole window through (software) OpenGL, CPU taken from the
        # meshing (docs/performance.md): the "still running" beats are shown every HEARTBEAT_S
        beat = isinstance(prog, Heartbeat)
        now = time.perf_counter()
        if not beat or now - self._beat_shown >= HEARTBEAT_S:
            self._beat_shown = now if beat else 0.0
            w.status(f"{prog.message}  ({prog.seconds:.1f} s)")
        if isinstance(prog, TileDone) and prog.round == 1:
            gen = self.runner.generation
            w.tasks.submit(f"tile:{gen}:{prog.tile}", _tile_job, prog.points, prog.triangles, gen,
                           on_done=self._on_tile)
        elif isinstance(prog, MeshLanded):
            self._on_pass(prog)
        elif isinstance(prog, ColdStart):
            # the core meshes from scratch (the change is too large): nothing will land before
            # the end, so a new slider value cancels it at once, as any cold job
            self.warm = False
            if self.superseded:
                self.superseded = False
                self.runner.cancel()
                if self.pending:
                    self.start_mesh()

    def _on_pass(self, prog: MeshLanded) -> None:
        """A pass of the running warm job landed: keep it as the newest mesh, show it (its
        gauges and geometry by a worker) and, when the job is superseded, stop it there and
        start the next one from this mesh."""
        w = self.window
        full = self.full_geometry
        self.landed = landed = SimpleNamespace(
            mesh=prog.mesh, params=prog.params, number=prog.number, final=prog.final,
            base=None if full is None else full.result)
        w.tasks.submit("pass", pass_job, w.prepared, landed.mesh, landed.params, landed.number,
                       landed.final, landed, on_done=self._on_pass_geometry,
                       on_error=lambda m: w.report_error("Pass", m))
        if self.superseded:
            self.superseded = False
            self.runner.cancel()  # its finished work is kept: the next job starts from it
            if self.pending:
                self.start_mesh()

    def _on_pass_geometry(self, output) -> None:
        landed, geom = output
        if landed is not self.landed:
            return  # a newer pass landed meanwhile
        w = self.window
        self.pass_geometry = geom
        w.compare.show_current()
        w.set_pieces()
        w.hist_panel.show_geometry(geom, keep_previous=True)
        w.picking.clear_highlight()
        self.update_stale()

    def _on_tile(self, output) -> None:
        """A finished round-1 tile of the running mesh: draw its wireframe now."""
        geom, gen = output
        if gen != self.runner.generation or not self.runner.busy:
            return
        self.tile_pieces.append(Piece(geom))
        self.window.set_pieces()

    def _on_failed(self, message: str) -> None:
        warm = self.warm
        self.pending = self.warm = self.superseded = False
        if warm and not message.startswith(("BudgetError", "ParameterError")):
            # a warm remesh that fails is not the user's problem: a cold run of the same values
            # follows, and the status says why (a budget or a bad value would fail cold too)
            self.warm_failure = message.splitlines()[0]
            self.start_mesh(force_cold=True)
            self.window.status(f"the warm remesh failed ({self.warm_failure}); meshing from scratch")
            return
        self.window.report_error("Meshing failed", message)
        self.update_stale()

    def _on_mesh(self, fin) -> None:
        w = self.window
        prepared, params, box = fin.request
        if prepared is not w.prepared:
            return
        self.warm = self.superseded = False
        if fin.kind == "full":
            self.full_geometry = fin.payload
            self.region = None
            self.region_geometry = self.around_piece = None
            geom = self.full_geometry
        else:
            geom, self.around_piece = fin.payload
            self.region_geometry = geom
        self.pass_geometry = self.landed = None
        if fin.kind == "full":
            self._forget_view()
        w.tasks.cancel("pass")
        previous = w.hist_panel.geometry_shown
        w.compare.show_current()
        w.set_pieces()
        w.hist_panel.show_geometry(geom, keep_previous=previous is not None,
                                   title=("view " + box_text(box)) if box else "")
        w.picking.clear_highlight()
        r = geom.result
        q = gauges_of(r)
        tides = f" ({describe_tides(r.params)})" if r.params.tides.enabled else ""
        w.status(f"{'view ' if box else ''}mesh{tides}: {r.mesh.n_vertices:,} vertices, "
                 f"{r.mesh.n_elements:,} elements, β {q.beta.mean():.3f}, γ {q.gamma.mean():.3f} "
                 f"({fin.seconds:.1f} s)")
        self.update_stale()
        memory.trim()  # the previous mesh's arrays, given back
        w.mesh_shown.emit(r)
        if self.pending:
            self.start_mesh()
