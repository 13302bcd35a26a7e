"""Coastlines from vector files: land that cuts the sea out of the bathymetry's water.

ETOPO-5's 0 m isobath is a 9 km staircase; GSHHG, OpenStreetMap land polygons or Natural Earth
draw the coast at 0.1–1 km. :func:`load_coastline` reads such a file (Shapefile, GeoPackage,
GeoJSON, GMT multi-segment, anything GDAL's OGR reads, through pyogrio) and returns the land
inside the bbox as one shapely geometry in lon/lat degrees. The sea is then the bathymetry's
water minus that land (:func:`meshviz.core.geo.sea.extract_domain`): where the file has land the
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
  Files as GIS users have them are cut (trimmed to a model's domain, broken at a river mouth):
  line ends inside the bbox are joined, nearest first, to another end or to the bbox edge; a
  gap wider than the snap distance is crossed by the bathymetry's own 0 m isobath
  (:func:`land_from_lines`). Lines that cross one another are refused, naming where.

Coordinates are taken as lon/lat on WGS 84 unless the file says otherwise (then they are
transformed; see :mod:`meshviz.core.inputs.vectorfile`).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity

from ..errors import MeshvizWarning, ParameterError, ReadError
from ..geo.projection import geodesic_area
from .vectorfile import read_vector

__all__ = ["Coastline", "Gap", "load_coastline", "land_from_lines", "default_snap_km",
           "bundled_coastline_path"]

#: Margin added around the grid's bbox before clipping, in grid cells: the land then reaches
#: past every sea edge, so cutting leaves no sliver along the bbox.
_MARGIN_CELLS = 1.0
#: Relative tolerance (of the bbox size) for a line end to count as lying on the bbox edge.
_EDGE_TOL = 1e-7
#: km per degree of latitude (mean Earth radius 6 371.0088 km).
_KM_PER_DEG = 111.19508
#: The isobath of the bathymetry's coast, m (:data:`meshviz.core.geo.sea._ISOBATH`).
_ISOBATH_M = 1e-3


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
    gaps : tuple of Gap
        Line ends inside the bbox and how each was closed (lines only).
    """

    land: shapely.Geometry
    source: str
    kind: str
    features: int
    land_area: float
    gaps: tuple = ()

    @property
    def polygons(self) -> int:
        """Number of separate land polygons."""
        return int(shapely.get_num_geometries(self.land))


