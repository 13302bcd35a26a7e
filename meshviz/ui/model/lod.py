"""Level of detail for the mesh layers: full geometry for what is in view, else one texture.

Software OpenGL (Mesa llvmpipe) cannot pan a fine mesh smoothly as geometry; a texture of the
same picture pans at the speed of the bathymetry image (docs/performance.md, "Constants and the
measurements behind them"). After every view change (debounced) and every new mesh, :func:`plan`
decides per layer and per piece, on a worker thread:

- **geometry** when at most ``budget`` cells have their centre in the view box grown by half a
  view on every side (panning that far shows nothing missing): the connectivity of those cells
  (the vertices are the shared :class:`~meshviz.ui.model.geometry.MeshGeometry` points), or of all
  cells when they fit — then no view change needs a new plan;
- **raster** otherwise: the same box painted at the screen's pixel density by
  :mod:`meshviz.ui.model.raster`, with OpenGL's own rules, shown as an image.

The output is plain arrays; the GUI thread only wraps them into VTK objects.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .raster import raster_segments, raster_triangles

#: Cells drawn as geometry at most, per layer; above that the layer becomes a texture. The
#: budgets keep a layer within about the cost of its texture on a software OpenGL
#: (docs/performance.md, "The explorer"), and a coarse mesh's edges as geometry.
BUDGET = {"triangles": 100_000, "edges": 100_000, "boundary": 40_000}
#: The planned box is the view grown by this fraction of its size on every side.
MARGIN = 0.5
#: Largest raster side, pixels (the texture stays within what llvmpipe takes happily).
MAX_SIDE = 8192


@dataclass(eq=False)
class Plan:
    """How one piece of one layer is drawn.

    Attributes
    ----------
    mode : "geometry" or "raster"
    cells : (c,) int64 or None
        Geometry: indices of the cells drawn.
    complete : bool
        Geometry of every cell of the piece: no later view change needs a new plan.
    image : (h, w, 4) uint8 or None
        Raster: RGBA, row 0 at the bottom.
    box : (x0, x1, y0, y1) or None
        Raster: extent of the image, km.
    """

    mode: str
    cells: np.ndarray | None = None
    complete: bool = False
    image: np.ndarray | None = None
    box: tuple | None = None


@dataclass(frozen=True)
class View:
    """The map a plan is for.

    Attributes
    ----------
    box : (x0, x1, y0, y1)
        Visible box, km.
    pixels : (w, h)
        Size of the map view, pixels.
    scale : float
        Raster density relative to the screen (2 or 4 for a magnified export).
    """

    box: tuple
    pixels: tuple
    scale: float = 1.0


def grown(box, margin: float = MARGIN, clip=None):
    """``box`` grown by ``margin`` of its size on every side, intersected with ``clip``."""
    x0, x1, y0, y1 = box
    dx, dy = (x1 - x0) * margin, (y1 - y0) * margin
    g = (x0 - dx, x1 + dx, y0 - dy, y1 + dy)
    if clip is not None:
        g = (max(g[0], clip[0]), min(g[1], clip[1]), max(g[2], clip[2]), min(g[3], clip[3]))
    return g


def plan(kind: str, piece, view: View, colours, budget: int | None = None, width: int = 1) -> Plan:
    """Plan one piece of a layer (worker thread).

    Parameters
    ----------
    kind : "triangles", "edges" or "boundary"
        The cells the layer draws.
    piece : Piece
    view : View
        The visible box, the view's pixels and the raster density.
    colours : callable (cells (c,) int64) -> (c, 4) uint8
        RGBA of the given cells, for a raster.
    budget : int, optional
        Geometry cells at most (default :data:`BUDGET`\\[kind]).
    width : int
        Line width of a segment raster, pixels (not magnified with ``scale``, as OpenGL lines
        are not in a tiled magnified screenshot).
    """
    g = piece.geometry
    budget = BUDGET[kind] if budget is None else budget
    cells = piece.cells(kind)
    if len(cells) <= budget:
        return Plan("geometry", cells=cells, complete=True)
    centres = {"triangles": g.tri_centres, "edges": g.edge_centres,
               "boundary": g.boundary_centres}[kind][cells]
    box = grown(view.box, MARGIN, g.extent)
    if box[1] <= box[0] or box[3] <= box[2]:
        return Plan("geometry", cells=cells[:0])
    inside = ((centres[:, 0] >= box[0]) & (centres[:, 0] <= box[1])
              & (centres[:, 1] >= box[2]) & (centres[:, 1] <= box[3]))
    sel = cells[inside]
    if len(sel) <= budget:
        return Plan("geometry", cells=sel)
    vx0, vx1, vy0, vy1 = view.box
    w_px, h_px = view.pixels
    ppk_x = view.scale * max(w_px, 1) / max(vx1 - vx0, 1e-12)  # pixels per km
    ppk_y = view.scale * max(h_px, 1) / max(vy1 - vy0, 1e-12)
    shape = (int(min(MAX_SIDE, max(1, np.ceil((box[3] - box[2]) * ppk_y)))),
             int(min(MAX_SIDE, max(1, np.ceil((box[1] - box[0]) * ppk_x)))))
    rgba = colours(sel)
    xy = g.points[:, :2]
    if kind == "triangles":
        img = raster_triangles(xy, g.triangles[sel], rgba, box, shape)
    else:
        segs = g.edges[sel] if kind == "edges" else g.boundary[sel]
        img = raster_segments(xy, segs, rgba, box, shape, width=width)
    return Plan("raster", image=img, box=box)
