"""Opening a bathymetry or a coastline: read, project and cut the sea on a worker, with progress.

Several bathymetries (File → Add bathymetry…) are read and blended by the core's mosaic
(:func:`meshviz.core.inputs.mosaic.load_sources`, :func:`~meshviz.core.inputs.mosaic.build_mosaic`), as
``meshviz mesh --bathymetry A --bathymetry B`` does: each later file wins where it has data,
over a band of :data:`~meshviz.core.inputs.mosaic.BLEND_CELLS` cells of the coarser grid by default.

The window opens its first bathymetry this way too, so it is on screen before the grid is read
(:meth:`LoadController.open`); until then the map is empty and says what is loading. A failure
keeps what is loaded (or, the first time, leaves the window empty with the error shown:
:attr:`LoadController.error`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from qtpy import QtWidgets

from meshviz.core.errors import MeshvizError, one_line
from meshviz.core.pipeline import prepare

#: The steps of :func:`open_job`, as the progress bar counts them.
STEPS = ("reading the bathymetry", "projecting the grid and cutting out the sea", "sea mask")


def as_sources(path) -> tuple:
    """``path`` as the bathymetry sources in priority order: a file (or None, the bundled
    grid) → a tuple of one; a sequence of files → a tuple of them."""
    if path is None or isinstance(path, (str, os.PathLike)):
        return (path,)
    return tuple(path) or (None,)


def open_job(post, path, bbox, params, coastline_path=None, blend=None):
    """Worker: load and prepare a bathymetry file, or several blended (``path`` a sequence in
    priority order, ``blend`` the band width in metres, None: the core's default; None as a
    file: the bundled grid); the sea cut by a coastline file's land when one is given; the
    tides of ``params`` read onto the grid when enabled. ``post(step)`` is called with the
    index in :data:`STEPS` of the step starting. Returns (the sources as a tuple of paths, the
    Prepared, the coastline path, the Coastline, the warnings given meanwhile as lines: a fill
    value taken as missing, a source that never wins, a bbox beyond the grid ...)."""
    import warnings

    from meshviz.core.errors import MeshvizWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        out = _open(post, path, bbox, params, coastline_path, blend)
    said = []
    for w in caught:  # each once, in order: the mosaic repeats a source's own warnings
        text = one_line(w.message)
        if issubclass(w.category, MeshvizWarning) and text not in said:
            said.append(text)
    return (*out, tuple(said))


def _open(post, path, bbox, params, coastline_path=None, blend=None):
    from meshviz.core.inputs.bathymetry import default_asset_path, load  # netCDF4: here, not at start

    post(0)
    paths = tuple(default_asset_path() if p is None else p for p in as_sources(path))
    if len(paths) == 1:
        bathy = base = load(paths[0], bbox)
    else:
        from meshviz.core.inputs.mosaic import build_mosaic, load_sources

        bathy = build_mosaic(load_sources([Path(p) for p in paths], bbox), blend)
        base = bathy.base
    coastline = None
    if coastline_path:
        from meshviz.core.inputs.coastline import load_coastline

        coastline = load_coastline(coastline_path, bathy.bbox, base)
    post(1)
    prepared = prepare(bathy, params, coastline=coastline)
    post(2)
    prepared.sea_mask  # noqa: B018 (computed here, off the GUI thread)
    return paths, prepared, coastline_path, coastline


def sources_text(paths) -> str:
    """The file names of the sources, in priority order: ``"a.nc + survey.nc"``."""
    return " + ".join(Path(str(p)).name for p in paths)


def warm_projector(projector) -> None:
    """Create the projector's cached pyproj transformers on the GUI thread.

    Creating a pyproj Transformer for the first time on a worker thread crashed inside PROJ's
    ``proj_create`` (segfault, pyproj.libs libproj 9.5); built here once, the workers only use
    them.
    """
    x, y = projector.forward(np.array([0.0]), np.array([50.0]))
    projector.inverse(x, y)
    projector.jacobian(np.array([0.0]), np.array([50.0]))


class LoadController:
    """Opens bathymetry and coastline files for the window (File menu, constructor)."""

    def __init__(self, window):
        self.window = window
        #: The last failure of a first load (nothing loaded yet), else None.
        self.error: str | None = None
        #: What the empty map says before the first bathymetry is loaded.
        self.banner: str | None = None
        #: The region (W, E, S, N degrees) and blend band (m) the sources shown were read with:
        #: Add bathymetry and a reopen keep them.
        self.bbox = self.blend = None
        #: The warnings of the last load that succeeded, each one line (also in the status bar
        #: and the log: the "meshviz.ui" logger).
        self.warnings: tuple[str, ...] = ()
        #: The load being made: (path, bbox, coastline_path, blend), for :meth:`restart`.
        self.pending = None
        self.progress = QtWidgets.QProgressBar()
        self.progress.setObjectName("loadProgress")
        self.progress.setRange(0, len(STEPS))
        self.progress.setFixedWidth(160)
        self.progress.setFormat("loading %v/%m")
        self.progress.setVisible(False)
        window.statusBar().addPermanentWidget(self.progress)
        # the load's warnings stay in view (the status line is soon another step's)
        self.warning_label = QtWidgets.QLabel()
        self.warning_label.setObjectName("loadWarnings")
        self.warning_label.setStyleSheet("color: #b35900")
        self.warning_label.setVisible(False)
        window.statusBar().addPermanentWidget(self.warning_label)

    @property
    def busy(self) -> bool:
        return self.window.tasks.busy("open")

    def open(self, path, bbox, coastline_path, raise_errors: bool = False, wait: bool = False,
             blend=None) -> bool:
        """Load and prepare ``path`` — a file, or several blended (a sequence in priority
        order, ``blend`` m the band) — the sea cut by ``coastline_path``, in the background.

        ``wait`` blocks until it is ready and returns whether it loaded (scripts, tests);
        otherwise returns True once the request is made. ``raise_errors`` (with ``wait``)
        raises the failure when nothing is loaded yet.
        """
        w = self.window
        params = w.params
        if wait:
            try:
                out = open_job(lambda step: None, path, bbox, params, coastline_path, blend)
            except (MeshvizError, OSError, ValueError) as exc:
                if raise_errors and w.prepared is None:
                    raise
                self._failed(path, coastline_path, f"{type(exc).__name__}: {one_line(exc)}")
                return False
            self._opened(out, bbox, blend)
            return True
        what = coastline_path or as_sources(path)[-1] or "the bundled bathymetry"
        self.pending = (path, bbox, coastline_path, blend)
        self._step(0, what)
        w.tasks.submit("open", open_job, path, bbox, params, coastline_path, blend,
                       on_done=lambda out: self._opened(out, bbox, blend),
                       on_partial=lambda step: self._step(step, what),
                       on_error=lambda m: self._failed(path, coastline_path, m))
        return True

    def restart(self, pending=None) -> bool:
        """Submit the load being made (or ``pending``, one that was: :attr:`pending`) again
        with the window's parameters, which changed while it read (a parameter file with
        another domain); False when there is none."""
        pending = pending or (self.pending if self.busy else None)
        if pending is None:
            return False
        path, bbox, coastline_path, blend = pending
        return self.open(path, bbox, coastline_path, blend=blend)

    def show_warnings(self) -> None:
        """The last load's warnings in the status bar (the first, and how many more: the line
        at once, and a label that stays until the next load, all of them in its tooltip) and,
        each, in the log (the "meshviz.ui" logger, which prints warnings on stderr)."""
        label = self.warning_label
        label.setVisible(bool(self.warnings))
        if not self.warnings:
            return
        import logging

        log = logging.getLogger("meshviz.ui")
        for text in self.warnings:
            log.warning(text)
        more = f" (and {len(self.warnings) - 1} more warnings)" if len(self.warnings) > 1 else ""
        self.window.status(f"warning: {self.warnings[0]}{more}", error=True)
        first = self.warnings[0]
        label.setText(f"⚠ {len(self.warnings)} warning{'s' if len(self.warnings) > 1 else ''}: "
                      f"{first if len(first) <= 70 else first[:67] + '…'}")
        label.setToolTip("\n".join(self.warnings))

    def _step(self, step: int, what) -> None:
        self.progress.setVisible(True)
        self.progress.setValue(step)
        text = f"opening {Path(str(what)).name}: {STEPS[step]}…"
        self.window.status(text)
        self._set_banner(text if self.window.prepared is None else None)

    def _set_banner(self, text) -> None:
        self.banner = text
        self.window.frame.refresh()

    def _failed(self, path, coastline_path, message: str) -> None:
        w = self.window
        self.pending = None
        self.progress.setVisible(False)
        coast = coastline_path is not None and coastline_path != w.coastline_path
        sources = as_sources(path)
        # a file added to the sources shown: the new one is what failed
        adding = len(sources) > 1 and w.prepared is not None and \
            [str(p) for p in sources[:-1]] == [str(p) for p in w.bathymetry_paths]
        what = coastline_path if coast else (sources[-1] or "the bundled bathymetry")
        text = message if str(what) in message else f"{what}: {message}"
        if w.prepared is None:
            self.error = text
            self._set_banner(f"cannot open {Path(str(what)).name}: open another bathymetry "
                             "from the File menu")
        w.report_error("Cannot open coastline" if coast else
                       "Cannot add bathymetry" if adding else "Cannot open bathymetry", text)

    def _opened(self, output, bbox=None, blend=None) -> None:
        paths, prepared, coastline_path, coastline, said = output
        w = self.window
        self.pending = None
        self.progress.setVisible(False)
        self.error = None
        self.warnings = said
        warm_projector(prepared.projector)
        self._set_banner(None)
        self.bbox, self.blend = bbox, blend
        w.bathymetry_opened(paths, prepared, coastline_path, coastline)