def load_coastline(path, bbox, bathymetry=None, snap_km: float | None = None) -> Coastline:
    """Read land polygons or coastline lines from ``path`` and clip them to ``bbox``.

    Parameters
    ----------
    path : str or os.PathLike
        A vector file OGR reads (``.shp``, ``.gpkg``, ``.geojson``, ``.gmt``, ...); the first
        layer is used.
    bbox : (west, east, south, north)
        Degrees; normally the bathymetry grid's bbox (``east`` past 180 for a box across the
        antimeridian: the file's features there are shifted to match).
    bathymetry : Bathymetry, optional
        Needed for coastline *lines*: it decides which side of them is land, and gives the
        coast across the gaps that are too wide to join.
    snap_km : float, optional
        Line ends inside the bbox are joined to the nearest other end (or to the bbox edge)
        when within this distance, km; wider gaps are crossed by the bathymetry's 0 m
        isobath (see :func:`land_from_lines`). Default: one cell of the bathymetry grid
        (:func:`default_snap_km`).

    Returns
    -------
    Coastline

    Raises
    ------
    ReadError
        Missing or unreadable file (checked before pyogrio is needed), no geometry inside the
        bbox, geometries that are neither polygons nor lines, lines without a bathymetry to
        orient them, lines that cross (their positions are named).
    """
    w, e, s, n = (float(v) for v in bbox)
    margin = _margin(bathymetry)
    region = (w - margin, e + margin, s - margin, n + margin)
    data = read_vector(path, region, what="coastline")
    geoms = data.geoms
    if len(geoms) == 0:
        raise ReadError(f"{path}: no coastline inside the bbox")
    types = set(shapely.get_type_id(geoms).tolist())
    polygon_types = {shapely.GeometryType.POLYGON, shapely.GeometryType.MULTIPOLYGON}
    line_types = {shapely.GeometryType.LINESTRING, shapely.GeometryType.MULTILINESTRING,
                  shapely.GeometryType.LINEARRING}
    gaps: tuple = ()
    if types <= polygon_types:
        kind = "polygons"
        box = shapely.box(region[0], region[2], region[1], region[3])
        land = shapely.intersection(shapely.union_all(shapely.make_valid(geoms)), box)
    elif types <= line_types:
        kind = "lines"
        if bathymetry is None:
            raise ReadError(f"{path}: coastline lines need a bathymetry to tell land from water")
        snap = default_snap_km(bathymetry) if snap_km is None else float(snap_km)
        if not (math.isfinite(snap) and snap >= 0):
            raise ParameterError(f"--coast-snap must be a distance ≥ 0 km, got {snap:g}")
        # No margin: a file cut at the bbox itself (``gmt coast -R``) ends its lines there.
        land, gaps = land_from_lines(geoms, (w, e, s, n), bathymetry, str(path), snap,
                                     with_gaps=True)
        _warn_gaps(path, gaps, snap)
    else:
        raise ReadError(f"{path}: geometries must be land polygons or coastline lines, got "
                        f"{', '.join(sorted(shapely.GeometryType(t).name for t in types))}")
    land = _polygons_only(land)
    if land.is_empty:
        raise ReadError(f"{path}: no land inside the bbox")
    area = sum(geodesic_area(*np.asarray(p.exterior.coords)[:-1].T)
               - sum(geodesic_area(*np.asarray(h.coords)[:-1].T) for h in p.interiors)
               for p in shapely.get_parts(land))
    return Coastline(land, str(path), kind, int(len(geoms)), float(area), tuple(gaps))


#: The bundled GSHHG cut (package data), ``--coastline gshhg``.
GSHHG_PACKAGE, GSHHG_NAME = "meshviz.data", "gshhg_h_nw_europe.gmt"


def bundled_coastline_path():
    """Path of the bundled GSHHG 2.3.7 cut of the paper's box (LGPL-3.0-or-later; see
    ``assets/README.md``); ReadError if the installation lacks it."""
    import importlib.resources
    from pathlib import Path

    res = importlib.resources.files(GSHHG_PACKAGE).joinpath(GSHHG_NAME)
    if not res.is_file():
        raise ReadError(f"the bundled coastline {GSHHG_NAME} is missing from the meshviz "
                        f"installation ({res}); reinstall meshviz, or pass --coastline FILE")
    return Path(str(res))


def default_snap_km(bathymetry) -> float:
    """One cell of the bathymetry grid, km: the larger of its east–west and north–south node
    spacings at the grid's middle latitude (9.3 km for ETOPO-5's 5′ at 53°N). A gap narrower
    than a cell cannot be drawn by the grid's own isobath, so it is joined straight."""
    dlon = float(np.median(np.diff(bathymetry.lon)))
    dlat = float(np.median(np.diff(bathymetry.lat)))
    mid = 0.5 * (bathymetry.lat[0] + bathymetry.lat[-1])
    return max(dlon * _KM_PER_DEG * math.cos(math.radians(mid)), dlat * _KM_PER_DEG)


@dataclass(frozen=True)
class Gap:
    """Where a coastline line ended inside the bbox, and how the coast was closed there.

    Attributes
    ----------
    start, end : (lon, lat) degrees
        The line end, and the end (or point of the bbox edge) it was joined to.
    km : float
        Their distance, km.
    how : str
        ``"joined"`` (a straight segment, ``km`` ≤ the snap distance) or ``"isobath"`` (the
        bathymetry's 0 m isobath decides the coast within the circle through both ends).
    """

    start: tuple[float, float]
    end: tuple[float, float]
    km: float
    how: str


