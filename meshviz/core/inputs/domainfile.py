"""A sea drawn in a GIS: the domain from a file, its boundary tagged piece by piece.

Users of GIS-based mesh tools (qmesh, SMS, OceanMesh2D's polygons, BlueKenue) prepare the
domain as closed loops that bound the sea: polygons, or lines joined end to end, with an
integer attribute telling coast and open-sea pieces apart (e.g. ``PhysID`` = 1 coast, 100 open
ocean, 101 a river). :func:`load_domain` reads such a file; :meth:`DomainFile.to_domain` turns
it into the :class:`~meshviz.core.geo.sea.Domain` the mesher meshes (instead of the sea the
bathymetry's 0 m isobath bounds), each boundary segment carrying its tag:

- the tag becomes each boundary edge's label, carried into every format
  (:mod:`meshviz.core.geo.segments`): Gmsh physical groups numbered by the tag, UGRID boundary
  segment flags named ``open-<tag>`` / ``coast-<tag>``, one fort.14 / gr3 / 2DM string per
  tagged piece;
- the tags listed as open (``--open-tags``) are the open boundary (required edges, the open
  strings of fort.14 and hgrid.gr3); every other tag is coast.

The largest loop bounds the sea; every other loop must lie inside it and is an island. The
bathymetry must cover the domain (:meth:`DomainFile.check_covered` says where it does not);
inside the domain, where the bathymetry says land or has no data, the depth is floored at
``depth_min`` (:meth:`DomainFile.floored`), so the metric and every written depth are those of
a shallow sea there, and the report counts those nodes.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import shapely

from ..errors import BathymetryError, MeshvizWarning, ReadError
from ..geo.projection import Projector, format_bbox, geodesic_area
from ..geo.sea import Domain, Ring, _oriented
from ..geo.segments import TaggedBoundary
from ..mesh import COAST, OPEN
from .bathymetry import Bathymetry
from .vectorfile import read_vector

__all__ = ["DomainFile", "load_domain", "tag_name"]

#: Tag of every segment when the file has no tag field.
UNTAGGED = COAST
_KM_PER_DEG = 111.32


def tag_name(tag: int, open_tags) -> str:
    """``open-<tag>`` or ``coast-<tag>``: the name a domain file's tag gets in every format."""
    return f"{'open' if int(tag) in open_tags else 'coast'}-{int(tag)}"


