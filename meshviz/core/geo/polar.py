"""Grids that wrap all the way round or reach a pole, made into one planar sea.

A lon/lat grid spanning all longitudes has a seam: its west and east edges are one meridian
(180° for a grid of −180..180). Contoured in lon/lat, the sea's outline runs up the seam on one
side and down it on the other; projected, those two edges coincide, a slit with open boundary on
both sides. A grid that reaches a pole has its last row collapse to one point. This module:

- closes such a grid (:func:`closed`): the seam column repeated 360° on, a row at the pole
  holding the mean of the row next to it, so the lon/lat outline meets itself exactly;
- joins the sea across the seam (:func:`joined`): the outlines are projected with their
  longitudes in one range (so the seam's two edges project to the same points) and united, which
  removes the slit; a water body cut in two by the seam becomes one, and land across it one
  island (around a south polar cap: Antarctica);
- labels the open boundary by the bbox sides that exist (:func:`open_sides`): a cap has only
  its equatorward edge.

The default CRS of such a box is the polar stereographic of its pole
(:func:`meshviz.core.geo.projection.default_crs`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import shapely

from .projection import Projector, polar_extent

__all__ = ["is_polar", "closed", "joined", "open_sides"]


def _cell(grid) -> tuple[float, float]:
    return (float(np.median(np.diff(grid.lon))), float(np.median(np.diff(grid.lat))))


def _bbox(grid) -> tuple[float, float, float, float]:
    return (float(grid.lon[0]), float(grid.lon[-1]), float(grid.lat[0]), float(grid.lat[-1]))


def is_polar(grid) -> bool:
    """Whether a lon/lat grid (increasing ``lon``, ``lat``) spans all longitudes or reaches a
    pole (within one node spacing)."""
    full, pole = polar_extent(_bbox(grid), _cell(grid))
    return full or pole is not None


def closed(grid):
    """``grid`` (a :class:`~meshviz.core.inputs.bathymetry.Bathymetry`) with its seam column
    repeated 360° east when it spans all longitudes, and a row at the pole it reaches (the mean
    of the nearest row, NaN where that row has no data); the grid itself when neither."""
    full, pole = polar_extent(_bbox(grid), _cell(grid))
    lon, lat, z = grid.lon, grid.lat, grid.elevation
    if full and lon[-1] - lon[0] < 360.0 - 1e-9:
        lon = np.append(lon, lon[0] + 360.0)
        z = np.concatenate([z, z[:, :1]], axis=1)
    if pole == "north" and lat[-1] < 90.0:
        lat, z = np.append(lat, 90.0), np.vstack([z, _pole_row(z[-1])])
    elif pole == "south" and lat[0] > -90.0:
        lat, z = np.insert(lat, 0, -90.0), np.vstack([_pole_row(z[0]), z])
    if lon is grid.lon and lat is grid.lat:
        return grid
    return dataclasses.replace(grid, lon=lon, lat=lat, elevation=z)


def _pole_row(row: np.ndarray) -> np.ndarray:
    ok = np.isfinite(row)
    return np.full(row.shape, float(row[ok].mean()) if ok.any() else np.nan)


def joined(polygons, projector: Projector) -> list[shapely.Polygon]:
    """The lon/lat ``polygons`` projected and united across the seam, largest first, with
    repeated points (a pole, a seam's ends) removed."""
    out = []
    for g in polygons:
        rings = [np.asarray(g.exterior.coords), *[np.asarray(h.coords) for h in g.interiors]]
        xy = [_projected(r, projector) for r in rings]
        p = shapely.make_valid(shapely.Polygon(xy[0], xy[1:]))
        out.extend(q for q in shapely.get_parts(p) if isinstance(q, shapely.Polygon))
    union = shapely.union_all(out) if out else shapely.Polygon()
    parts = [q for q in shapely.get_parts(union) if isinstance(q, shapely.Polygon) and q.area > 0]
    return sorted((shapely.remove_repeated_points(q, 1e-6) for q in parts), key=lambda q: -q.area)


def _projected(ring: np.ndarray, projector: Projector) -> np.ndarray:
    # one longitude range: the seam's two edges (−180 and 180) become the same input, the same
    # projected points, bit for bit
    lon = (ring[:, 0] + 180.0) % 360.0 - 180.0
    x, y = projector.forward(lon, ring[:, 1])
    return np.column_stack([x, y])


def open_sides(grid) -> tuple[bool, bool, bool, bool]:
    """Which of the bbox sides (W, E, S, N) of a lon/lat grid are open boundary: neither W nor
    E when it spans all longitudes, not the pole's side when it reaches one."""
    full, pole = polar_extent(_bbox(grid), _cell(grid))
    return (not full, not full, pole != "south", pole != "north")
