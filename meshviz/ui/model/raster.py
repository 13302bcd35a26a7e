"""Rasterise triangles and segments into RGBA images with numpy (no Qt, no VTK).

The level-of-detail layers (:mod:`meshviz.ui.model.lod`) draw a mesh that has more cells in view than
a software OpenGL can pan smoothly as one texture instead, computed here on a worker thread.
The rules follow what OpenGL itself does, so the picture matches the full-detail rendering:

- a pixel takes the colour of the triangle containing its centre (sub-pixel triangles that
  contain no pixel centre vanish, exactly as when OpenGL rasterises them);
- a segment lights every pixel its DDA walk (one sample per pixel step along its longer axis)
  passes through, like an aliased 1-pixel line; a ``width`` > 1 paints a square brush of that side.

Image convention: ``box = (x0, x1, y0, y1)`` in the units of the points; an image of shape
``(h, w, 4)`` has pixel (j, i) centred at ``(x0 + (i + ½)(x1 − x0)/w, y0 + (j + ½)(y1 − y0)/h)``,
so row 0 is the bottom row (the layout of a ``vtkImageData`` with origin at the first centre).
"""

from __future__ import annotations

import numpy as np

#: Work in chunks of this many primitives: bounded memory on multi-million-cell meshes.
CHUNK = 500_000


def pixel_coordinates(xy: np.ndarray, box, shape) -> np.ndarray:
    """(n, 2) float64: ``xy`` in pixel-centre units (pixel (j, i) centred at (i, j))."""
    x0, x1, y0, y1 = box
    h, w = shape
    p = np.empty((len(xy), 2))
    p[:, 0] = (xy[:, 0] - x0) * (w / (x1 - x0)) - 0.5
    p[:, 1] = (xy[:, 1] - y0) * (h / (y1 - y0)) - 0.5
    return p


def raster_triangles(xy: np.ndarray, triangles: np.ndarray, colours: np.ndarray, box, shape,
                     out: np.ndarray | None = None) -> np.ndarray:
    """Paint triangles (pixel-centre rule) into an (h, w, 4) uint8 RGBA image.

    Parameters
    ----------
    xy : (n, 2) float
        Vertex coordinates (any unit, the same as ``box``).
    triangles : (m, 3) int
        Vertex indices, either orientation.
    colours : (m, 4) uint8
        RGBA of each triangle.
    box : (x0, x1, y0, y1)
        Extent of the image.
    shape : (h, w)
        Image size in pixels.
    out : (h, w, 4) uint8, optional
        Image to paint into (default: a new transparent one).
    """
    h, w = shape
    img = np.zeros((h, w, 4), np.uint8) if out is None else out
    p = pixel_coordinates(np.asarray(xy, float), box, shape)
    tri = np.asarray(triangles)
    for s in range(0, len(tri), CHUNK):
        t = tri[s:s + CHUNK]
        a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
        lo = np.minimum(np.minimum(a, b), c)
        hi = np.maximum(np.maximum(a, b), c)
        i0 = np.maximum(np.ceil(lo[:, 0]), 0).astype(np.int64)
        i1 = np.minimum(np.floor(hi[:, 0]), w - 1).astype(np.int64)
        j0 = np.maximum(np.ceil(lo[:, 1]), 0).astype(np.int64)
        j1 = np.minimum(np.floor(hi[:, 1]), h - 1).astype(np.int64)
        ni = np.maximum(i1 - i0 + 1, 0)
        nj = np.maximum(j1 - j0 + 1, 0)
        count = ni * nj
        keep = np.nonzero(count)[0]
        if keep.size == 0:
            continue
        count = count[keep]
        k = np.repeat(keep, count)  # triangle (within the chunk) of each candidate pixel
        local = np.arange(k.size) - np.repeat(np.cumsum(count) - count, count)
        ii = i0[k] + local % ni[k]
        jj = j0[k] + local // ni[k]
        # edge functions; a triangle of either orientation contains the point when all three
        # have the sign of its area
        px, py = ii.astype(float), jj.astype(float)
        ax, ay, bx, by, cx, cy = a[k, 0], a[k, 1], b[k, 0], b[k, 1], c[k, 0], c[k, 1]
        e0 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        e1 = (cx - bx) * (py - by) - (cy - by) * (px - bx)
        e2 = (ax - cx) * (py - cy) - (ay - cy) * (px - cx)
        area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
        sgn = np.where(area >= 0, 1.0, -1.0)
        inside = (e0 * sgn >= 0) & (e1 * sgn >= 0) & (e2 * sgn >= 0)
        img[jj[inside], ii[inside]] = colours[s + k[inside]]
    return img


