"""What every map layer shares: the Scene it draws from, visibility, opacity, colormap, legend.

A layer's data are computed off the GUI thread: :meth:`Layer.job` returns a function and its
arguments (numpy arrays and frozen values only) that a worker runs, and :meth:`Layer.apply`
turns the function's result into VTK objects on the GUI thread. Layers with nothing to compute
return None from ``job`` and draw in :meth:`Layer.update`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# z offsets so that lines draw above faces in a plan view (display km)
Z_GRID, Z_FACES, Z_LINES, Z_TOP = 0.0, 0.1, 0.2, 0.3

LAND_GREY = (0.62, 0.62, 0.60)
#: Where the bathymetry has no data (beyond its lon/lat box, or a missing value): pale violet-grey,
#: distinct from land and from the white beyond the map.
NODATA_COLOUR = (0.86, 0.85, 0.92)
COAST_COLOUR = (0.55, 0.27, 0.07)   # brown
OPEN_COLOUR = (0.0, 0.45, 0.95)     # blue
ELLIPSE_COLOUR = (0.10, 0.10, 0.10)
OVERLAP_COLOUR = (0.90, 0.05, 0.05)  # red
#: Opacity factor of the last full mesh around a region meshed at other parameters.
DIM = 0.35
#: Opacity factor of the mesh layers while the mesh shown is stale (made with other parameters
#: than the panel's, or a pass that is not final).
STALE_DIM = 0.35


@dataclass
class Scene:
    """What the layers draw from.

    Attributes
    ----------
    prepared : Prepared
        The bathymetry on the projected grid and the sea.
    metric : Metric or None
        The metric of the current parameters (its grid fields computed by a worker).
    pieces : tuple of Piece
        The meshes shown (:mod:`meshviz.ui.model.geometry`): the last full mesh, and a region.
    result : RunResult or None
        The newest mesh shown (ellipses, picking).
    view_box : (x0, x1, y0, y1) or None
        Visible box, km.
    view_pixels : (w, h)
        Size of the map view, pixels.
    scale : float
        Raster density relative to the screen (magnified exports).
    """

    prepared: object
    metric: object = None
    pieces: tuple = ()
    result: object = None
    view_box: tuple | None = None
    view_pixels: tuple = (800, 800)
    scale: float = 1.0


@dataclass(frozen=True)
class Legend:
    """A colour bar drawn beside the map (:mod:`meshviz.ui.widgets.legend`)."""

    title: str
    cmap: str
    clim: tuple
    log: bool = False
    fmt: str = "{:.3g}"
    #: (label, (r, g, b)) of colours outside the strip (land, no data), drawn under it.
    swatches: tuple = ()


def same(a, b) -> bool:
    """Two keys (tuples of objects) hold the very same objects."""
    return a is not None and b is not None and len(a) == len(b) and all(x is y for x, y in zip(a, b))


def rgba(colour, alpha: float = 1.0) -> np.ndarray:
    """(4,) uint8 of an (r, g, b) in [0, 1]."""
    return (np.array([*colour, alpha]) * 255 + 0.5).astype(np.uint8)


class Layer:
    """Base adapter: its actors, visibility, opacity, colormap and legend."""

    name = ""
    label = ""
    default_cmap = "viridis"
    default_visible = False
    has_cmap = True
    dims_when_stale = False  #: drawn from the mesh shown, dimmed while it is stale
    has_legend = False  #: a colour bar beside the map while it is shown

    def __init__(self, plotter):
        self.plotter = plotter
        self.actors: list = []
        self.visible = self.default_visible
        self.opacity = 1.0
        self.stale_factor = 1.0
        self.cmap = self.default_cmap

    # -- API ---------------------------------------------------------------------------------------
    def job(self, scene: Scene):
        """(function, args) to run on a worker for ``scene``, or None when nothing is due."""
        return None

    def apply(self, output) -> None:
        """Draw the output of :meth:`job`'s function (GUI thread)."""

    def update(self, scene: Scene) -> None:
        """Draw what needs no worker (GUI thread)."""

    def legend(self) -> Legend | None:
        return None

    def scalars(self):
        return None

    def set_visible(self, on: bool) -> None:
        self.visible = bool(on)
        for a in self.actors:
            a.SetVisibility(self.visible)

    def set_opacity(self, value: float) -> None:
        self.opacity = float(value)
        for a in self.actors:
            a.GetProperty().SetOpacity(self.opacity * getattr(a, "_dim", 1.0) * self.stale_factor)

    def set_stale(self, on: bool) -> None:
        """Dim the layer (:data:`STALE_DIM`) while the mesh it draws is stale, when it is drawn
        from the mesh (:attr:`dims_when_stale`)."""
        f = STALE_DIM if on and self.dims_when_stale else 1.0
        if f != self.stale_factor:
            self.stale_factor = f
            self.set_opacity(self.opacity)

    def shown_opacity(self) -> list[float]:
        """The opacity each actor is drawn with (tests)."""
        return [a.GetProperty().GetOpacity() for a in self.actors]

    def set_cmap(self, name: str) -> None:
        self.cmap = name

    def close(self) -> None:
        for a in self.actors:
            self.plotter.renderer.RemoveActor(a)
        self.actors = []

    # -- helpers -----------------------------------------------------------------------------------
    def _add(self, actor, dim: float = 1.0):
        actor._dim = dim
        actor.SetVisibility(self.visible)
        actor.GetProperty().SetOpacity(self.opacity * dim * self.stale_factor)
        actor.SetPickable(False)
        self.plotter.renderer.AddActor(actor)
        self.actors.append(actor)
        return actor
