"""The sea: water connected to the open ocean inside the bbox, bounded by the 0 m isobath.

The 0 m isobath is contoured (contourpy, filled, marching squares on the geographic grid, as the
paper took its coastline from ETOPO-5 too). The largest water body is the sea; every other body
(the Mediterranean corner at 43°N, lakes) is dropped. Islands are holes; islands smaller than a
threshold are dropped. Ring segments lying on the bbox edge are the open boundary, the rest coast.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import contourpy
import numpy as np
import shapely

from ..errors import DomainError
from ..mesh import COAST, OPEN
from .polar import closed, is_polar, joined, open_sides
from .projection import Projector, format_bbox, geodesic_area
from .segments import nearest_labels, side_labels

if TYPE_CHECKING:  # geo sits below inputs: the bathymetry is only a type here
    from ..inputs.bathymetry import Bathymetry


_ISOBATH = 1e-3  # metres; see extract_domain


@dataclass(frozen=True, eq=False)
class Ring:
    """A closed boundary ring (first point not repeated).

    Attributes
    ----------
    lonlat : (p, 2) float64 degrees
    xy : (p, 2) float64 projected metres
    tags : (p,) int8
        Tag of segment i → i+1 (:data:`~meshviz.core.mesh.COAST` or ``OPEN``).
    area : float
        True (geodesic) enclosed area, m².
    labels : (p,) int64 or None
        Segment label of segment i → i+1 (a domain file's tag), or None (the tags). The
        boundary's discretisation starts a new run where the label changes, so the ends of a
        tagged piece are mesh vertices (:mod:`meshviz.core.meshing.boundary`).
    """

    lonlat: np.ndarray
    xy: np.ndarray
    tags: np.ndarray
    area: float
    labels: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Domain:
    """The sea polygon in projected coordinates, with its islands.

    Attributes
    ----------
    exterior : Ring
        Outer boundary of the sea (coast and open segments), counter-clockwise.
    islands : tuple of Ring
        Every island (hole) found, clockwise, largest first; :meth:`with_min_island_area`
        drops small ones.
    projector : Projector
    dropped_bodies : int
        Water bodies not connected to the main sea (Mediterranean corner, lakes).
    dropped_bodies_area : float
        Their true area, m².
    dropped_islands : int
        Islands removed by the area threshold.
    """

    exterior: Ring
    islands: tuple[Ring, ...]
    projector: Projector
    dropped_bodies: int = 0
    dropped_bodies_area: float = 0.0
    dropped_islands: int = 0
    min_island_area: float = 0.0
    _all_islands: tuple[Ring, ...] = field(default=(), repr=False)
    #: The boundary as tagged pieces (a domain file's), where mesh edges get their segment
    #: labels (:func:`meshviz.core.geo.segments.label_boundary`); None: the bbox sides.
    tagged: object = None

    @property
    def crs(self):
        return self.projector.crs

    @property
    def area(self) -> float:
        """True sea area, m² (exterior minus kept islands)."""
        return self.exterior.area - sum(r.area for r in self.islands)

    @property
    def rings(self) -> tuple[Ring, ...]:
        return (self.exterior, *self.islands)

    @cached_property
    def polygon(self) -> shapely.Polygon:
        """The sea as a shapely Polygon in projected metres."""
        return shapely.Polygon(self.exterior.xy, [r.xy for r in self.islands])

    def with_min_island_area(self, area: float) -> "Domain":
        """The same sea with islands below ``area`` (true m²) dropped (they become sea)."""
        every = self._all_islands or self.islands
        kept = tuple(r for r in every if r.area >= area)
        return Domain(
            self.exterior, kept, self.projector, self.dropped_bodies, self.dropped_bodies_area,
            len(every) - len(kept), area, every, self.tagged,
        )

    def opened(self, radius: float) -> "Domain":
        """The sea after a morphological opening of ``radius`` (projected metres).

        Sea features narrower than 2·radius — the one-cell spikes and slivers that marching
        squares leaves in fjords, channels no element could fit in — are removed; the rest of
        the boundary is unchanged (mitre joins restore straight edges and corners exactly).
        Where the opening splits the sea, the largest part is kept. Segments lying on the
        original open boundary stay OPEN.
        """
        if radius <= 0:
            return self
        poly = self.polygon
        out = poly.buffer(-radius, join_style="mitre", mitre_limit=4.0)
        out = out.buffer(radius, join_style="mitre", mitre_limit=4.0)
        parts = [g for g in getattr(out, "geoms", [out]) if isinstance(g, shapely.Polygon) and not g.is_empty]
        if not parts:
            raise DomainError(f"no sea is left after removing channels narrower than {2 * radius / 1e3:g} km")
        sea = max(parts, key=lambda g: g.area)
        if self.tagged is not None:
            # GEOS drops collinear vertices: put back those of the drawn boundary that lie on
            # the opened one (where a tag changes on a straight side, the densified meridians)
            drawn = shapely.multipoints(np.vstack([r.xy for r in self.rings]))
            sea = shapely.snap(sea, drawn, 1e-6 * radius + 1e-6)
        ext = self.exterior
        open_idx = np.flatnonzero(ext.tags == OPEN)
        open_lines = shapely.MultiLineString(
            [np.vstack([ext.xy[i], ext.xy[(i + 1) % len(ext.xy)]]) for i in open_idx]
        ) if len(open_idx) else None
        tol = 1e-6 * radius + 1e-6

        def ring(coords, ccw: bool) -> Ring:
            xy = _oriented(np.asarray(coords, float)[:-1], ccw)
            lon, lat = self.projector.inverse(xy[:, 0], xy[:, 1])
            tags = np.full(len(xy), COAST, np.int8)
            if open_lines is not None and ccw:
                on = shapely.distance(shapely.points(xy), open_lines) <= tol
                tags[on & np.roll(on, -1)] = OPEN
            labels = None if self.tagged is None else nearest_labels(
                self.tagged, 0.5 * (xy + np.roll(xy, -1, axis=0)), tags)  # segment middles
            return Ring(np.column_stack([lon, lat]), xy, tags, geodesic_area(lon, lat), labels)

        islands = tuple(sorted((ring(h.coords, False) for h in sea.interiors), key=lambda r: -r.area))
        return Domain(ring(sea.exterior.coords, True), islands, self.projector, self.dropped_bodies,
                      self.dropped_bodies_area, self.dropped_islands, self.min_island_area, islands,
                      self.tagged)

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Boolean (n,) whether points (n, 2) projected metres lie in the sea."""
        shapely.prepare(self.polygon)
        return shapely.contains_xy(self.polygon, xy[:, 0], xy[:, 1])


def _ring_tags(lonlat: np.ndarray, bbox: tuple[float, float, float, float],
               sides=(True, True, True, True)) -> np.ndarray:
    """OPEN for segments lying along one bbox edge (of those ``sides`` W, E, S, N that are open
    boundary), COAST otherwise."""
    w, e, s, n = bbox
    lon, lat = lonlat[:, 0], lonlat[:, 1]
    tol = 1e-7 * max(e - w, n - s)
    nxt = np.roll(np.arange(len(lon)), -1)
    tags = np.full(len(lon), COAST, np.int8)
    pole = np.abs(lat) > 90.0 - 1e-9  # on every meridian: on the west and the east edge
    edges = (pole | (np.abs(lon - w) < tol), pole | (np.abs(lon - e) < tol), np.abs(lat - s) < tol,
             np.abs(lat - n) < tol)
    for on, side in zip(edges, sides):
        if side:
            tags[on & on[nxt]] = OPEN
    return tags


def _oriented(ring: np.ndarray, ccw: bool) -> np.ndarray:
    x, y = ring[:, 0], ring[:, 1]
    signed = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    return ring if (signed > 0) == ccw else ring[::-1]


def _minus_land(polygons: list, land) -> list:
    """The water polygons minus ``land``, as valid polygons (slivers of the cut dropped)."""
    shapely.prepare(land)
    out = []
    for g in polygons:
        if not land.intersects(g):
            out.append(g)
            continue
        cut = shapely.make_valid(g.difference(land))
        parts = shapely.get_parts(shapely.get_parts(cut))  # collections of multi-parts, flat
        out.extend(p for p in parts
                   if isinstance(p, shapely.Polygon) and not p.is_empty and p.area > 0)
    return out


def extract_domain(bathy: Bathymetry, projector: Projector, min_island_area: float = 0.0,
                   land: shapely.Geometry | None = None) -> Domain:
    """Cut the sea out of ``bathy`` and project it.

    Parameters
    ----------
    bathy : Bathymetry
        Geographic grid, elevation positive up (NaN treated as land).
    projector : Projector
        Target CRS.
    min_island_area : float
        Islands with a smaller true area (m²) are dropped.
    land : shapely geometry, optional
        Land polygons in lon/lat degrees (a coastline file's): the sea is the bathymetry's
        water minus this land, so its coast follows the file where the file has more land.

    Raises
    ------
    DomainError
        If the bbox holds no water at all.
    """
    if is_polar(bathy):
        return _polar_domain(bathy, projector, min_island_area, land)
    cleaned = _water(bathy, land)
    areas = [geodesic_area(*np.asarray(g.exterior.coords)[:-1].T) for g in cleaned]
    main = int(np.argmax(areas))
    sea = cleaned[main]
    bbox = bathy.bbox

    def ring(coords: np.ndarray, ccw: bool) -> Ring:
        ll = _oriented(np.asarray(coords, float)[:-1], ccw)
        x, y = projector.forward(ll[:, 0], ll[:, 1])
        return Ring(ll, np.column_stack([x, y]), _ring_tags(ll, bbox), geodesic_area(ll[:, 0], ll[:, 1]))

    exterior = ring(sea.exterior.coords, ccw=True)
    holes = sorted((ring(h.coords, ccw=False) for h in sea.interiors), key=lambda r: -r.area)
    for h in holes:
        h.tags[:] = COAST  # an island never touches the bbox edge (it would not be a hole)
    dom = Domain(
        exterior, tuple(holes), projector,
        dropped_bodies=len(cleaned) - 1,
        dropped_bodies_area=float(sum(areas) - areas[main]),
        _all_islands=tuple(holes),
    )
    return dom.with_min_island_area(min_island_area)


def _water(bathy: Bathymetry, land) -> list:
    """The water polygons of ``bathy`` (lon/lat) inside its bbox, minus ``land``; DomainError
    when there are none."""
    z = np.where(np.isfinite(bathy.elevation), bathy.elevation, 1.0)
    if not (z < 0).any():
        raise DomainError(f"{bathy.source}: the bbox {format_bbox(bathy.bbox)} holds no sea "
                          "(all land); if the grid's values are depths, give --positive down")
    gen = contourpy.contour_generator(
        bathy.lon, bathy.lat, z, fill_type=contourpy.FillType.OuterOffset, name="serial"
    )
    # Contour at +1 mm, not 0: ETOPO-style integer grids have many nodes exactly at 0 m, where a
    # level-0 contour passes through the node and rings touch (pinch points the mesher cannot
    # use). +1 mm counts 0 m nodes as water, which gives the island counts Euler's formula
    # implies on Table 1 (docs/performance.md, "Constants and the measurements behind them").
    polys, offsets = gen.filled(-1e12, _ISOBATH)
    # Snap the tiny bbox tolerance away and clean touching rings (saddles of marching squares).
    geoms = [shapely.Polygon(p[o[0]:o[1]], [p[a:b] for a, b in zip(o[1:-1], o[2:])]) for p, o in zip(polys, offsets)]
    cleaned = []
    for g in geoms:
        g = shapely.make_valid(g) if not g.is_valid else g
        cleaned.extend(getattr(g, "geoms", [g]))
    cleaned = [g for g in cleaned if isinstance(g, shapely.Polygon) and not g.is_empty]
    if land is not None:
        cleaned = _minus_land(cleaned, land)
    if not cleaned:
        raise DomainError(f"{bathy.source}: no sea polygon could be formed from the 0 m isobath"
                          + (" outside the coastline's land" if land is not None else ""))
    return cleaned


def _polar_domain(bathy: Bathymetry, projector: Projector, min_island_area: float,
                  land) -> Domain:
    """:func:`extract_domain` of a grid that spans all longitudes or reaches a pole: the water
    contoured on the closed grid and joined across the seam in the projected plane
    (:mod:`meshviz.core.geo.polar`); the open boundary is the bbox sides that exist, labelled
    by side."""
    grid = closed(bathy)
    parts = joined(_water(grid, land), projector)
    if not parts:
        raise DomainError(f"{bathy.source}: no sea polygon could be formed from the 0 m isobath")
    sides = open_sides(bathy)
    bbox = grid.bbox

    def ring(coords, ccw: bool, island: bool) -> Ring:
        xy = _oriented(np.asarray(coords, float)[:-1], ccw)
        lon, lat = projector.inverse(xy[:, 0], xy[:, 1])
        ll = np.column_stack([lon, lat])
        tags = np.full(len(xy), COAST, np.int8) if island else _ring_tags(ll, bbox, sides)
        return Ring(ll, xy, tags, geodesic_area(lon, lat))

    areas = [ring(p.exterior.coords, True, False).area for p in parts]
    main = int(np.argmax(areas))
    exterior = ring(parts[main].exterior.coords, True, False)
    holes = sorted((ring(h.coords, False, True) for h in parts[main].interiors),
                   key=lambda r: -r.area)
    tagged = side_labels((exterior, *holes), bbox, sides, projector)
    exterior = dataclasses.replace(exterior, labels=tagged.labels[:len(exterior.xy)])
    start, kept = len(exterior.xy), []
    for h in holes:
        kept.append(dataclasses.replace(h, labels=tagged.labels[start:start + len(h.xy)]))
        start += len(h.xy)
    dom = Domain(exterior, tuple(kept), projector, dropped_bodies=len(parts) - 1,
                 dropped_bodies_area=float(sum(areas) - areas[main]), _all_islands=tuple(kept),
                 tagged=tagged)
    return dom.with_min_island_area(min_island_area)