@dataclass(frozen=True, eq=False)
class DomainFile:
    """The loops of a domain file, in lon/lat degrees.

    Attributes
    ----------
    exterior : (p, 2) float64
        The loop that bounds the sea, counter-clockwise, first point not repeated.
    exterior_tags : (p,) int64
        Tag of segment i → i+1 of ``exterior``.
    islands : tuple of ((q, 2) float64, (q,) int64)
        The other loops (clockwise) and their segment tags.
    open_tags : frozenset of int
        The tags that are open boundary.
    source : str
        The file.
    tag_field : str or None
        The attribute the tags came from.
    features : int
        Features read.
    joins : tuple of ((lon, lat), km)
        Where line ends were joined within the snapping distance, and how far apart they were.
    """

    exterior: np.ndarray
    exterior_tags: np.ndarray
    islands: tuple
    open_tags: frozenset
    source: str
    tag_field: str | None
    features: int
    #: Line ends joined within the snapping distance: ((lon, lat) degrees, gap km) each.
    joins: tuple = ()

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """(west, east, south, north) of the exterior loop, degrees."""
        lon, lat = self.exterior[:, 0], self.exterior[:, 1]
        return (float(lon.min()), float(lon.max()), float(lat.min()), float(lat.max()))

    @property
    def tags(self) -> list[int]:
        """Every tag of the boundary, ascending."""
        every = np.concatenate([self.exterior_tags, *[t for _, t in self.islands]])
        return sorted(set(int(t) for t in every))

    def polygon(self) -> shapely.Polygon:
        """The sea as a lon/lat polygon."""
        return shapely.Polygon(self.exterior, [ring for ring, _ in self.islands])

    def names(self) -> dict[int, str]:
        return {t: tag_name(t, self.open_tags) for t in self.tags}

    def check_covered(self, bathy: Bathymetry) -> None:
        """BathymetryError, saying where, unless the bathymetry grid covers the domain."""
        w, e, s, n = bathy.bbox
        grid = shapely.box(w, s, e, n)
        outside = shapely.difference(self.polygon(), grid)
        if outside.is_empty or outside.area < 1e-12 * grid.area:
            return
        x0, y0, x1, y1 = outside.bounds
        sides = [name for name, beyond in (("west", x0 < w), ("east", x1 > e),
                                           ("south", y0 < s), ("north", y1 > n)) if beyond]
        raise BathymetryError(
            f"{bathy.source}: the bathymetry (grid {format_bbox(bathy.bbox)}) does not cover "
            f"the domain of {self.source}: {100 * outside.area / self.polygon().area:.1f} % of "
            f"it lies beyond the grid ({', '.join(sides)}), within {format_bbox((x0, x1, y0, y1))}; "
            "give a bathymetry (or a --bbox) that covers it")

    def floored(self, bathy: Bathymetry, depth_min: float) -> tuple[Bathymetry, int]:
        """The bathymetry with its nodes inside the domain that are land (elevation ≥ 0) or
        missing set to ``-depth_min`` (a ``depth_min`` m deep sea), and how many there were.

        The domain says it is sea there; a grid at a few km cannot know a coast drawn to
        metres, nor fill a harbour. Nodes already in the sea keep their depth.
        """
        lon, lat = np.meshgrid(bathy.lon, bathy.lat)
        poly = self.polygon()
        shapely.prepare(poly)
        # nodes within a cell of the domain count: bilinear sampling reaches that far
        cell = float(max(np.median(np.diff(bathy.lon)), np.median(np.diff(bathy.lat))))
        near = shapely.buffer(poly, 1.5 * cell)
        shapely.prepare(near)
        inside = shapely.contains_xy(near, lon.ravel(), lat.ravel()).reshape(lon.shape)
        z = bathy.elevation
        dry = inside & ~(z < 0)  # NaN compares False: missing counts as dry
        if not dry.any():
            return bathy, 0
        out = np.where(dry, -float(depth_min), z)
        return Bathymetry(bathy.lon, bathy.lat, out, bathy.source, bathy.variable), int(dry.sum())

    def to_domain(self, projector: Projector, bathymetry: Bathymetry | None = None) -> Domain:
        """The :class:`~meshviz.core.geo.sea.Domain` of this file in ``projector``'s CRS.

        Segments longer than the ``bathymetry``'s node spacing are split (in lon/lat) before
        projecting, so the projected boundary follows the lon/lat line drawn (a meridian stays
        a meridian), as the isobath's rings do. Tags listed in ``open_tags`` are
        :data:`~meshviz.core.mesh.OPEN`, the others coast.

        Raises
        ------
        ReadError
            The projected loops cross themselves or each other (naming where).
        """
        names = self.names()
        open_tags = self.open_tags
        step = None if bathymetry is None else float(min(np.median(np.diff(bathymetry.lon)),
                                                         np.median(np.diff(bathymetry.lat))))

        def ring(lonlat, tags, ccw: bool) -> Ring:
            lonlat, tags = _densified(lonlat, tags, step)
            x, y = projector.forward(lonlat[:, 0], lonlat[:, 1])
            xy = np.column_stack([x, y])
            kinds = np.where(np.isin(tags, list(open_tags)), OPEN, COAST).astype(np.int8)
            return Ring(lonlat, xy, kinds, geodesic_area(lonlat[:, 0], lonlat[:, 1]),
                        tags.astype(np.int64))

        exterior = ring(self.exterior, self.exterior_tags, True)
        islands = tuple(sorted((ring(r, t, False) for r, t in self.islands),
                               key=lambda r: -r.area))
        poly = shapely.Polygon(exterior.xy, [r.xy for r in islands])
        if not poly.is_valid:
            reason = shapely.is_valid_reason(poly)
            where = _where(reason, projector)
            raise ReadError(f"{self.source}: the domain's loops cross themselves or each other"
                            f"{where} ({reason.split('[')[0].strip()})")
        pieces, labels, kinds = [], [], []
        for r in (exterior, *islands):
            nxt = np.roll(r.xy, -1, axis=0)
            pieces.extend(shapely.linestrings(np.stack([r.xy, nxt], axis=1)))
            labels.append(r.labels)
            kinds.append(r.tags)
        tagged = TaggedBoundary(np.asarray(pieces, dtype=object), np.concatenate(labels),
                                np.concatenate(kinds), names)
        return Domain(exterior, islands, projector, _all_islands=islands, tagged=tagged)