def land_from_lines(lines, region, bathymetry, where: str = "coastline",
                    snap_km: float | None = None, with_gaps: bool = False):
    """Land polygons from coastline lines inside ``region`` (west, east, south, north).

    The lines are joined where their ends meet and clipped to the region. Line ends that
    stop inside the region (a shoreline trimmed to a model's domain, cut at a river mouth or
    a fjord) are paired, nearest first, with another such end or with the region's edge: a
    pair within ``snap_km`` (default :func:`default_snap_km`) is joined by a straight
    segment; a wider one too, and then inside the circle through its two ends the land is the
    bathymetry's (its 0 m isobath is the coast across the gap). Closed rings toggle land and
    water inside them (at any nesting depth); open lines, which then all end on the region's
    edge, cut the region into faces of two alternating classes. Which class is land is
    decided by ``bathymetry``: the class whose grid nodes lie more often at or above 0 m.

    Returns
    -------
    shapely geometry, or (geometry, list of :class:`Gap`) with ``with_gaps``

    Raises
    ------
    ReadError
        Lines that cross or overlap one another, naming where (up to five places).
    """
    w, e, s, n = region
    box = shapely.box(w, s, e, n)
    tol = _EDGE_TOL * max(e - w, n - s)
    edge = box.boundary
    snap = default_snap_km(bathymetry) if snap_km is None else float(snap_km)
    pieces = shapely.get_parts(np.asarray(lines))
    merged = shapely.get_parts(shapely.line_merge(shapely.multilinestrings(pieces)))
    parts = shapely.get_parts(shapely.clip_by_rect(merged, w, s, e, n))
    parts = parts[(shapely.get_type_id(parts) == shapely.GeometryType.LINESTRING)
                  & ~shapely.is_empty(parts)]
    # before joining: the noded union joining touching lines would split crossing ones into false ends
    _refuse_crossings(parts, where)
    parts = _joined_where_ends_meet(parts, edge, tol)
    gaps = []
    if len(_dangling_ends(parts, edge, tol)):
        connectors, gaps = _close_gaps(parts, (w, e, s, n), edge, tol, snap)
        parts = _joined_where_ends_meet(np.concatenate([parts, connectors]), edge, tol,
                                        always=True)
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
    land = candidate if _land_fraction(candidate, bathymetry) >= \
        _land_fraction(other, bathymetry) else other
    wide = [g for g in gaps if g.how == "isobath"]
    if wide:
        land = _isobath_across(land, wide, bathymetry)
    return (land, gaps) if with_gaps else land


def _joined_where_ends_meet(parts, edge, tol: float, always: bool = False):
    """Open lines with an end off the edge merged where their ends meet: a plain merge, then,
    where more than two pieces touch at a point, a noded union (the only way to join them)."""
    if always:
        parts = shapely.get_parts(shapely.line_merge(shapely.multilinestrings(parts)))
    closed = shapely.is_closed(parts) & (shapely.get_num_coordinates(parts) >= 4)
    loose = ~closed & ((shapely.distance(shapely.get_point(parts, 0), edge) > tol)
                       | (shapely.distance(shapely.get_point(parts, -1), edge) > tol))
    if loose.any():
        joined = shapely.get_parts(shapely.line_merge(shapely.union_all(parts[loose])))
        parts = np.concatenate([parts[~loose], joined])
    return parts


def _dangling_ends(parts, edge, tol: float) -> list[tuple[int, int]]:
    """(line index, 0 first / -1 last) of every end of an open line that is off the edge."""
    closed = shapely.is_closed(parts) & (shapely.get_num_coordinates(parts) >= 4)
    out = []
    for i in np.flatnonzero(~closed):
        for k in (0, -1):
            if shapely.distance(shapely.get_point(parts[i], k), edge) > tol:
                out.append((int(i), k))
    return out


def _km(a, b) -> float:
    """Distance between lon/lat points ``a`` and ``b``, km (equirectangular at their middle
    latitude: a gap is at most a few cells wide, where this is exact to 0.1 %)."""
    mid = math.radians(0.5 * (a[1] + b[1]))
    return _KM_PER_DEG * math.hypot((b[0] - a[0]) * math.cos(mid), b[1] - a[1])


