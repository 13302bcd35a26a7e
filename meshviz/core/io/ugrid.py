"""UGRID-1.0 / CF-1.8 netCDF-4 mesh files (``mesh.nc``).

Layout (``n`` vertices, ``m`` triangles, ``e`` edges, ``k`` boundary edges)::

    dimensions: node = n, face = m, edge = e, boundary = k, two = 2, three = 3 (+ other widths)
    int   mesh                          cf_role = "mesh_topology", topology_dimension = 2,
                                        node_coordinates = "mesh_node_lon mesh_node_lat"
    int   crs                           WGS 84 (EPSG:4326): the CRS of the node coordinates
    int   projected_crs                 the mesh's own CRS (e.g. EPSG:32630): that of x / y
    f8    mesh_node_lon(node)           longitude, degrees_east (the UGRID node coordinates)
    f8    mesh_node_lat(node)           latitude, degrees_north
    f8    mesh_node_x(node)             projection_x_coordinate, m of projected_crs
    f8    mesh_node_y(node)             projection_y_coordinate, m of projected_crs
    i4    mesh_face_nodes(face, three)  face_node_connectivity, start_index = 0, counter-clockwise
    i4    mesh_edge_nodes(edge, two)    edge_node_connectivity: every edge, sorted
    i4    mesh_boundary_nodes(boundary, two)  boundary_node_connectivity, the boundary edges
    i1    mesh_edge_boundary_tag(edge)  0 interior, 1 coast, 2 open (flag_values, flag_meanings)
    i4    mesh_edge_boundary_segment(edge)  0 interior, else the segment of the boundary edge:
                                        its label (1 coast, 11 open-west, 12 open-south ...,
                                        or a domain file's tags), flag_meanings = their names
    *     mesh_node_<name>(node[, w])   node_data, e.g. mesh_node_metric(node, three)
    *     mesh_face_<name>(face[, w])   face_data, e.g. mesh_face_beta(face)

Why lon/lat are the node coordinates: uxarray takes the two ``node_coordinates`` as longitude
and latitude (its areas and plots assume a sphere), and xugrid wants one grid mapping per mesh
that agrees with the coordinates' standard names. So every variable on the mesh carries
``grid_mapping = "crs"``, WGS 84, and the mesh's projected x / y, bit-exact in metres, are
auxiliary node variables whose CRS is the variable ``projected_crs`` (named in their
``long_name`` and ``comment``). The boundary is data on the edges (UGRID has no data
location "boundary"): every boundary edge's kind and segment, 0 on interior edges. Node data
carry ``coordinates = "mesh_node_lon mesh_node_lat mesh_node_x mesh_node_y"``. Every array is
compressed (zlib, level :data:`~meshviz.core.io.netcdf.LEVEL`, with the shuffle filter).
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import netCDF4
import numpy as np
import pyproj

from meshviz.core.errors import ReadError
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.netcdf import boundary_edge_index, create_var, crs_attrs, summarize_file, width_dim
from meshviz.core.io.payload import Payload, tag_name
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES

TOPOLOGY = "mesh"
#: The grid-mapping variable of the mesh's own (projected) CRS, that of mesh_node_x / y.
PROJECTED = "projected_crs"
#: The CRS of the node coordinates (lon/lat are computed on WGS 84).
WGS84 = pyproj.CRS.from_epsg(4326)
#: The flag of interior edges in the edge boundary variables.
INTERIOR = 0
COORDS = f"{TOPOLOGY}_node_lon {TOPOLOGY}_node_lat {TOPOLOGY}_node_x {TOPOLOGY}_node_y"
# Attributes the writer owns: a caller's attrs must not break the UGRID/CF structure.
_STRUCTURAL = {"mesh", "location", "coordinates", "grid_mapping", "_FillValue"}


def write(p: Payload) -> Path:
    """Write a Mesh payload as a UGRID netCDF-4 file (see the module docstring for the layout).

    Raises
    ------
    WriteError
        Invalid input, more than 2**31 - 1 vertices, or an I/O failure.
    """
    if p.n > np.iinfo(np.int32).max:
        raise p.fail(f"{p.n} vertices do not fit int32 connectivity")
    with atomic_path(p.path) as tmp:
        ds = netCDF4.Dataset(tmp, "w", format="NETCDF4")
        try:
            _write_dataset(ds, p)
        finally:
            ds.close()
    return p.path


def _write_dataset(ds: netCDF4.Dataset, p: Payload) -> None:
    edges = p.all_edges()
    ds.setncatts(_global_attrs(p))
    for name, size in (("node", p.n), ("face", p.m), ("edge", len(edges)),
                       ("boundary", p.edges.shape[0])):
        ds.createDimension(name, size)
    ds.createVariable(TOPOLOGY, "i4").setncatts({
        "cf_role": "mesh_topology",
        "long_name": "Topology data of 2D unstructured mesh",
        "topology_dimension": np.int32(2),
        "node_coordinates": f"{TOPOLOGY}_node_lon {TOPOLOGY}_node_lat",
        "face_node_connectivity": f"{TOPOLOGY}_face_nodes",
        "edge_node_connectivity": f"{TOPOLOGY}_edge_nodes",
        "boundary_node_connectivity": f"{TOPOLOGY}_boundary_nodes",
        "face_dimension": "face",
        "edge_dimension": "edge",
    })
    ds.createVariable("crs", "i4").setncatts(crs_attrs(WGS84))
    ds.createVariable(PROJECTED, "i4").setncatts(crs_attrs(p.crs))
    _coordinates(ds, p)
    _connectivity(ds, p, edges)
    _boundary(ds, p, edges)
    for name, a in p.node_data.items():
        _data_var(ds, f"{TOPOLOGY}_node_{name}", a, "node", p.var_attrs[name], COORDS)
    for name, a in p.face_data.items():
        _data_var(ds, f"{TOPOLOGY}_face_{name}", a, "face", p.var_attrs[name], None)


def _coordinates(ds: netCDF4.Dataset, p: Payload) -> None:
    on_node = {"mesh": TOPOLOGY, "location": "node"}
    ll = {"grid_mapping": "crs", **on_node}
    create_var(ds, f"{TOPOLOGY}_node_lon", p.lonlat[:, 0], ("node",),
               {"standard_name": "longitude", "long_name": "node longitude",
                "units": "degrees_east", **ll})
    create_var(ds, f"{TOPOLOGY}_node_lat", p.lonlat[:, 1], ("node",),
               {"standard_name": "latitude", "long_name": "node latitude",
                "units": "degrees_north", **ll})
    where = f"metres of the CRS in variable {PROJECTED} ({p.crs.name})"
    # no grid_mapping here: xugrid refuses a mesh whose variables name two grid mappings
    for axis, column in (("x", 0), ("y", 1)):
        create_var(ds, f"{TOPOLOGY}_node_{axis}", p.points[:, column], ("node",), {
            "standard_name": f"projection_{axis}_coordinate", "long_name": f"node {axis}, {where}",
            "units": "m", "comment": f"CRS: {PROJECTED}", **on_node})


def _connectivity(ds: netCDF4.Dataset, p: Payload, edges: np.ndarray) -> None:
    for name, a, dim, width, role, what in (
            ("face_nodes", p.triangles, "face", 3, "face_node_connectivity",
             "vertices of each triangle, counter-clockwise"),
            ("edge_nodes", edges, "edge", 2, "edge_node_connectivity", "vertices of each edge"),
            ("boundary_nodes", p.edges, "boundary", 2, "boundary_node_connectivity",
             "vertices of each boundary edge (coastline, islands, open sea)")):
        create_var(ds, f"{TOPOLOGY}_{name}", a.astype(np.int32), (dim, width_dim(ds, width)),
                   {"cf_role": role, "long_name": what, "start_index": np.int32(0)})


def _boundary(ds: netCDF4.Dataset, p: Payload, edges: np.ndarray) -> None:
    """The kind and the segment of every boundary edge, as data on the edges (0: interior)."""
    at = boundary_edge_index(edges, p.edges, p.n)
    tag = np.zeros(len(edges), np.int8)
    tag[at] = p.tags
    segment = np.zeros(len(edges), np.int32)
    segment[at] = p.labels
    labels = np.unique(p.labels)
    on_edge = {"mesh": TOPOLOGY, "location": "edge", "grid_mapping": "crs"}
    create_var(ds, f"{TOPOLOGY}_edge_boundary_tag", tag, ("edge",), {
        "long_name": "boundary edge type (0 on interior edges)",
        "flag_values": np.array([INTERIOR, COAST, OPEN], dtype=np.int8),
        "flag_meanings": f"interior {TAG_NAMES[COAST]} {TAG_NAMES[OPEN]}", **on_edge})
    create_var(ds, f"{TOPOLOGY}_edge_boundary_segment", segment, ("edge",), {
        "long_name": "boundary segment of each boundary edge (coast, open sides, domain tags; "
                     "0 on interior edges)",
        "flag_values": np.concatenate([[INTERIOR], labels]).astype(np.int32),
        "flag_meanings": " ".join(["interior", *(p.label_name(t) for t in labels)]), **on_edge})


def _global_attrs(p: Payload) -> dict[str, Any]:
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    out: dict[str, Any] = {
        "Conventions": "CF-1.8 UGRID-1.0",
        "title": "meshviz anisotropic ocean mesh",
        "history": f"{now} written by meshviz",
        "source": "meshviz",
    }
    out.update(p.global_attrs)  # the caller may replace title/history; that is their call
    return out


def _data_var(ds: netCDF4.Dataset, name: str, a: np.ndarray, location: str, attrs: dict,
              coords: str | None) -> netCDF4.Variable:
    dims: tuple[str, ...] = (location,) if a.ndim == 1 else (location, width_dim(ds, a.shape[1]))
    user = {k: v for k, v in attrs.items() if k not in _STRUCTURAL}
    fill = attrs.get("_FillValue", False)
    meta = {**user, "mesh": TOPOLOGY, "location": location, "grid_mapping": "crs"}
    if coords:
        meta["coordinates"] = coords
    return create_var(ds, name, a, dims, meta, fill_value=fill)


# --------------------------------------------------------------------------------------------
# Summary reader: counts from the dimensions, extents from the coordinates, tag counts from the
# boundary variables (on the edges, or on the boundary dimension in files of meshviz ≤ 0.1);
# nothing else is read.


def summarize(path: Path) -> dict[str, Any]:
    """Summary of a UGRID file for :func:`meshviz.core.io.read_mesh` (keys documented there)."""
    return summarize_file(path, _summarize)


def find_topology(path: Path, ds: netCDF4.Dataset) -> netCDF4.Variable:
    """The 2-D mesh_topology variable of ``ds``, or ReadError."""
    topo = next((v for v in ds.variables.values()
                 if getattr(v, "cf_role", None) == "mesh_topology"
                 and int(getattr(v, "topology_dimension", 0)) == 2), None)
    if topo is None:
        raise ReadError(
            f"cannot read {path}: no 2-D UGRID mesh_topology variable (not a mesh file)")
    return topo


def topology_var(path: Path, ds: netCDF4.Dataset, topo, attr: str) -> netCDF4.Variable | None:
    """The variable the topology names under ``attr``; None when it names none."""
    name = getattr(topo, attr, None)
    if name is None:
        return None
    if name.split()[0] not in ds.variables:
        raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no valid {attr}")
    return ds.variables[name.split()[0]]


def node_xy(ds: netCDF4.Dataset, topo, standard: tuple[str, str]) -> tuple | None:
    """The node variables with the standard names ``standard`` (x, y), or None."""
    n = ds.variables[topo.node_coordinates.split()[0]].shape
    found = [next((v for v in ds.variables.values() if getattr(v, "standard_name", None) == s
                   and v.shape == n), None) for s in standard]
    return None if None in found else tuple(found)


def _summarize(path: Path, ds: netCDF4.Dataset) -> dict[str, Any]:
    topo = find_topology(path, ds)
    coord_names = getattr(topo, "node_coordinates", "").split()
    if len(coord_names) < 2 or not all(c in ds.variables for c in coord_names[:2]):
        raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no valid node_coordinates")
    faces = topology_var(path, ds, topo, "face_node_connectivity")
    if faces is None:
        raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no face_node_connectivity")
    edges = topology_var(path, ds, topo, "edge_node_connectivity")
    boundary = topology_var(path, ds, topo, "boundary_node_connectivity")
    projected = node_xy(ds, topo, ("projection_x_coordinate", "projection_y_coordinate"))
    lonlat = node_xy(ds, topo, ("longitude", "latitude"))
    summary: dict[str, Any] = {
        "n_vertices": int(ds.variables[coord_names[0]].size),
        "n_elements": int(faces.shape[0]),
        "n_edges": None if edges is None else int(edges.shape[0]),
        "n_boundary_edges": 0 if boundary is None else int(boundary.shape[0]),
        "tag_counts": {name: 0 for name in TAG_NAMES.values()},
        "segment_counts": {},
        "bbox": None if projected is None else _bbox(*projected),
        "lonlat_bbox": None if lonlat is None else _bbox(*lonlat),
        "crs": _crs_name(ds, ds.variables[coord_names[0]], projected),
        "node_data": [],
        "face_data": [],
        "global_attrs": {k: _plain(ds.getncattr(k)) for k in ds.ncattrs()},
    }
    if boundary is None and edges is not None and not _covers_faces(edges, faces):
        # Files of meshviz ≤ 0.1 listed only the boundary edges as the mesh's edges.
        summary["n_boundary_edges"], summary["n_edges"] = int(edges.shape[0]), None
    depth = ds.variables.get(f"{topo.name}_node_depth")
    if depth is not None and depth.ndim == 1 and depth.size:
        d = np.asarray(depth[:], float)
        summary["depth_range"] = (float(np.nanmin(d)), float(np.nanmax(d)))
    skip = set(coord_names) | {faces.name} | {v.name for v in projected or ()}
    for v in ds.variables.values():
        if getattr(v, "mesh", None) == topo.name and v.name not in skip:
            _classify(summary, topo.name, v)
    return summary


def _classify(summary: dict, topology: str, v: netCDF4.Variable) -> None:
    """Count a boundary variable's tags into the summary, or list a data variable's name."""
    location = getattr(v, "location", None)
    boundary_var = hasattr(v, "flag_meanings") and (
        location == "boundary" or (location == "edge" and "_boundary_" in v.name))
    if boundary_var:
        segments = v.name.endswith("boundary_segment")
        _count_tags(summary["segment_counts" if segments else "tag_counts"], v)
    elif location in ("node", "face"):
        prefix = f"{topology}_{location}_"
        short = v.name[len(prefix):] if v.name.startswith(prefix) else v.name
        summary[f"{location}_data"].append(short)


def _covers_faces(edges: netCDF4.Variable, faces: netCDF4.Variable) -> bool:
    """Whether the edge list can be every edge of the faces (e ≥ m: each face has 3 edges and
    an edge is shared by at most 2 faces, so e ≥ 1.5 m)."""
    return edges.shape[0] >= faces.shape[0]


def _count_tags(counts: dict[str, int], v: netCDF4.Variable) -> None:
    """Edges per flag meaning (interior edges, flag 0 on the edges, are not counted)."""
    values = np.asarray(v[:]).ravel()
    if getattr(v, "location", None) == "edge":
        values = values[values != INTERIOR]
    meanings = str(v.flag_meanings).split()
    flags = np.atleast_1d(getattr(v, "flag_values", np.arange(1, len(meanings) + 1)))
    for flag, meaning in zip(flags.tolist(), meanings):
        if meaning != "interior":
            counts[meaning] = int(np.count_nonzero(values == flag))
    known = np.isin(values, flags)
    for t in np.unique(values[~known]).tolist():
        counts[tag_name(t)] = int(np.count_nonzero(values == t))


def _crs_name(ds: netCDF4.Dataset, x: netCDF4.Variable, projected) -> str | None:
    """The mesh's CRS: ``projected_crs`` where the file has projected x / y beside lon/lat
    node coordinates, else the grid mapping of the node coordinates."""
    gm = ds.variables.get(PROJECTED) if projected is not None else None
    if gm is None:
        gm = ds.variables.get(getattr(x, "grid_mapping", ""), None)
    crs = None if gm is None else grid_mapping_crs(gm)
    return None if crs is None else crs.name


def grid_mapping_crs(gm: netCDF4.Variable) -> pyproj.CRS | None:
    """The CRS of a grid-mapping variable (its WKT, else its CF attributes), or None."""
    for attr in ("crs_wkt", "spatial_ref"):
        wkt = getattr(gm, attr, None)
        if wkt:
            try:
                return pyproj.CRS.from_wkt(wkt)
            except pyproj.exceptions.CRSError:
                continue
    try:
        return pyproj.CRS.from_cf({k: gm.getncattr(k) for k in gm.ncattrs()})
    except Exception:  # from_cf raises several types for incomplete attribute sets
        return None


def _bbox(x, y) -> tuple[float, float, float, float] | None:
    """(west, east, south, north) of the points, or None without points."""
    x, y = np.asarray(x[:], float), np.asarray(y[:], float)
    if x.size == 0:
        return None
    return (float(np.nanmin(x)), float(np.nanmax(x)), float(np.nanmin(y)), float(np.nanmax(y)))


def _plain(v: Any) -> Any:
    """netCDF attribute as a plain Python value (numpy scalars/arrays -> float/int/list)."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v
