"""UGRID-1.0 / CF-1.8 netCDF-4 mesh files (``mesh.nc``).

Layout (``n`` vertices, ``m`` triangles, ``e`` edges, ``k`` boundary edges)::

    dimensions: node = n, face = m, edge = e, boundary = k, two = 2, three = 3 (+ other widths)
    int   mesh                          cf_role = "mesh_topology", topology_dimension = 2, ...
    f8    mesh_node_x(node)             projection_x_coordinate, m
    f8    mesh_node_y(node)             projection_y_coordinate, m
    f8    mesh_node_lon(node)           longitude, degrees_east
    f8    mesh_node_lat(node)           latitude, degrees_north
    i4    mesh_face_nodes(face, three)  face_node_connectivity, start_index = 0, counter-clockwise
    i4    mesh_edge_nodes(edge, two)    edge_node_connectivity: every edge, sorted
    i4    mesh_boundary_nodes(boundary, two)  boundary_node_connectivity, the boundary edges
    i1    mesh_boundary_tag(boundary)   location = "boundary", flag_values = 1, 2 (coast open)
    i4    mesh_boundary_segment(boundary)  the segment of each boundary edge: flag_values =
                                        its labels (1 coast, 11 open-west, 12 open-south ...,
                                        or a domain file's tags), flag_meanings = their names
    int   crs                           crs_wkt, spatial_ref and the CF grid-mapping attributes
    *     mesh_node_<name>(node[, w])   node_data, e.g. mesh_node_metric(node, three)
    *     mesh_face_<name>(face[, w])   face_data, e.g. mesh_face_beta(face)

Every variable located on the mesh (coordinates and data) carries ``grid_mapping = "crs"``, so
xugrid, GDAL/MDAL and CF tools find the CRS; node data also carry
``coordinates = "mesh_node_x mesh_node_y mesh_node_lon mesh_node_lat"``. Every array is
compressed (zlib, level :data:`LEVEL`, with the shuffle filter).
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
from meshviz.core.io.payload import Payload, one_line, tag_name
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES

TOPOLOGY = "mesh"
#: zlib level with the shuffle filter. At the fine size level 4 is 1.9 % smaller for 24 % more
#: CPU, level 9 2.9 % smaller for 4.6 times the CPU (benchmarks/bench_io.py --compare).
LEVEL = 1
_WIDTH_NAMES = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}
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
    triangles = p.triangles
    edges = p.mesh.edges()
    ds.setncatts(_global_attrs(p))
    ds.createDimension("node", p.n)
    ds.createDimension("face", len(triangles))
    ds.createDimension("edge", len(edges))
    ds.createDimension("boundary", p.edges.shape[0])

    topo = ds.createVariable(TOPOLOGY, "i4")
    topo.setncatts({
        "cf_role": "mesh_topology",
        "long_name": "Topology data of 2D unstructured mesh",
        "topology_dimension": np.int32(2),
        "node_coordinates": f"{TOPOLOGY}_node_x {TOPOLOGY}_node_y",
        "face_node_connectivity": f"{TOPOLOGY}_face_nodes",
        "edge_node_connectivity": f"{TOPOLOGY}_edge_nodes",
        "boundary_node_connectivity": f"{TOPOLOGY}_boundary_nodes",
        "node_dimension": "node",
        "face_dimension": "face",
        "edge_dimension": "edge",
    })

    crs = ds.createVariable("crs", "i4")
    crs.setncatts(_crs_attrs(p.crs))

    xy = {"units": "m", "grid_mapping": "crs", "mesh": TOPOLOGY, "location": "node"}
    _var(ds, "mesh_node_x", p.points[:, 0], ("node",),
         {"standard_name": "projection_x_coordinate", "long_name": "node x", **xy})
    _var(ds, "mesh_node_y", p.points[:, 1], ("node",),
         {"standard_name": "projection_y_coordinate", "long_name": "node y", **xy})
    _var(ds, "mesh_node_lon", p.lonlat[:, 0], ("node",),
         {"standard_name": "longitude", "long_name": "node longitude", "units": "degrees_east"})
    _var(ds, "mesh_node_lat", p.lonlat[:, 1], ("node",),
         {"standard_name": "latitude", "long_name": "node latitude", "units": "degrees_north"})

    _var(ds, "mesh_face_nodes", triangles.astype(np.int32), ("face", _width_dim(ds, 3)), {
        "cf_role": "face_node_connectivity",
        "long_name": "vertices of each triangle, counter-clockwise",
        "start_index": np.int32(0),
    })
    _var(ds, "mesh_edge_nodes", edges.astype(np.int32), ("edge", _width_dim(ds, 2)), {
        "cf_role": "edge_node_connectivity",
        "long_name": "vertices of each edge",
        "start_index": np.int32(0),
    })
    _var(ds, "mesh_boundary_nodes", p.edges.astype(np.int32), ("boundary", _width_dim(ds, 2)), {
        "cf_role": "boundary_node_connectivity",
        "long_name": "vertices of each boundary edge (coastline, islands, open sea)",
        "start_index": np.int32(0),
    })
    _var(ds, "mesh_boundary_tag", p.tags, ("boundary",), {
        "long_name": "boundary edge type",
        "mesh": TOPOLOGY,
        "location": "boundary",
        "flag_values": np.array([COAST, OPEN], dtype=np.int8),
        "flag_meanings": f"{TAG_NAMES[COAST]} {TAG_NAMES[OPEN]}",
    })

    labels = np.unique(p.labels)
    _var(ds, "mesh_boundary_segment", p.labels.astype(np.int32), ("boundary",), {
        "long_name": "boundary segment of each boundary edge (coast, open sides, domain tags)",
        "mesh": TOPOLOGY,
        "location": "boundary",
        "flag_values": labels.astype(np.int32),
        "flag_meanings": " ".join(p.label_name(t) for t in labels),
    })

    coords = "mesh_node_x mesh_node_y mesh_node_lon mesh_node_lat"
    for name, a in p.node_data.items():
        _data_var(ds, f"mesh_node_{name}", a, "node", p.var_attrs[name], coords)
    for name, a in p.face_data.items():
        _data_var(ds, f"mesh_face_{name}", a, "face", p.var_attrs[name], None)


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


def _crs_attrs(crs: pyproj.CRS) -> dict[str, Any]:
    """CF grid-mapping attributes plus the WKT under both names GDAL and CF tools read."""
    try:
        cf = crs.to_cf()
    except Exception:  # pyproj raises assorted errors for CRSs CF cannot describe
        cf = {}
    wkt = crs.to_wkt()
    out: dict[str, Any] = {}
    for key, value in cf.items():
        if isinstance(value, (str, int, float, np.number)):
            out[key] = value
        elif isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) for v in value):
            out[key] = np.asarray(value, dtype=float)  # e.g. LCC standard_parallel (35, 65)
    out["crs_wkt"] = wkt
    out["spatial_ref"] = wkt
    epsg = crs.to_epsg()
    if epsg:
        out["epsg_code"] = f"EPSG:{epsg}"
    out.setdefault("long_name", crs.name)
    return out


def _width_dim(ds: netCDF4.Dataset, w: int) -> str:
    name = _WIDTH_NAMES.get(w, f"n{w}")
    if name not in ds.dimensions:
        ds.createDimension(name, w)
    return name


def _var(ds: netCDF4.Dataset, name: str, a: np.ndarray, dims: tuple[str, ...], attrs: dict,
         fill_value: Any = False) -> netCDF4.Variable:
    # fill_value=False: no _FillValue; every value written is real data (NaN stays NaN).
    # Chunks along the first dimension of at most 2**20 rows: whole-variable chunks would make
    # any partial read (e.g. `meshviz info`) decompress everything.
    chunks = [min(len(ds.dimensions[d]), 1 << 20) or 1 for d in dims[:1]]
    chunks += [len(ds.dimensions[d]) for d in dims[1:]]
    v = ds.createVariable(name, a.dtype, dims, fill_value=fill_value, zlib=True,
                          complevel=LEVEL, shuffle=True, chunksizes=chunks)
    v.setncatts(attrs)
    v[...] = a
    return v


def _data_var(ds: netCDF4.Dataset, name: str, a: np.ndarray, location: str, attrs: dict,
              coords: str | None) -> netCDF4.Variable:
    dims: tuple[str, ...] = (location,) if a.ndim == 1 else (location, _width_dim(ds, a.shape[1]))
    user = {k: v for k, v in attrs.items() if k not in _STRUCTURAL}
    fill = attrs.get("_FillValue", False)
    meta = {**user, "mesh": TOPOLOGY, "location": location, "grid_mapping": "crs"}
    if coords:
        meta["coordinates"] = coords
    return _var(ds, name, a, dims, meta, fill_value=fill)


# --------------------------------------------------------------------------------------------
# Summary reader: counts from the dimensions, extents from the coordinates, tag counts from the
# boundary tags; nothing else is read.


def summarize(path: Path) -> dict[str, Any]:
    """Summary of a UGRID file for :func:`meshviz.core.io.read_mesh` (keys documented there)."""
    try:
        ds = netCDF4.Dataset(path, "r")
    except OSError as exc:
        raise ReadError(f"cannot read {path}: not a netCDF file ({one_line(exc)})") from exc
    try:
        ds.set_auto_mask(False)
        return _summarize(path, ds)
    finally:
        ds.close()


def _summarize(path: Path, ds: netCDF4.Dataset) -> dict[str, Any]:
    topo = next((v for v in ds.variables.values()
                 if getattr(v, "cf_role", None) == "mesh_topology"
                 and int(getattr(v, "topology_dimension", 0)) == 2), None)
    if topo is None:
        raise ReadError(
            f"cannot read {path}: no 2-D UGRID mesh_topology variable (not a mesh file)")

    def var(attr: str) -> netCDF4.Variable | None:
        name = getattr(topo, attr, None)
        if name is None:
            return None
        if name.split()[0] not in ds.variables:
            raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no valid {attr}")
        return ds.variables[name.split()[0]]

    coord_names = getattr(topo, "node_coordinates", "").split()
    if len(coord_names) < 2 or not all(c in ds.variables for c in coord_names[:2]):
        raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no valid node_coordinates")
    x, y = (ds.variables[c] for c in coord_names[:2])
    faces = var("face_node_connectivity")
    if faces is None:
        raise ReadError(f"cannot read {path}: mesh {topo.name!r} has no face_node_connectivity")
    edges = var("edge_node_connectivity")
    boundary = var("boundary_node_connectivity")
    xv, yv = np.asarray(x[:], dtype=float), np.asarray(y[:], dtype=float)

    summary: dict[str, Any] = {
        "n_vertices": int(xv.size),
        "n_elements": int(faces.shape[0]),
        "n_edges": None if edges is None else int(edges.shape[0]),
        "n_boundary_edges": 0 if boundary is None else int(boundary.shape[0]),
        "tag_counts": {name: 0 for name in TAG_NAMES.values()},
        "segment_counts": {},
        "bbox": _bbox(xv, yv),
        "lonlat_bbox": None,
        "crs": _crs_name(ds, x),
        "node_data": [],
        "face_data": [],
        "global_attrs": {k: _plain(ds.getncattr(k)) for k in ds.ncattrs()},
    }
    if boundary is None and edges is not None and not _covers_faces(edges, faces):
        # Files of meshviz ≤ 0.1 listed only the boundary edges as the mesh's edges.
        summary["n_boundary_edges"], summary["n_edges"] = int(edges.shape[0]), None

    lon = lat = None
    skip = set(coord_names) | {faces.name}
    for v in ds.variables.values():
        sn = getattr(v, "standard_name", None)
        if sn == "longitude" and v.ndim == 1 and v.size == xv.size:
            lon = v
        elif sn == "latitude" and v.ndim == 1 and v.size == xv.size:
            lat = v
        if getattr(v, "mesh", None) != topo.name or v.name in skip:
            continue
        location = getattr(v, "location", None)
        if location in ("boundary", "edge") and hasattr(v, "flag_meanings"):
            segments = v.name == f"{topo.name}_boundary_segment"
            _count_tags(summary["segment_counts" if segments else "tag_counts"], v)
        elif location in ("node", "face"):
            prefix = f"{topo.name}_{location}_"
            short = v.name[len(prefix):] if v.name.startswith(prefix) else v.name
            summary[f"{location}_data"].append(short)
    if lon is not None and lat is not None:
        summary["lonlat_bbox"] = _bbox(np.asarray(lon[:], float), np.asarray(lat[:], float))
    return summary


def _covers_faces(edges: netCDF4.Variable, faces: netCDF4.Variable) -> bool:
    """Whether the edge list can be every edge of the faces (e ≥ m: each face has 3 edges and
    an edge is shared by at most 2 faces, so e ≥ 1.5 m)."""
    return edges.shape[0] >= faces.shape[0]


def _count_tags(counts: dict[str, int], v: netCDF4.Variable) -> None:
    values = np.asarray(v[:]).ravel()
    meanings = str(v.flag_meanings).split()
    flags = np.atleast_1d(getattr(v, "flag_values", np.arange(1, len(meanings) + 1)))
    for flag, meaning in zip(flags.tolist(), meanings):
        counts[meaning] = int(np.count_nonzero(values == flag))
    known = np.isin(values, flags)
    for t in np.unique(values[~known]).tolist():
        counts[tag_name(t)] = int(np.count_nonzero(values == t))


def _crs_name(ds: netCDF4.Dataset, x: netCDF4.Variable) -> str | None:
    gm = ds.variables.get(getattr(x, "grid_mapping", ""), None)
    if gm is None:
        return None
    for attr in ("crs_wkt", "spatial_ref"):
        wkt = getattr(gm, attr, None)
        if wkt:
            try:
                return pyproj.CRS.from_wkt(wkt).name
            except pyproj.exceptions.CRSError:
                continue
    try:
        return pyproj.CRS.from_cf({k: gm.getncattr(k) for k in gm.ncattrs()}).name
    except Exception:  # from_cf raises several types for incomplete attribute sets
        return None


def _bbox(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float] | None:
    """(west, east, south, north) of the points, or None without points."""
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
