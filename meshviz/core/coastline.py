"""Coastlines from vector files: land that cuts the sea out of the bathymetry's water.

ETOPO-5's 0 m isobath is a 9 km staircase; GSHHG, OpenStreetMap land polygons or Natural Earth
draw the coast at 0.1–1 km. :func:`load_coastline` reads such a file (Shapefile, GeoPackage,
GeoJSON, GMT multi-segment, anything GDAL's OGR reads, through pyogrio) and returns the land
inside the bbox as one shapely geometry in lon/lat degrees. The sea is then the bathymetry's
water minus that land (:func:`meshviz.core.domain.extract_domain`): where the file has land the
sea stops at the file's coast; where the file has water but the grid has land (narrow fjords,
estuaries finer than the grid) the sea is not extended, because the grid holds no depth there.

The file may hold:

- **land polygons** (OSM land polygons, Natural Earth land, GSHHG polygons): their union is the
  land;
- **coastline lines** (GSHHG shorelines from ``gmt coast -M -W``, OSM coastlines, Natural Earth
  coastline): lines are joined where their ends meet, clipped to the bbox, and the bbox is cut
  into faces by them. Crossing a coastline always changes land to water, so the faces are
  coloured in two classes; which class is land is decided by the bathymetry (the class whose
  grid nodes are more often above sea level). Closed rings (islands) toggle what they enclose.

Coordinates are taken as lon/lat on WGS 84 unless the file says otherwise (then they are
transformed).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyproj
import shapely

from .errors import ReadError, one_line
from .projection import geodesic_area

__all__ = ["Coastline", "load_coastline", "land_from_lines"]

#: Margin added around the grid's bbox before clipping, in grid cells: the land then reaches
#: past every sea edge, so cutting leaves no sliver along the bbox.
_MARGIN_CELLS = 1.0
#: Relative tolerance (of the bbox size) for a line end to count as lying on the bbox edge.
_EDGE_TOL = 1e-7


@dataclass(frozen=True, eq=False)
class Coastline:
    """Land from a coastline file, clipped to the bbox.

    Attributes
    ----------
    land : shapely geometry
        Land polygons in lon/lat degrees (WGS 84), valid, clipped to the bbox plus a margin.
    source : str
        The file.
    kind : str
        ``"polygons"`` or ``"lines"``: what the file held.
    features : int
        Features read inside the bbox.
    land_area : float
        True area of ``land``, m².
    """

    land: shapely.Geometry
    source: str
    kind: str
    features: int
    land_area: float

    @property
    def polygons(self) -> int:
        """Number of separate land polygons."""
        return int(shapely.get_num_geometries(self.land))


def load_coastline(path, bbox, bathymetry=None) -> Coastline:
    """Read land polygons or coastline lines from ``path`` and clip them to ``bbox``.

    Parameters
    ----------
    path : str or os.PathLike
        A vector file OGR reads (``.shp``, ``.gpkg``, ``.geojson``, ``.gmt``, ...); the first
        layer is used.
    bbox : (west, east, south, north)
        Degrees; normally the bathymetry grid's bbox.
    bathymetry : Bathymetry, optional
        Needed for coastline *lines*: it decides which side of them is land.

    Returns
    -------
    Coastline

    Raises
    ------
    ReadError
        Missing or unreadable file, no geometry inside the bbox, geometries that are neither
        polygons nor lines, lines without a bathymetry to orient them, or lines that end
        inside the bbox (the file does not cover it, or its pieces are not joined).
    """
    try:
        import pyogrio  # only needed here: keep it out of `import meshviz.core`
    except ImportError:
        raise ReadError("reading a coastline file needs pyogrio: pip install "
                        "'meshviz[coastline]'") from None
    path = Path(path)
    if not path.exists():
        raise ReadError(f"coastline file not found: {path}")
    w, e, s, n = (float(v) for v in bbox)
    margin = _margin(bathymetry)
    region = (w - margin, e + margin, s - margin, n + margin)
    try:
        crs = pyogrio.read_info(os.fspath(path)).get("crs")
        # The bbox filter is in the layer's CRS: only filter files in lon/lat (or none).
        lonlat = not crs or pyproj.CRS.from_user_input(crs).is_geographic
        meta, _, wkb, _ = pyogrio.raw.read(
            os.fspath(path), read_geometry=True,
            bbox=(region[0], region[2], region[1], region[3]) if lonlat else None)
    except Exception as exc:  # pyogrio / GDAL / pyproj raise their own error types
        raise ReadError(f"{path}: not a readable vector file ({one_line(exc)})") from None
    geoms = shapely.from_wkb([g for g in wkb if g is not None])
    geoms = geoms[~shapely.is_empty(geoms)]
    if len(geoms) == 0:
        raise ReadError(f"{path}: no coastline inside the bbox")
    geoms = _to_lonlat(geoms, meta.get("crs"), path)
    types = set(shapely.get_type_id(geoms).tolist())
    polygon_types = {shapely.GeometryType.POLYGON, shapely.GeometryType.MULTIPOLYGON}
    line_types = {shapely.GeometryType.LINESTRING, shapely.GeometryType.MULTILINESTRING,
                  shapely.GeometryType.LINEARRING}
    if types <= polygon_types:
        kind = "polygons"
        box = shapely.box(region[0], region[2], region[1], region[3])
        land = shapely.intersection(shapely.union_all(shapely.make_valid(geoms)), box)
    elif types <= line_types:
        kind = "lines"
        if bathymetry is None:
            raise ReadError(f"{path}: coastline lines need a bathymetry to tell land from water")
        # No margin: a file cut at the bbox itself (``gmt coast -R``) ends its lines there.
        land = land_from_lines(geoms, (w, e, s, n), bathymetry, str(path))
    else:
        raise ReadError(f"{path}: geometries must be land polygons or coastline lines, got "
                        f"{', '.join(sorted(shapely.GeometryType(t).name for t in types))}")
    land = _polygons_only(land)
    if land.is_empty:
        raise ReadError(f"{path}: no land inside the bbox")
    area = sum(geodesic_area(*np.asarray(p.exterior.coords)[:-1].T)
               - sum(geodesic_area(*np.asarray(h.coords)[:-1].T) for h in p.interiors)
               for p in shapely.get_parts(land))
    return Coastline(land, str(path), kind, int(len(geoms)), float(area))


def land_from_lines(lines, region, bathymetry, where: str = "coastline") -> shapely.Geometry:
    """Land polygons from coastline lines inside ``region`` (west, east, south, north).

    The lines are joined where their ends meet and clipped to the region. Closed rings toggle
    land and water inside them (at any nesting depth); open lines, which must end on the
    region's edge, cut the region into faces of two alternating classes. Which class is land is
    decided by ``bathymetry``: the class whose grid nodes lie more often at or above 0 m.
    """
    w, e, s, n = region
    box = shapely.box(w, s, e, n)
    tol = _EDGE_TOL * max(e - w, n - s)
    edge = box.boundary
    pieces = shapely.get_parts(np.asarray(lines))
    merged = shapely.get_parts(shapely.line_merge(shapely.multilinestrings(pieces)))
    parts = shapely.get_parts(shapely.clip_by_rect(merged, w, s, e, n))
    parts = parts[(shapely.get_type_id(parts) == shapely.GeometryType.LINESTRING)
                  & ~shapely.is_empty(parts)]
    closed = shapely.is_closed(parts) & (shapely.get_num_coordinates(parts) >= 4)
    loose = ~closed & ((shapely.distance(shapely.get_point(parts, 0), edge) > tol)
                       | (shapely.distance(shapely.get_point(parts, -1), edge) > tol))
    if loose.any():
        # Ends that meet where more than two pieces touch: only a noded union joins them.
        joined = shapely.get_parts(shapely.line_merge(shapely.union_all(parts[loose])))
        parts = np.concatenate([parts[~loose], joined])
        closed = shapely.is_closed(parts) & (shapely.get_num_coordinates(parts) >= 4)
    rings, opens = parts[closed], parts[~closed]
    opens = np.array([_ends_on_edge(line, (w, e, s, n), tol, where) for line in opens],
                     dtype=object)
    # Faces of the region cut by the open lines, in two classes.
    if len(opens):
        faces = shapely.get_parts(shapely.polygonize([shapely.union_all([*opens, edge])]))
        cls = _two_colours(faces, opens, tol, where)
        side = shapely.union_all(faces[cls == 0])
    else:
        side = box
    # Closed rings toggle: parity of the number of rings around a point.
    candidate = shapely.symmetric_difference(side, _parity(rings))
    other = shapely.difference(box, candidate)
    return candidate if _land_fraction(candidate, bathymetry) >= \
        _land_fraction(other, bathymetry) else other


def _ends_on_edge(line, box, tol: float, where: str):
    """``line`` with its two ends put exactly on the bbox edge they lie within ``tol`` of
    (so that noding joins them); ReadError if an end is inside the bbox."""
    w, e, s, n = box
    xy = shapely.get_coordinates(line)
    for i in (0, -1):
        x, y = xy[i]
        hits = [(abs(x - w), 0, w), (abs(x - e), 0, e), (abs(y - s), 1, s), (abs(y - n), 1, n)]
        gap, axis, value = min(hits)
        if gap > tol:
            raise ReadError(f"{where}: a coastline line ends inside the bbox at {x:.5f}°E "
                            f"{y:.5f}°N: the file does not cover the bbox, or its pieces are "
                            "not joined")
        xy[i, axis] = value
    return shapely.LineString(xy)


def _two_colours(faces, opens, tol: float, where: str) -> np.ndarray:
    """Colour faces 0/1 so that the two faces beside each open line differ.

    The faces beside a line are found just left and right of its middle segment (away from
    the bbox edge, where its ends lie).
    """
    tree = shapely.STRtree(faces)
    pairs = []
    for line in opens:
        xy = shapely.get_coordinates(line)
        k = (len(xy) - 1) // 2
        a, b = xy[k], xy[k + 1]
        mid, d = 0.5 * (a + b), b - a
        normal = np.array([-d[1], d[0]]) / max(np.hypot(*d), 1e-300)
        step = min(10 * tol, 0.25 * np.hypot(*d))
        sides = []
        for p in (mid + step * normal, mid - step * normal):
            hit = tree.query(shapely.Point(p), predicate="within")
            sides.append(int(hit[0]) if len(hit) else -1)
        if min(sides) < 0 or sides[0] == sides[1]:
            raise ReadError(f"{where}: the coastline lines do not separate land from water "
                            f"near {mid[0]:.5f}°E {mid[1]:.5f}°N (lines cross or overlap)")
        pairs.append(sides)
    colour = np.full(len(faces), -1)
    neighbours: dict[int, list[int]] = {}
    for i, j in pairs:
        neighbours.setdefault(i, []).append(j)
        neighbours.setdefault(j, []).append(i)
    for start in range(len(faces)):
        if colour[start] >= 0:
            continue
        colour[start] = 0
        stack = [start]
        while stack:
            i = stack.pop()
            for j in neighbours.get(i, []):
                if colour[j] < 0:
                    colour[j] = 1 - colour[i]
                    stack.append(j)
                elif colour[j] == colour[i]:
                    raise ReadError(f"{where}: the coastline lines do not separate land from "
                                    "water consistently (lines cross or overlap)")
    return colour


def _parity(rings) -> shapely.Geometry:
    """Points inside an odd number of the closed rings: (D0 − D1) ∪ (D2 − D3) ∪ ..., Dk the
    rings nested k deep (rings of one depth are disjoint in a coastline)."""
    if len(rings) == 0:
        return shapely.Polygon()
    polys = shapely.polygons(shapely.linearrings(shapely.get_coordinates(rings),
                                                 indices=_ring_index(rings)))
    polys = np.where(shapely.is_valid(polys), polys, shapely.make_valid(polys))
    tree = shapely.STRtree(polys)
    inside = shapely.point_on_surface(polys)
    depth = np.zeros(len(polys), np.int64)
    hits = tree.query(inside, predicate="within")  # (2, k): [point index, polygon index]
    np.add.at(depth, hits[0][hits[0] != hits[1]], 1)

    def level(k: int):
        return _disjoint_union(polys[depth == k])

    out = shapely.Polygon()
    for d in range(0, int(depth.max()) + 1, 2):
        layer = shapely.difference(level(d), level(d + 1)) if (depth == d + 1).any() else level(d)
        out = layer if out.is_empty else shapely.union(out, layer)
    return out


def _ring_index(rings) -> np.ndarray:
    return np.repeat(np.arange(len(rings)), shapely.get_num_coordinates(rings))


def _disjoint_union(polys) -> shapely.Geometry:
    """Union of polygons that should not overlap: a MultiPolygon if valid, else union_all."""
    if len(polys) == 0:
        return shapely.Polygon()
    try:
        multi = shapely.multipolygons(polys)
    except (TypeError, shapely.errors.GEOSException):  # a ring made valid into several parts
        multi = None
    return multi if multi is not None and multi.is_valid else \
        shapely.union_all(shapely.make_valid(polys))


def _land_fraction(geom, bathymetry) -> float:
    """Fraction of the bathymetry's grid nodes inside ``geom`` that are at or above 0 m."""
    if geom.is_empty:
        return -1.0
    lon, lat = np.meshgrid(bathymetry.lon, bathymetry.lat)
    shapely.prepare(geom)
    inside = shapely.contains_xy(geom, lon.ravel(), lat.ravel())
    if not inside.any():
        return -1.0
    z = bathymetry.elevation.ravel()[inside]
    z = z[np.isfinite(z)]
    return float(np.mean(z >= 0)) if z.size else -1.0


