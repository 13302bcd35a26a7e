"""Prisms from a downward extrusion of the surface triangulation on σ-levels (paper, section 1).

The paper meshes only the surface; its model (SLIM-3D) uses prismatic elements "obtained from a
downwards extrusion of a surface triangulation", with generalised vertical coordinates "mainly
similar to the terrain-following σ-coordinates close to the seabed and at the shelf break". Here
every surface vertex gets a column of ``levels + 1`` nodes at z = −(1 − σ_k) D (σ = 0 at the
seabed, σ = 1 at the surface, the convention of eq. 4), and each surface triangle a column of
``levels`` wedges. Coordinates are true metres (no vertical exaggeration: that is a display
matter). Also: the vertical section of the prisms along a straight line.

Array layout: node ``k · n + i`` is surface vertex ``i`` at level ``k`` (k = 0 at the seabed);
wedge ``k · m + e`` is triangle ``e`` between levels k and k + 1, its six nodes the triangle at
level k then at level k + 1, both counter-clockwise seen from above: the order in which VTK
computes a positive volume for a VTK_WEDGE (checked in tests/core/test_extrude.py; the vtkWedge
docstring's "normal points away from the other face" reads the other way).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import ParameterError, ReadError


@dataclass(frozen=True)
class ExtrudeParams:
    """How the water column is divided.

    Attributes
    ----------
    levels : int
        Number of σ-layers N (prisms per column), 1..200.
    stretch : float
        Refinement towards the seabed θ ≥ 0 (dimensionless): σ_k = sinh(θ k/N) / sinh(θ);
        0 gives uniform layers δσ = 1/N. The layer at the seabed then has
        δσ_bed = sinh(θ/N) / sinh(θ), which eq. (5)'s s must not exceed.
    min_depth : float
        Columns are at least this deep, metres (> 0): the coastline vertices lie on the 0 m
        isobath, where a σ-column would be flat.
    """

    levels: int = 10
    stretch: float = 0.0
    min_depth: float = 1.0

    def __post_init__(self) -> None:
        if isinstance(self.levels, bool) or not isinstance(self.levels, int) or not 1 <= self.levels <= 200:
            raise ParameterError(f"levels must be an integer in 1..200, got {self.levels!r}")
        if isinstance(self.stretch, bool) or not (isinstance(self.stretch, (int, float))
                                                  and math.isfinite(self.stretch) and 0 <= self.stretch <= 20):
            raise ParameterError(f"stretch must be a number in [0, 20], got {self.stretch!r}")
        if isinstance(self.min_depth, bool) or not (isinstance(self.min_depth, (int, float))
                                                    and math.isfinite(self.min_depth) and self.min_depth > 0):
            raise ParameterError(f"min_depth must be a positive number of metres, got {self.min_depth!r}")


def sigma_levels(levels: int, stretch: float = 0.0) -> np.ndarray:
    """(levels + 1,) σ from 0 (seabed) to 1 (surface), increasing; see :class:`ExtrudeParams`."""
    t = np.linspace(0.0, 1.0, levels + 1)
    if stretch <= 0:
        return t
    return np.sinh(stretch * t) / np.sinh(stretch)


@dataclass(frozen=True, eq=False)
class Prisms:
    """The extruded mesh.

    Attributes
    ----------
    points : (n·(N+1), 3) float64
        x, y (metres of the surface mesh's CRS) and z = −(1 − σ) D (metres, up).
    wedges : (m·N, 6) int64
        Node indices, VTK_WEDGE order (module docstring).
    sigma : (N + 1,) float64
        The σ-levels.
    depth : (n,) float64
        Column depth D of each surface vertex (floored at ``min_depth``), metres.
    layer : (m·N,) int32
        σ-layer of each wedge, 0 at the seabed.
    column : (m·N,) int64
        Surface triangle of each wedge.
    thickness : (m·N,) float64
        Mean vertical extent of each wedge (the layer thickness δσ · D over its three
        columns), metres.
    """

    points: np.ndarray
    wedges: np.ndarray
    sigma: np.ndarray
    depth: np.ndarray
    layer: np.ndarray
    column: np.ndarray
    thickness: np.ndarray

    @property
    def n_surface(self) -> int:
        return len(self.depth)

    @property
    def levels(self) -> int:
        return len(self.sigma) - 1


def extrude(points: np.ndarray, triangles: np.ndarray, depth: np.ndarray,
            params: ExtrudeParams | None = None) -> Prisms:
    """Extrude a surface triangulation (points (n, 2) m, triangles (m, 3), depth (n,) m ≥ 0)."""
    p = params or ExtrudeParams()
    pts = np.asarray(points, float)
    tri = np.asarray(triangles, np.int64)
    d = np.asarray(depth, float)
    if pts.ndim != 2 or pts.shape[1] != 2 or tri.ndim != 2 or tri.shape[1] != 3 or d.shape != (len(pts),):
        raise ParameterError(f"extrude needs points (n, 2), triangles (m, 3), depth (n,); got "
                             f"{pts.shape}, {tri.shape}, {d.shape}")
    if len(tri) and (tri.min() < 0 or tri.max() >= len(pts)):
        raise ParameterError("a triangle refers to a vertex that does not exist")
    if not np.isfinite(d).all():
        raise ParameterError("depth must be finite at every vertex")
    n, m, N = len(pts), len(tri), p.levels
    D = np.maximum(d, p.min_depth)
    sigma = sigma_levels(N, p.stretch)
    z = -(1.0 - sigma)[:, None] * D[None, :]  # (N + 1, n)
    xyz = np.empty(((N + 1) * n, 3))
    xyz[:, 0] = np.tile(pts[:, 0], N + 1)
    xyz[:, 1] = np.tile(pts[:, 1], N + 1)
    xyz[:, 2] = z.ravel()
    k = np.repeat(np.arange(N, dtype=np.int64), m)
    t = np.tile(tri, (N, 1))
    wedges = np.concatenate([t + (k * n)[:, None], t + ((k + 1) * n)[:, None]], axis=1)
    dsig = np.diff(sigma)
    thickness = dsig[k] * D[t].mean(axis=1)
    return Prisms(xyz, wedges, sigma, D, k.astype(np.int32), np.tile(np.arange(m), N), thickness)


@dataclass(frozen=True, eq=False)
class Section:
    """The prisms cut by a vertical plane along a segment p0 → p1.

    Attributes
    ----------
    quads : (q, 4, 2) float64
        Each cut wedge as a quadrilateral (s, z): s the distance along the segment from p0
        (metres), z up (metres); corners (s_a, z_top_a), (s_b, z_top_b), (s_b, z_bot_b),
        (s_a, z_bot_a).
    column : (q,) int64
        Surface triangle of each quad.
    layer : (q,) int32
        σ-layer, 0 at the seabed.
    length : float
        |p1 − p0|, metres.
    """

    quads: np.ndarray
    column: np.ndarray
    layer: np.ndarray
    length: float


def section(points: np.ndarray, triangles: np.ndarray, depth: np.ndarray, sigma: np.ndarray,
            p0, p1) -> Section:
    """Cut the σ-columns of ``triangles`` by the vertical plane through the segment p0 → p1.

    Each triangle the segment crosses contributes the part of the segment inside it
    (Cyrus–Beck clipping), along which D varies linearly; layer k is the band between
    z = −(1 − σ_k) D and −(1 − σ_{k+1}) D.
    """
    pts = np.asarray(points, float)
    tri = np.asarray(triangles, np.int64)
    D = np.asarray(depth, float)
    a0, a1 = np.asarray(p0, float), np.asarray(p1, float)
    dvec = a1 - a0
    length = float(np.hypot(*dvec))
    if length == 0:
        raise ParameterError("a section needs two different end points")
    v = pts[tri]  # (m, 3, 2)
    lo, hi = v.min(axis=1), v.max(axis=1)
    blo, bhi = np.minimum(a0, a1), np.maximum(a0, a1)
    cand = np.nonzero((hi[:, 0] >= blo[0]) & (lo[:, 0] <= bhi[0]) & (hi[:, 1] >= blo[1]) & (lo[:, 1] <= bhi[1]))[0]
    v = v[cand]
    area = ((v[:, 1, 0] - v[:, 0, 0]) * (v[:, 2, 1] - v[:, 0, 1])
            - (v[:, 1, 1] - v[:, 0, 1]) * (v[:, 2, 0] - v[:, 0, 0]))
    sgn = np.where(area >= 0, 1.0, -1.0)
    tlo, thi = np.zeros(len(cand)), np.ones(len(cand))
    for i in range(3):
        e = v[:, (i + 1) % 3] - v[:, i]
        nrm = np.stack([-e[:, 1], e[:, 0]], axis=1) * sgn[:, None]  # inward normal
        num = ((a0[None, :] - v[:, i]) * nrm).sum(1)
        den = (dvec[None, :] * nrm).sum(1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -num / den
        tlo = np.where(den > 0, np.maximum(tlo, t), tlo)
        thi = np.where(den < 0, np.minimum(thi, t), thi)
        thi = np.where((den == 0) & (num < 0), -1.0, thi)
    keep = thi > tlo + 1e-12
    cand, v, tlo, thi = cand[keep], v[keep], tlo[keep], thi[keep]
    order = np.argsort(tlo, kind="stable")
    cand, v, tlo, thi = cand[order], v[order], tlo[order], thi[order]

    def depth_at(t):
        q = a0[None, :] + t[:, None] * dvec[None, :]
        return (_barycentric(v, q) * D[tri[cand]]).sum(1)

    da, db = depth_at(tlo), depth_at(thi)
    N = len(sigma) - 1
    sa, sb = tlo * length, thi * length
    k = np.repeat(np.arange(N), len(cand))
    za_top, za_bot = -(1 - sigma[k + 1]) * np.tile(da, N), -(1 - sigma[k]) * np.tile(da, N)
    zb_top, zb_bot = -(1 - sigma[k + 1]) * np.tile(db, N), -(1 - sigma[k]) * np.tile(db, N)
    S_a, S_b = np.tile(sa, N), np.tile(sb, N)
    quads = np.stack([np.stack([S_a, za_top], 1), np.stack([S_b, zb_top], 1),
                      np.stack([S_b, zb_bot], 1), np.stack([S_a, za_bot], 1)], axis=1)
    return Section(quads, np.tile(cand, N), k.astype(np.int32), length)


def _barycentric(v: np.ndarray, q: np.ndarray) -> np.ndarray:
    """(k, 3) barycentric coordinates of points q (k, 2) in triangles v (k, 3, 2)."""
    a, b, c = v[:, 0], v[:, 1], v[:, 2]
    v0, v1, v2 = b - a, c - a, q - a
    d00 = (v0 * v0).sum(1)
    d01 = (v0 * v1).sum(1)
    d11 = (v1 * v1).sum(1)
    d20 = (v2 * v0).sum(1)
    d21 = (v2 * v1).sum(1)
    den = d00 * d11 - d01 * d01
    lb = (d11 * d20 - d01 * d21) / den
    lc = (d00 * d21 - d01 * d20) / den
    return np.stack([1 - lb - lc, lb, lc], axis=1)


def column_hc(triangles: np.ndarray, depth: np.ndarray, depth_min: float) -> np.ndarray:
    """HC_e of eq. (4) at the seabed for each surface triangle, dimensionless (divide by s for
    the HC/s the prism view colours by): :func:`meshviz.core.gauges.hydrostatic.element_hc` on the node
    depths floored at ``depth_min`` (m), as eq. (5) saw them."""
    from .gauges.hydrostatic import element_hc, floored

    return np.asarray(element_hc(np.asarray(triangles), floored(np.asarray(depth, float), depth_min)), float)


def write_prisms(path, prisms: Prisms, hc_over_s: np.ndarray | None = None, crs=None) -> Path:
    """Write ``prisms`` as a VTU of VTK_WEDGE (13) cells, true metres, atomically.

    Point data: ``depth`` (column depth, m) and ``sigma``; cell data: ``layer`` (0 at the
    seabed), ``thickness`` (m), ``column`` (surface triangle) and, when given, ``hc_over_s``
    (HC/s of the column, eq. 4). ``crs`` (the surface mesh's) is kept in the file.
    """
    from .io.vtu import write_vtu

    cell_data = {"layer": prisms.layer, "thickness": prisms.thickness, "column": prisms.column}
    if hc_over_s is not None:
        cell_data["hc_over_s"] = np.tile(np.asarray(hc_over_s, float), prisms.levels)
    attrs = {"depth": {"units": "m"}, "thickness": {"units": "m"}, "sigma": {"units": "1"}}
    return write_vtu(path, prisms.points, {"wedge": prisms.wedges},
                     point_data={"depth": np.tile(prisms.depth, prisms.levels + 1),
                                 "sigma": np.repeat(prisms.sigma, prisms.n_surface)},
                     cell_data=cell_data, attrs=attrs, crs=crs)


@dataclass(frozen=True, eq=False)
class Surface:
    """A surface mesh read back from a file (what :func:`read_surface` returns).

    Attributes
    ----------
    points : (n, 2) float64, metres of ``crs``
    triangles : (m, 3) int64
    lonlat : (n, 2) float64 or None, degrees
    crs : pyproj.CRS or None
    depth : (n,) float64 or None
        The file's per-vertex water depth, metres, when it has one.
    s : float or None
        Eq. (5)'s s of the run that made the mesh (its ``parameters`` attribute), when known.
    depth_min : float or None
        The run's depth floor (m), when known.
    """

    points: np.ndarray
    triangles: np.ndarray
    lonlat: np.ndarray | None
    crs: object
    depth: np.ndarray | None
    s: float | None
    depth_min: float | None = None


def read_surface(path) -> Surface:
    """Read a UGRID-1.0 netCDF surface mesh (as ``meshviz mesh`` writes it).

    The mesh topology is found by ``cf_role = "mesh_topology"``; node coordinates, face
    connectivity (``start_index``, ``_FillValue``), the grid mapping's ``crs_wkt``, node
    longitude / latitude and a node variable named ``*_node_depth`` are read when present.

    Raises
    ------
    ReadError
        Not a netCDF file, no 2-D mesh topology, or not triangles.
    """
    import json

    import netCDF4
    import pyproj

    path = Path(path)
    if not path.is_file():
        raise ReadError(f"mesh file not found: {path}")
    try:
        ds = netCDF4.Dataset(path)
    except OSError as exc:
        raise ReadError(f"{path}: not a netCDF file ({exc.strerror or exc})") from None
    try:
        ds.set_auto_mask(False)
        topo = next((v for v in ds.variables.values()
                     if getattr(v, "cf_role", "") == "mesh_topology"
                     and int(getattr(v, "topology_dimension", 0)) == 2), None)
        if topo is None:
            raise ReadError(f"{path}: no UGRID 2-D mesh topology (cf_role = mesh_topology)")

        def var(name):
            if name not in ds.variables:
                raise ReadError(f"{path}: the mesh names {name!r}, which the file lacks")
            return ds.variables[name]

        xv, yv = _projected_xy(ds, topo, var)
        x, y = np.asarray(xv[:], float), np.asarray(yv[:], float)
        fv = var(topo.face_node_connectivity)
        faces = np.asarray(fv[:], np.int64)
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise ReadError(f"{path}: faces have {faces.shape[-1]} nodes; extrusion needs triangles")
        fill = getattr(fv, "_FillValue", None)
        if fill is not None and (faces == fill).any():
            raise ReadError(f"{path}: some faces are not triangles (fill values)")
        faces = faces - int(getattr(fv, "start_index", 0))
        crs = None
        gm = "projected_crs" if xv.name != topo.node_coordinates.split()[0] else getattr(xv, "grid_mapping", None)
        if gm and gm in ds.variables:
            wkt = getattr(ds.variables[gm], "crs_wkt", None) or getattr(ds.variables[gm], "spatial_ref", None)
            if wkt:
                crs = pyproj.CRS.from_wkt(wkt)
        pre = topo.name
        lon = next((v for v in ds.variables.values() if getattr(v, "standard_name", "") == "longitude"
                    and v.dimensions == xv.dimensions), None)
        lat = next((v for v in ds.variables.values() if getattr(v, "standard_name", "") == "latitude"
                    and v.dimensions == xv.dimensions), None)
        lonlat = None if lon is None or lat is None else np.column_stack([lon[:], lat[:]]).astype(float)
        depth = ds.variables.get(f"{pre}_node_depth")
        depth = None if depth is None else np.asarray(depth[:], float).reshape(-1)
        try:
            metric = dict(json.loads(ds.parameters)["metric"])
        except (AttributeError, KeyError, TypeError, ValueError):
            metric = {}
        s, depth_min = (_number(metric.get(k)) for k in ("s", "depth_min"))
    finally:
        ds.close()
    return Surface(np.column_stack([x, y]), faces, lonlat, crs, depth, s, depth_min)


def _projected_xy(ds, topo, var):
    """The node x / y in metres: the projection coordinates beside lon/lat node coordinates
    (mesh.nc since 0.2, :mod:`meshviz.core.io.ugrid`), else the node coordinates."""
    from meshviz.core.io.ugrid import node_xy

    found = node_xy(ds, topo, ("projection_x_coordinate", "projection_y_coordinate"))
    if found is not None:
        return found
    xname, yname = topo.node_coordinates.split()[:2]
    return var(xname), var(yname)


def _number(v) -> float | None:
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def depth_from_bathymetry(bathy, lonlat: np.ndarray) -> np.ndarray:
    """(n,) water depth D ≥ 0 (metres) at ``lonlat`` (n, 2) degrees, bilinear in ``bathy``
    (a :class:`~meshviz.core.inputs.bathymetry.Bathymetry`); points outside take the nearest edge."""
    from scipy.interpolate import RegularGridInterpolator

    lon = np.clip(lonlat[:, 0], bathy.lon[0], bathy.lon[-1])
    lat = np.clip(lonlat[:, 1], bathy.lat[0], bathy.lat[-1])
    elev = np.nan_to_num(bathy.elevation, nan=0.0)
    f = RegularGridInterpolator((bathy.lat, bathy.lon), elev, method="linear")
    return np.maximum(-f(np.column_stack([lat, lon])), 0.0)