def _at(reason: str) -> str:
    """" at 5.12340°E 56.12340°N" from GEOS's "Self-intersection[x y]" in lon/lat, else ""."""
    try:
        x, y = (float(v) for v in reason[reason.index("[") + 1:reason.index("]")].split()[:2])
    except (ValueError, IndexError):
        return ""
    return f" at {x:.5f}°E {y:.5f}°N"


def _where(reason: str, projector: Projector) -> str:
    """" at 5.1234°E 56.1234°N" from GEOS's "Self-intersection[x y]", else ""."""
    try:
        x, y = (float(v) for v in reason[reason.index("[") + 1:reason.index("]")].split()[:2])
    except (ValueError, IndexError):
        return ""
    lon, lat = projector.inverse(np.array([x]), np.array([y]))
    return f" at {float(lon[0]):.4f}°E {float(lat[0]):.4f}°N"


def _densified(lonlat: np.ndarray, tags: np.ndarray, step: float | None):
    """The ring with points inserted (in lon/lat) so no segment is longer than ``step``°."""
    if not step or step <= 0:
        return lonlat, tags
    nxt = np.roll(lonlat, -1, axis=0)
    length = np.hypot(*(nxt - lonlat).T)
    k = np.maximum(np.ceil(length / step).astype(np.int64), 1)
    if (k == 1).all():
        return lonlat, tags
    t = np.concatenate([np.arange(n) / n for n in k])
    i = np.repeat(np.arange(len(lonlat)), k)
    pts = lonlat[i] + t[:, None] * (nxt[i] - lonlat[i])
    return pts, tags[i]


def default_snap_km(cell, lat: float) -> float:
    """One cell of a bathymetry grid whose nodes are ``cell`` = (dlon, dlat) degrees apart, km:
    the larger of its east–west and north–south spacings at latitude ``lat`` (as
    :func:`meshviz.core.inputs.coastline.default_snap_km`)."""
    dlon, dlat = (abs(float(v)) for v in cell)
    return max(dlon * _KM_PER_DEG * math.cos(math.radians(lat)), dlat * _KM_PER_DEG)


def load_domain(path, *, tag_field: str | None = None, open_tags=(),
                region=None, snap_km: float | None = None, cell=None) -> DomainFile:
    """Read the closed loops of a domain file (see the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        A vector file OGR reads: polygons, or lines that join end to end into closed loops.
    tag_field : str, optional
        The integer attribute that tags each feature (each line, or each polygon's whole
        boundary). Without it every segment is coast (tag 1).
    open_tags : iterable of int
        The tags that are open boundary.
    region : (west, east, south, north), optional
        Degrees; only features there are read (``east`` past 180 across the antimeridian).
    snap_km : float, optional
        Line ends this close (km) to the end of another line are joined (both moved to their
        middle), with one warning listing where: a GIS that drew the lines with a snapping
        tolerance leaves such gaps. Default: one cell of the bathymetry grid (``cell``), else
        0 (ends must meet).
    cell : (dlon, dlat), optional
        Node spacing of the bathymetry grid, degrees, for the default ``snap_km``.

    Raises
    ------
    ReadError
        Missing or unreadable file, no such field, tags that are not integers, geometries
        that are neither polygons nor lines, lines or polygons that cross themselves or each
        other (naming where), line ends farther apart than ``snap_km`` (naming each, with the
        distance to the nearest other end), loops outside the largest one or nested in an
        island.
    """
    open_tags = frozenset(int(t) for t in open_tags)
    if open_tags and tag_field is None:
        raise ReadError("--open-tags needs --tag-field NAME: the attribute the tags are in")
    data = read_vector(path, region, field=tag_field, what="domain")
    if len(data.geoms) == 0:
        raise ReadError(f"{path}: no domain geometry" + (" inside the bbox" if region else ""))
    tags = _tags(data.values, path, tag_field, len(data.geoms))
    kinds = set(shapely.get_type_id(data.geoms).tolist())
    polygon_types = {shapely.GeometryType.POLYGON, shapely.GeometryType.MULTIPOLYGON}
    line_types = {shapely.GeometryType.LINESTRING, shapely.GeometryType.MULTILINESTRING,
                  shapely.GeometryType.LINEARRING}
    joins = ()
    if kinds <= polygon_types:
        loops = _polygon_loops(data.geoms, tags, path)
    elif kinds <= line_types:
        loops, joins = _line_loops(data.geoms, tags, path, snap_km, cell)
    else:
        raise ReadError(f"{path}: a domain is polygons or lines joined into closed loops, got "
                        f"{', '.join(sorted(shapely.GeometryType(t).name for t in kinds))}")
    exterior, islands = _nest(loops, path)
    missing = open_tags - set(int(t) for t in np.concatenate([exterior[1], *[t for _, t in islands]]))
    if missing:
        raise ReadError(f"{path}: --open-tags {', '.join(str(t) for t in sorted(missing))} "
                        f"not found in {tag_field!r} (tags there: "
                        f"{', '.join(str(t) for t in sorted(set(tags.tolist())))})")
    return DomainFile(exterior[0], exterior[1], tuple(islands), open_tags, str(path), tag_field,
                      len(data.geoms), joins)