def _close_gaps(parts, box, edge, tol: float, snap_km: float):
    """Segments closing every dangling end, nearest pairs first, and the :class:`Gap` list.

    Candidates are the pairs of dangling ends and each end with its nearest point of the
    bbox edge; they are taken shortest first, each end once, skipping a segment that would
    cross a line or a segment already taken.
    """
    w, e, s, n = box
    ends = _dangling_ends(parts, edge, tol)
    xy = [tuple(shapely.get_coordinates(shapely.get_point(parts[i], k))[0]) for i, k in ends]
    candidates = []  # (km, a, b or None, b's point)
    for a in range(len(ends)):
        x, y = xy[a]
        foot = min(((x, s), (x, n), (w, y), (e, y)), key=lambda p: _km((x, y), p))
        candidates.append((_km((x, y), foot), a, None, foot))
        for b in range(a + 1, len(ends)):
            candidates.append((_km(xy[a], xy[b]), a, b, xy[b]))
    candidates.sort(key=lambda c: c[0])
    tree = shapely.STRtree(parts)
    taken, connectors, gaps = set(), [], []
    for km, a, b, to in candidates:
        if a in taken or (b is not None and b in taken) or km == 0.0:
            continue  # (ends that meet were merged before)
        seg = shapely.LineString([xy[a], to])
        hits = tree.query(seg, predicate="crosses")
        if len(hits) or any(shapely.crosses(seg, c) for c in connectors):
            continue
        taken.add(a)
        if b is not None:
            taken.add(b)
        connectors.append(seg)
        gaps.append(Gap((float(xy[a][0]), float(xy[a][1])), (float(to[0]), float(to[1])),
                        float(km), "joined" if km <= snap_km else "isobath"))
    return np.array(connectors, dtype=object), gaps


def _isobath_across(land, gaps, bathymetry):
    """``land`` with, inside the circle through the two ends of each gap, the bathymetry's
    own land instead (elevation ≥ +1 mm or missing, as :func:`meshviz.core.geo.sea.
    extract_domain` counts it): the coast across the gap is the grid's 0 m isobath."""
    import contourpy

    cell = default_snap_km(bathymetry)
    zones = []
    for g in gaps:
        mid = (0.5 * (g.start[0] + g.end[0]), 0.5 * (g.start[1] + g.end[1]))
        radius = (0.5 * g.km + cell) / _KM_PER_DEG  # degrees of latitude
        disc = shapely.Point(mid).buffer(radius, 32)
        zones.append(shapely.affinity.scale(disc, 1.0 / math.cos(math.radians(mid[1])), 1.0,
                                            origin=mid))
    zone = shapely.union_all(zones)
    x0, y0, x1, y1 = zone.bounds
    lon, lat = bathymetry.lon, bathymetry.lat
    i = slice(max(int(np.searchsorted(lon, x0)) - 1, 0), int(np.searchsorted(lon, x1)) + 1)
    j = slice(max(int(np.searchsorted(lat, y0)) - 1, 0), int(np.searchsorted(lat, y1)) + 1)
    z = bathymetry.elevation[j, i]
    if z.shape[0] < 2 or z.shape[1] < 2:
        return land
    z = np.where(np.isfinite(z), z, 1.0)
    gen = contourpy.contour_generator(lon[i], lat[j], z, name="serial",
                                      fill_type=contourpy.FillType.OuterOffset)
    polys, offsets = gen.filled(_ISOBATH_M, 1e30)
    grid_land = shapely.union_all([shapely.make_valid(shapely.Polygon(
        p[o[0]:o[1]], [p[a:b] for a, b in zip(o[1:-1], o[2:])])) for p, o in zip(polys, offsets)]
        or [shapely.Polygon()])
    inside = shapely.intersection(_polygons_only(grid_land), zone)
    return shapely.union(shapely.difference(land, zone), inside)


