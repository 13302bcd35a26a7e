"""Measures written apart from meshviz, for tests that must not check a bound with the code that
enforces it (PREAMBLE: "a function that enforces a bound must not be the one that measures it").

- :func:`coast_deviation`: the Hausdorff bound of the coast, with shapely distances and line
  positions, not :mod:`meshviz.core.meshing.isobath`; :func:`moved_off_hausdorff`: where a coast
  vertex was moved off the isobath, shapely's Hausdorff distance between the coast and the
  isobath near it.
- :func:`true_element_sizes`: each element's realised h∥, h⊥ in true metres from pyproj's
  geodesics and a singular value decomposition, not :mod:`meshviz.core.gauges.anisotropy`'s implied
  metric and Jacobian.
- :func:`read_ugrid`: a mesh.nc read with bare netCDF4, honouring each array's ``start_index``.
"""

from __future__ import annotations

import netCDF4
import numpy as np
import pyproj
import shapely
import shapely.ops

GEOD = pyproj.Geod(ellps="WGS84")
COAST, OPEN = 1, 2  # the UGRID flag values the docs give (docs/formats.md)


def coast_deviation(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, rings: list[np.ndarray],
                    on_tol: float = 1e-3) -> tuple[np.ndarray, int]:
    """Per coast edge, the largest distance from a vertex of the isobath it spans to its chord,
    and of either end from the isobath, divided by the chord's length; and how many coast
    vertices are not on any isobath ring.

    Parameters
    ----------
    points : (n, 2) projected metres; edges : (k, 2); tags : (k,) COAST = 1
    rings : list of (p, 2) closed isobath rings (first point not repeated), projected metres
    on_tol : float
        A vertex is on a ring when within this many metres of it.

    The span of a chord is the shorter of the two arcs of its ring between its ends' nearest
    points (shapely's projections). An edge whose ends lie nearest to two different rings is
    given inf: it is not measured, and so cannot pass.
    """
    lines = [shapely.LinearRing(r) for r in rings]
    coast = edges[np.asarray(tags) == COAST]
    ends = shapely.points(points[coast.ravel()])
    dist = np.stack([shapely.distance(ends, ln) for ln in lines])  # (rings, 2k)
    ring_of = dist.argmin(axis=0).reshape(-1, 2)
    near = dist.min(axis=0).reshape(-1, 2)
    out = np.full(len(coast), np.inf)
    cum = []
    for r in rings:
        closed = np.vstack([r, r[:1]])
        cum.append(np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(closed, axis=0).T))]))
    for k in np.flatnonzero(ring_of[:, 0] == ring_of[:, 1]):
        r = ring_of[k, 0]
        ring, c, total = rings[r], cum[r][:-1], cum[r][-1]
        a, b = points[coast[k, 0]], points[coast[k, 1]]
        length = np.hypot(*(b - a))
        out[k] = near[k].max() / length
        pa = shapely.line_locate_point(lines[r], shapely.Point(a))
        pb = shapely.line_locate_point(lines[r], shapely.Point(b))
        lo, hi = min(pa, pb), max(pa, pb)
        inner = (c > lo) & (c < hi) if hi - lo <= total - (hi - lo) else (c > hi) | (c < lo)
        if inner.any():
            d = shapely.distance(shapely.points(ring[inner]), shapely.LineString([a, b]))
            out[k] = max(out[k], d.max() / length)
    return out, int(len(np.unique(coast[near >= on_tol])))