def _tags(values, path, field, count) -> np.ndarray:
    if field is None:
        return np.full(count, UNTAGGED, np.int64)
    out = []
    for k, v in enumerate(values):
        try:
            f = float(v)
        except (TypeError, ValueError):
            f = math.nan
        if not (math.isfinite(f) and f.is_integer() and f > 0):
            raise ReadError(f"{path}: the tag {field!r} of feature {k + 1} is {v!r}; tags must "
                            "be positive integers")
        out.append(int(f))
    return np.asarray(out, np.int64)


def _polygon_loops(geoms, tags, path) -> list[tuple[np.ndarray, np.ndarray]]:
    """The rings of the union of the polygons; a segment gets the tag of the polygon whose
    boundary it lies on (the nearest)."""
    for k, g in enumerate(geoms):
        reason = shapely.is_valid_reason(g)
        if reason.startswith(("Self-intersection", "Ring Self-intersection")):
            where = _at(reason)
            raise ReadError(f"{path}: the polygon of feature {k + 1} crosses itself{where}: a "
                            "boundary cannot cross itself; fix the file there")
    polys = shapely.make_valid(geoms)
    union = shapely.union_all(polys)
    parts = [g for g in shapely.get_parts(union) if isinstance(g, shapely.Polygon)]
    if not parts:
        raise ReadError(f"{path}: no polygon in the domain file")
    outlines = shapely.boundary(polys)
    tree = shapely.STRtree(outlines)
    loops = []
    for part in parts:
        for r in (part.exterior, *part.interiors):
            xy = np.asarray(r.coords, float)[:-1]
            mid = 0.5 * (xy + np.roll(xy, -1, axis=0))
            _, k = tree.query_nearest(shapely.points(mid), all_matches=False)
            loops.append((xy, tags[k]))
    return loops


def _line_loops(geoms, tags, path, snap_km=None, cell=None):
    """(loops, joins): lines joined end to end into closed loops, each segment with its line's
    tag, and where ends were snapped together.

    Ends meet when they are within 1e-9 of the extent of each other (what a GIS snaps to), or,
    failing that, within ``snap_km`` of one dangling end of another line (:func:`_snapped`).
    Every meeting point must join exactly two line ends. Lines that cross are refused first,
    naming where (the ends they leave would be a wrong diagnosis).
    """
    lines, line_tags = _lines_of(geoms, tags, path)
    _refuse_crossings(lines, path)
    ends = np.array([[xy[0], xy[-1]] for xy in lines]).reshape(-1, 2)
    node = _end_nodes(ends)
    _refuse_forks(node, ends, path)
    if snap_km is None:
        snap_km = 0.0 if cell is None else default_snap_km(cell, float(np.mean(ends[:, 1])))
    joins = _snapped(ends, node, lines, float(snap_km), path)
    _refuse_loose_ends(node, ends, path)
    return _walk_loops(lines, line_tags, node.reshape(-1, 2), path), joins


def _refuse_crossings(lines, path) -> None:
    """ReadError naming where lines cross (a boundary cannot cross itself)."""
    from .coastline import _crossings

    crossings = _crossings(np.array([shapely.LineString(xy) for xy in lines], dtype=object))
    if crossings:
        shown = "; ".join(f"{x:.5f}°E {y:.5f}°N" for x, y in crossings[:5])
        more = f" and {len(crossings) - 5} more places" if len(crossings) > 5 else ""
        raise ReadError(f"{path}: the domain's lines cross at {shown}{more}: a boundary cannot "
                        "cross itself; fix the file there")