def _margin(bathymetry) -> float:
    if bathymetry is None:
        return 0.0
    return _MARGIN_CELLS * float(max(np.median(np.diff(bathymetry.lon)),
                                     np.median(np.diff(bathymetry.lat))))


def _to_lonlat(geoms, crs_text, path):
    """Geometries in lon/lat degrees: transformed when the file declares another CRS."""
    if not crs_text:
        return geoms
    try:
        crs = pyproj.CRS.from_user_input(crs_text)
    except pyproj.exceptions.CRSError:
        return geoms
    if crs.is_geographic and crs.equals(pyproj.CRS.from_epsg(4326), ignore_axis_order=True):
        return geoms
    t = pyproj.Transformer.from_crs(crs, 4326, always_xy=True)
    return shapely.transform(geoms, lambda xy: np.column_stack(t.transform(xy[:, 0], xy[:, 1])))


def _polygons_only(g) -> shapely.Geometry:
    if shapely.get_type_id(g) in (shapely.GeometryType.POLYGON,
                                  shapely.GeometryType.MULTIPOLYGON) and g.is_valid:
        return g
    parts = shapely.get_parts(shapely.get_parts(shapely.make_valid(g)))
    polys = [p for p in parts if shapely.get_type_id(p) == shapely.GeometryType.POLYGON
             and not p.is_empty]
    return shapely.union_all(polys) if polys else shapely.Polygon()
