"""“Mesh this view”: the existing pipeline on the bathymetry subset of a lon/lat box (no Qt).

The region is meshed in the full map's CRS and on its projected grid spacing, so the two meshes
overlay exactly and the metric is the one the sliders show; the cut edges of the subset lie on
its bbox and so become open boundary, as the bbox edges of any run do.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Generator

from meshviz.core.errors import ParameterError
from meshviz.core.geo.grid import ProjectedGrid
from meshviz.core.geo.projection import lonlat_box_to_xy, xy_box_to_lonlat
from meshviz.core.geo.sea import extract_domain
from meshviz.core.params import Params
from meshviz.core.pipeline import Prepared, RunResult, iter_run
from meshviz.core.progress import Progress


def view_region(prepared: Prepared, view_box_m) -> tuple[float, float, float, float]:
    """The lon/lat box (W, E, S, N) covering the projected view box, clipped to the bathymetry.

    Raises ParameterError when the view does not overlap the bathymetry.
    """
    w, e, s, n = xy_box_to_lonlat(prepared.projector, view_box_m)
    bw, be, bs, bn = prepared.bathymetry.bbox
    box = (max(w, bw), min(e, be), max(s, bs), min(n, bn))
    if not (box[1] > box[0] and box[3] > box[2]):
        raise ParameterError("the view does not overlap the bathymetry")
    return box


def prepare_region(prepared: Prepared, params: Params, box, land=None) -> Prepared:
    """The bathymetry inside ``box`` (W, E, S, N degrees), projected like ``prepared``; the sea
    cut by ``land`` (a coastline's, lon/lat) when given, the tides of ``params`` read onto the
    subset's grid when enabled."""
    sub = prepared.bathymetry.subset(box)
    proj = prepared.projector
    grid = ProjectedGrid.from_bathymetry(sub, proj, prepared.grid.dx)
    sea = extract_domain(sub, proj, 0.0, land=land)
    out = Prepared(sub, grid, sea, params.domain.island_area_factor, params.domain.channel_factor)
    if params.tides.enabled:
        from meshviz.core.metric.tides.prepare import with_tides

        out = with_tides(out, params.tides)
    return out


def region_params(prepared: Prepared, params: Params) -> Params:
    """``params`` with the full map's CRS and grid spacing (what the region is meshed with)."""
    crs = prepared.projector.crs
    spec = crs.to_string() if crs.to_epsg() is not None else crs.to_wkt()
    return replace(params, domain=replace(params.domain, crs=spec, grid_spacing=prepared.grid.dx))


def iter_region_run(prepared: Prepared, params: Params, box, cancel: Callable[[], bool] | None = None,
                    land=None, tiling=None) -> Generator[Progress, None, RunResult]:
    """Prepare the subset of ``box`` (cut by ``land``) and mesh it (``tiling``: as
    :func:`~meshviz.core.pipeline.iter_run`); yields Progress, returns the RunResult."""
    yield Progress("prepare", 0, params.mesher.max_passes, 0, 0, 0.0,
                   f"region {box[0]:.2f}..{box[1]:.2f}°E {box[2]:.2f}..{box[3]:.2f}°N: preparing")
    sub = prepare_region(prepared, params, box, land)
    if cancel is not None and cancel():
        from meshviz.core.errors import Cancelled

        raise Cancelled("meshing cancelled")
    return (yield from iter_run(sub, region_params(prepared, params), cancel, tiling=tiling))


def region_density(prepared: Prepared, metric, box) -> float:
    """Predicted elements of the sea inside the lon/lat ``box`` (density integral on the grid
    nodes whose projected position falls inside the box's projected outline's bbox)."""
    x0, x1, y0, y1 = lonlat_box_to_xy(prepared.projector, box)
    g = prepared.grid
    inside = ((g.y >= y0) & (g.y <= y1))[:, None] & ((g.x >= x0) & (g.x <= x1))[None, :]
    return float(metric.density(prepared.sea_mask & inside))