def _end_nodes(ends: np.ndarray) -> np.ndarray:
    """(2k,) int: the node of each line end (ends (2k, 2), line i's at 2i and 2i + 1), ends
    within 1e-9 of their extent of each other sharing one (union of the close pairs)."""
    from scipy.spatial import cKDTree

    extent = float(np.ptp(ends, axis=0).max()) or 1.0
    parent = np.arange(len(ends))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in cKDTree(ends).query_pairs(1e-9 * extent):
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[ra] = rb
    return np.array([find(i) for i in range(len(ends))])


def _refuse_loose_ends(node: np.ndarray, ends: np.ndarray, path) -> None:
    """ReadError at the first node that does not join exactly two line ends."""
    degree = np.bincount(node, minlength=len(ends))
    bad = np.flatnonzero((degree != 0) & (degree != 2))
    if len(bad):
        i = int(bad[0])
        x, y = ends[np.flatnonzero(node == i)[0]]
        what = ("a line ends there without meeting another" if degree[i] == 1
                else f"{degree[i]} line ends meet there")
        more = f" (and at {len(bad) - 1} more points)" if len(bad) > 1 else ""
        raise ReadError(f"{path}: the domain's lines do not join end to end into closed loops "
                        f"at {x:.5f}°E {y:.5f}°N: {what}{more}")


def _walk_loops(lines, line_tags, node: np.ndarray, path) -> list[tuple[np.ndarray, np.ndarray]]:
    """The closed loops, (ring (p, 2), segment tags (p,)) each: from each line not yet used,
    on through the other line end at each node (``node`` (k, 2): line k's first and last)."""
    at_node: dict[int, list[tuple[int, int]]] = {}
    for k, (a, b) in enumerate(node):
        at_node.setdefault(int(a), []).append((k, 0))
        at_node.setdefault(int(b), []).append((k, 1))
    used = np.zeros(len(lines), bool)
    loops = []
    for start in range(len(lines)):
        if used[start]:
            continue
        pts, seg_tags = [], []
        k, forward = start, True
        first_node = int(node[start, 0])
        while True:
            used[k] = True
            xy = lines[k] if forward else lines[k][::-1]
            pts.append(xy[:-1])
            seg_tags.append(np.full(len(xy) - 1, line_tags[k]))
            end_node = int(node[k, 1] if forward else node[k, 0])
            if end_node == first_node:
                break
            a, b = at_node[end_node]  # exactly two line ends meet at every node
            arrived = (k, 1 if forward else 0)
            k, side = b if a == arrived else a
            forward = side == 0  # entered at its first point
        xy = np.concatenate(pts)
        if len(xy) < 3:
            raise ReadError(f"{path}: a domain loop at {xy[0, 0]:.5f}°E {xy[0, 1]:.5f}°N has "
                            "fewer than 3 points")
        loops.append((xy, np.concatenate(seg_tags)))
    return loops


def _lines_of(geoms, tags, path) -> tuple[list, list]:
    """The lines' coordinates (repeated points dropped) and each one's tag."""
    lines, line_tags = [], []
    for g, t in zip(geoms, tags):
        for part in shapely.get_parts(g):
            xy = shapely.get_coordinates(part)
            keep = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
            xy = xy[keep]
            if len(xy) >= 2:
                lines.append(xy)
                line_tags.append(int(t))
    if not lines:
        raise ReadError(f"{path}: no line in the domain file")
    return lines, line_tags


def _refuse_forks(node: np.ndarray, ends: np.ndarray, path) -> None:
    """ReadError where three or more line ends meet (a boundary cannot fork)."""
    degree = np.bincount(node, minlength=len(ends))
    forks = np.flatnonzero(degree > 2)
    if len(forks):
        i = int(forks[0])
        x, y = ends[np.flatnonzero(node == i)[0]]
        more = f" (and at {len(forks) - 1} more points)" if len(forks) > 1 else ""
        raise ReadError(f"{path}: the domain's lines do not join end to end into closed loops "
                        f"at {x:.5f}°E {y:.5f}°N: {degree[i]} line ends meet there{more}")


def _km(a, b) -> float:
    """Distance between lon/lat points, km (equirectangular at their middle latitude)."""
    mid = math.radians(0.5 * (a[1] + b[1]))
    return _KM_PER_DEG * math.hypot((b[0] - a[0]) * math.cos(mid), b[1] - a[1])