def raster_segments(xy: np.ndarray, segments: np.ndarray, colours: np.ndarray, box, shape,
                    width: int = 1, out: np.ndarray | None = None) -> np.ndarray:
    """Paint segments (aliased DDA lines ``width`` pixels wide) into an RGBA image.

    Parameters
    ----------
    xy : (n, 2) float
        Vertex coordinates.
    segments : (k, 2) int
        Vertex indices of each segment.
    colours : (k, 4) uint8, or (4,) uint8 for one colour
        RGBA of each segment.
    box, shape, out
        As in :func:`raster_triangles`.
    width : int
        Pixels (a square brush of this side).
    """
    h, w = shape
    img = np.zeros((h, w, 4), np.uint8) if out is None else out
    p = pixel_coordinates(np.asarray(xy, float), box, shape)
    seg = np.asarray(segments)
    colours = np.asarray(colours, np.uint8)
    one = colours.ndim == 1
    offsets = [(ox, oy) for ox in range(max(1, width)) for oy in range(max(1, width))]
    for s in range(0, len(seg), CHUNK):
        e = seg[s:s + CHUNK]
        a, b = p[e[:, 0]], p[e[:, 1]]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        vis = (hi[:, 0] >= -1) & (lo[:, 0] <= w) & (hi[:, 1] >= -1) & (lo[:, 1] <= h)
        idx = np.nonzero(vis)[0]
        if idx.size == 0:
            continue
        a, b = _clip(a[idx], b[idx], (-1.0, w + 0.0, -1.0, h + 0.0))
        d = b - a
        # one sample per pixel step along the longer axis, ends included
        steps = np.ceil(np.abs(d).max(axis=1)).astype(np.int64)
        n = steps + 1
        k = np.repeat(np.arange(idx.size), n)
        t = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(steps[k], 1)
        px = np.rint(a[k, 0] + t * d[k, 0]).astype(np.int64)
        py = np.rint(a[k, 1] + t * d[k, 1]).astype(np.int64)
        col = colours if one else colours[s + idx[k]]
        for ox, oy in offsets:
            qx, qy = px + ox, py + oy
            ok = (qx >= 0) & (qx < w) & (qy >= 0) & (qy < h)
            img[qy[ok], qx[ok]] = col if one else col[ok]
    return img


def _clip(a: np.ndarray, b: np.ndarray, box) -> tuple[np.ndarray, np.ndarray]:
    """Segments a → b (k, 2) clipped to ``box`` (Liang–Barsky); those outside become a point
    outside (nothing painted)."""
    d = b - a
    tlo, thi = np.zeros(len(a)), np.ones(len(a))
    for ax, (lo, hi) in enumerate(((box[0], box[1]), (box[2], box[3]))):
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (lo - a[:, ax]) / d[:, ax]
            t2 = (hi - a[:, ax]) / d[:, ax]
        flat = d[:, ax] == 0
        out = flat & ((a[:, ax] < lo) | (a[:, ax] > hi))
        tlo = np.where(flat, tlo, np.maximum(tlo, np.minimum(t1, t2)))
        thi = np.where(flat, thi, np.minimum(thi, np.maximum(t1, t2)))
        thi = np.where(out, -1.0, thi)
    gone = thi < tlo
    tlo, thi = np.where(gone, 0.0, tlo), np.where(gone, 0.0, thi)
    a2, b2 = a + tlo[:, None] * d, a + thi[:, None] * d
    a2[gone] = b2[gone] = -10.0
    return a2, b2


def map_colours(values: np.ndarray, table: np.ndarray, clim, log: bool = False,
                nan_rgba=(0, 0, 0, 0)) -> np.ndarray:
    """(k, 4) uint8: ``values`` through the colour ``table`` over ``clim`` (clipped)."""
    v = np.asarray(values, float)
    lo, hi = clim
    if log:
        v, lo, hi = np.log(np.maximum(v, 1e-300)), np.log(lo), np.log(hi)
    f = (v - lo) / (hi - lo if hi > lo else 1.0)
    bad = ~np.isfinite(f)
    i = np.clip((np.where(bad, 0.0, f) * (len(table) - 1) + 0.5).astype(np.int64), 0, len(table) - 1)
    out = table[i]
    if bad.any():
        out[bad] = nan_rgba
    return out