def moved_off_hausdorff(points: np.ndarray, edges: np.ndarray, tags: np.ndarray, rings: list[np.ndarray],
                        on_tol: float = 1e-3) -> np.ndarray:
    """For each coast vertex v off the isobath, with coast neighbours t and o: the symmetric
    Hausdorff distance (shapely's, each segment densified 50-fold) between the coast
    t → v → o and the isobath between t's and o's nearest points (the arc of their ring that
    holds v's nearest point), divided by the longer of the two edges, (q,). A second method for
    the bound of a coast moved off the isobath: whole curves compared, not chords against the
    vertices they span."""
    lines = [shapely.LineString(np.vstack([r, r[:1]])) for r in rings]
    coast = edges[np.asarray(tags) == COAST]
    nbr: dict[int, list[int]] = {}
    for a, b in coast.tolist():
        nbr.setdefault(a, []).append(b)
        nbr.setdefault(b, []).append(a)
    verts = np.array(sorted(nbr))
    dist = np.stack([shapely.distance(shapely.points(points[verts]), ln) for ln in lines]).min(axis=0)
    out = []
    for v in verts[dist >= on_tol].tolist():
        t, o = nbr[v]
        pts = points[[t, v, o]]
        r = int(np.argmin([ln.distance(shapely.Point(pts[1])) for ln in lines]))
        line, total = lines[r], lines[r].length
        d0, dv, d1 = (line.project(shapely.Point(p)) for p in pts)
        lo, hi = min(d0, d1), max(d0, d1)
        if lo <= dv <= hi:
            arc = shapely.ops.substring(line, lo, hi)
        else:  # the way round through v passes the ring's start
            a, b = shapely.ops.substring(line, hi, total), shapely.ops.substring(line, 0.0, lo)
            arc = shapely.LineString(np.vstack([np.asarray(a.coords), np.asarray(b.coords)]))
        edge = np.hypot(*np.diff(pts, axis=0).T)
        h = shapely.hausdorff_distance(shapely.LineString(pts), arc, densify=0.02)
        out.append(h / edge.max())
    return np.array(out)


def true_element_sizes(lonlat: np.ndarray, triangles: np.ndarray):
    """Realised (h_long, h_short) per element, true metres: the singular values of the affine map
    from the unit equilateral triangle onto the element laid out in a local azimuthal
    equidistant frame about its centroid (pyproj geodesics); (m,) each.

    The unit equilateral triangle has unit edges in the identity, so the element has unit edges
    in the metric A⁻ᵀA⁻¹ of that map A, whose axes are A's singular values.
    """
    ll = lonlat[triangles]  # (m, 3, 2)
    c = ll.mean(axis=1)
    xy = np.empty(ll.shape)
    for i in range(3):
        az, _, dist = GEOD.inv(c[:, 0], c[:, 1], ll[:, i, 0], ll[:, i, 1])
        xy[:, i, 0] = dist * np.sin(np.radians(az))
        xy[:, i, 1] = dist * np.cos(np.radians(az))
    F = np.stack([xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]], axis=-1)  # columns: two edges
    ref_inv = np.linalg.inv(np.array([[1.0, 0.5], [0.0, np.sqrt(3) / 2]]))
    s = np.linalg.svd(F @ ref_inv, compute_uv=False)
    return s[:, 0], s[:, 1]


def read_ugrid(path) -> dict:
    """points (n, 2), lonlat (n, 2), triangles (m, 3), boundary edges (k, 2) 0-based and tags (k,)
    of a UGRID file, each connectivity shifted by its own ``start_index`` (0 when absent)."""
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)
        topo = next(v for v in ds.variables.values() if getattr(v, "cf_role", "") == "mesh_topology")

        def conn(attr):
            v = ds.variables[getattr(topo, attr)]
            return np.asarray(v[:], np.int64) - int(getattr(v, "start_index", 0))

        x, y = ds.variables["mesh_node_x"][:], ds.variables["mesh_node_y"][:]
        lon = ds.variables["mesh_node_lon"][:]
        lat = ds.variables["mesh_node_lat"][:]
        boundary = conn("boundary_node_connectivity")
        # the tags are data on the edges (UGRID has no location "boundary")
        at = {tuple(e): i for i, e in enumerate(conn("edge_node_connectivity").tolist())}
        tag = np.asarray(ds.variables["mesh_edge_boundary_tag"][:])
        tags = tag[[at[tuple(sorted(e))] for e in boundary.tolist()]]
        return {"points": np.column_stack([x, y]), "lonlat": np.column_stack([lon, lat]),
                "triangles": conn("face_node_connectivity"), "boundary": boundary, "tags": tags}