def _snapped(ends, node, lines, snap_km: float, path) -> tuple:
    """Join the dangling ends (an end no other end meets) in pairs within ``snap_km``, nearest
    first, each once: both ends move to their middle and share one node (``node`` is updated in
    place). ReadError naming every dangling end left, with the nearest other end and the
    distance to it; one warning listing the joins. Returns the joins, ((lon, lat), km) each."""
    counts = np.bincount(node, minlength=len(ends))
    loose = [i for i in range(len(ends)) if counts[node[i]] == 1]
    pairs = sorted((_km(ends[a], ends[b]), a, b) for k, a in enumerate(loose) for b in loose[k + 1:]
                   if a // 2 != b // 2 or len(lines[a // 2]) > 2)
    taken, joins = set(), []
    for km, a, b in pairs:
        if km > snap_km or a in taken or b in taken:
            continue
        taken.update((a, b))
        mid = 0.5 * (ends[a] + ends[b])
        for i in (a, b):
            ends[i] = mid
            lines[i // 2][0 if i % 2 == 0 else -1] = mid
        node[node == node[a]] = node[b]
        joins.append(((float(mid[0]), float(mid[1])), float(km)))
    left = [i for i in loose if i not in taken]
    if left:
        gaps, seen = [], set()
        for i in left:
            others = [j for j in left if j != i]
            j = min(others, key=lambda j: _km(ends[i], ends[j])) if others else None
            key = (i,) if j is None else tuple(sorted((i, j)))
            if key not in seen:
                seen.add(key)
                gaps.append(f"{ends[i][0]:.5f}°E {ends[i][1]:.5f}°N meets no other end" if j is None
                            else f"{_km(ends[i], ends[j]):.3g} km between {ends[i][0]:.5f}°E "
                                 f"{ends[i][1]:.5f}°N and {ends[j][0]:.5f}°E {ends[j][1]:.5f}°N")
        more = f"; and {len(gaps) - 4} more" if len(gaps) > 4 else ""
        raise ReadError(f"{path}: the domain's lines do not join end to end into closed loops: "
                        f"{len(gaps)} gap(s) wider than --domain-snap {snap_km:.3g} km: "
                        f"{'; '.join(gaps[:4])}{more}; give a wider --domain-snap or fix the "
                        "file there")
    if joins:
        shown = "; ".join(f"{km:.3g} km at {x:.5f}°E {y:.5f}°N" for (x, y), km in joins[:10])
        more = f"; and {len(joins) - 10} more" if len(joins) > 10 else ""
        warnings.warn(f"{path}: {len(joins)} gap(s) between line ends joined (within "
                      f"--domain-snap {snap_km:.3g} km): {shown}{more}", MeshvizWarning,
                      stacklevel=4)
    return tuple(joins)


def _nest(loops, path):
    """(exterior (ring, tags) counter-clockwise, islands [(ring, tags)] clockwise)."""
    areas = [abs(shapely.area(shapely.Polygon(xy))) for xy, _ in loops]
    order = np.argsort(areas)[::-1]
    ext_xy, ext_tags = loops[order[0]]
    ext = shapely.Polygon(ext_xy)
    shapely.prepare(ext)
    islands = []
    for i in order[1:]:
        xy, t = loops[i]
        if not ext.contains(shapely.Polygon(xy).representative_point()):
            x, y = xy[0]
            raise ReadError(f"{path}: a loop at {x:.5f}°E {y:.5f}°N lies outside the largest "
                            "one: meshviz meshes one sea (the largest loop, its islands inside)")
        islands.append((xy, t))
    for a in range(len(islands)):
        pa = shapely.Polygon(islands[a][0])
        for b in range(len(islands)):
            if a != b and pa.contains(shapely.Polygon(islands[b][0]).representative_point()):
                x, y = islands[b][0][0]
                raise ReadError(f"{path}: a loop at {x:.5f}°E {y:.5f}°N lies inside an island "
                                "(a lake on an island is not sea)")
    return _orient(ext_xy, ext_tags, True), [_orient(xy, t, False) for xy, t in islands]


def _orient(xy: np.ndarray, tags: np.ndarray, ccw: bool):
    """The ring counter-clockwise (or clockwise), its segment tags following it."""
    if _oriented(xy, ccw) is xy:
        return xy, tags
    # reversed ring r' = r[::-1]: segment j of r' is segment p - 2 - j of r
    return xy[::-1].copy(), np.roll(tags[::-1], -1)