def _warn_gaps(path, gaps, snap_km: float) -> None:
    """One warning for every gap closed, with where (at most ten places each kind)."""
    if not gaps:
        return

    def places(items):
        text = "; ".join(f"{g.km:.1f} km at {g.start[0]:.4f}°E {g.start[1]:.4f}°N" for g in items[:10])
        return text + (f"; and {len(items) - 10} more" if len(items) > 10 else "")

    joined = [g for g in gaps if g.how == "joined"]
    wide = [g for g in gaps if g.how == "isobath"]
    parts = []
    if joined:
        parts.append(f"{len(joined)} joined straight (within --coast-snap {snap_km:.3g} km): "
                     + places(joined))
    if wide:
        parts.append(f"{len(wide)} wider, crossed by the bathymetry's 0 m isobath: "
                     + places(wide))
    warnings.warn(f"{path}: {len(gaps)} coastline line end(s) inside the bbox closed: "
                  + "; ".join(parts), MeshvizWarning, stacklevel=3)


def _refuse_crossings(parts, where: str) -> None:
    """ReadError naming up to five places where coastline lines cross or overlap (a coast
    cannot cross itself, and land and water could not be told apart there). Lines that only
    touch are accepted."""
    if len(parts) == 0 or shapely.is_simple(shapely.multilinestrings(parts)):
        return  # one noding pass of GEOS: no line meets another except at their ends
    points = _crossings(parts)
    if not points:
        return
    where_text = "; ".join(f"{x:.4f}°E {y:.4f}°N" for x, y in points[:5])
    more = f" and {len(points) - 5} more places" if len(points) > 5 else ""
    raise ReadError(f"{where}: coastline lines cross or overlap at {where_text}{more}: a coast "
                    "cannot cross itself; fix the file there")


def _crossings(parts) -> list[tuple[float, float]]:
    """Points where two segments of the lines cross or overlap (neighbouring segments of one
    line excepted), sorted west to east."""
    xy = [shapely.get_coordinates(p) for p in parts]
    line = np.concatenate([np.full(len(c) - 1, k) for k, c in enumerate(xy)])
    index = np.concatenate([np.arange(len(c) - 1) for c in xy])
    last = np.array([len(c) - 2 for c in xy])[line]
    ring = shapely.is_closed(parts)[line]
    segs = shapely.linestrings(np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in xy]))
    i, j = shapely.STRtree(segs).query(segs, predicate="intersects")
    keep = i < j
    i, j = i[keep], j[keep]
    wrap = ring[i] & (((index[i] == 0) & (index[j] == last[j]))
                      | ((index[j] == 0) & (index[i] == last[i])))
    near = (line[i] == line[j]) & ((np.abs(index[i] - index[j]) == 1) | wrap)
    i, j = i[~near], j[~near]
    hit = shapely.crosses(segs[i], segs[j]) | shapely.overlaps(segs[i], segs[j])
    points = {tuple(float(v) for v in shapely.get_coordinates(shapely.point_on_surface(
        shapely.intersection(segs[a], segs[b])))[0]) for a, b in zip(i[hit], j[hit])}
    return sorted(points)


def _ends_on_edge(line, box, tol: float, where: str):
    """``line`` with its two ends put exactly on the bbox edge they lie within ``tol`` of
    (so that noding joins them); ReadError if an end is inside the bbox (after the gaps
    were closed this only happens when no gap could be closed without crossing a line)."""
    w, e, s, n = box
    xy = shapely.get_coordinates(line)
    for i in (0, -1):
        x, y = xy[i]
        hits = [(abs(x - w), 0, w), (abs(x - e), 0, e), (abs(y - s), 1, s), (abs(y - n), 1, n)]
        gap, axis, value = min(hits)
        if gap > tol:
            raise ReadError(f"{where}: a coastline line ends inside the bbox at {x:.5f}°E "
                            f"{y:.5f}°N, and every way of closing it crosses another line")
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


def _polygons_only(g) -> shapely.Geometry:
    if shapely.get_type_id(g) in (shapely.GeometryType.POLYGON,
                                  shapely.GeometryType.MULTIPOLYGON) and g.is_valid:
        return g
    parts = shapely.get_parts(shapely.get_parts(shapely.make_valid(g)))
    polys = [p for p in parts if shapely.get_type_id(p) == shapely.GeometryType.POLYGON
             and not p.is_empty]
    return shapely.union_all(polys) if polys else shapely.Polygon()
