"""D-Flow FM (Delft3D FM) UGRID net files (``mesh_net.nc``), as dfm_tools, meshkernel and
hydrolib-core read them.

Layout (``n`` nodes, ``e`` edges, ``m`` triangles; Deltares' UGRID net file)::

    dimensions: mesh2d_nNodes = n, mesh2d_nEdges = e, mesh2d_nFaces = m,
                mesh2d_nMax_face_nodes = 3, Two = 2
    int  mesh2d                        cf_role = "mesh_topology", node_coordinates =
                                       "mesh2d_node_x mesh2d_node_y", the *_dimension names
    f8   mesh2d_node_x, mesh2d_node_y  projection_x/y_coordinate, m of the mesh CRS
    f8   mesh2d_node_z                 bed level, m, positive up (altitude) = -depth
    i4   mesh2d_edge_nodes (e, Two)    every edge (D-Flow FM's net links), start_index 1
    i4   mesh2d_face_nodes (m, 3)      counter-clockwise triangles, start_index 1
    int  projected_coordinate_system   epsg, EPSG_code, the CF grid-mapping attributes, WKT

D-Flow FM takes the net links as the mesh and the node z as the bed level (``BedlevType = 3``
reads it at the nodes). The mesh is Cartesian to D-Flow FM because its grid mapping is a
projected CRS. The open boundaries are not part of a net file: D-Flow FM takes them as
polylines (``mesh_bnd.pli``, :mod:`meshviz.core.io.pli`, written with it). The depths are raised to the
payload's ``min_depth`` first, so every bed level is at most ``-min_depth``.
"""

from __future__ import annotations

from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import netCDF4
import numpy as np

from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.netcdf import crs_attrs, summarize_file
from meshviz.core.io.payload import Payload

TOPOLOGY = "mesh2d"
#: The grid-mapping variable's name where the CRS is projected (Deltares' convention).
CRS_VAR = "projected_coordinate_system"
#: D-Flow FM's fill value of connectivity and bed level.
FILL = -999
#: netCDF-3 with 64-bit offsets, uncompressed, as hydrolib-core writes net files: every
#: D-Flow FM version reads it, and it writes at the speed of the disk.
FORMAT = "NETCDF3_64BIT_OFFSET"
_DIMS = {"node": f"{TOPOLOGY}_nNodes", "edge": f"{TOPOLOGY}_nEdges",
         "face": f"{TOPOLOGY}_nFaces", "max": f"{TOPOLOGY}_nMax_face_nodes", "two": "Two"}


def write(p: Payload) -> Path:
    """Write a Mesh payload as a D-Flow FM net file; ``node_data["depth"]`` (m, positive down)
    is required."""
    depth = p.model_depth("the D-Flow FM net file")
    if p.crs.is_geographic:
        raise p.fail("the D-Flow FM writer needs a projected CRS (metres)")
    edges = p.all_edges()
    with atomic_path(p.path) as tmp:
        ds = netCDF4.Dataset(tmp, "w", format=FORMAT)
        try:
            _write_dataset(ds, p, edges, depth)
        finally:
            ds.close()
    return p.path


def _write_dataset(ds: netCDF4.Dataset, p: Payload, edges: np.ndarray, depth: np.ndarray) -> None:
    now = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    ds.setncatts({"Conventions": "CF-1.8 UGRID-1.0 Deltares-0.10",
                  "title": "D-Flow FM net file written by meshviz",
                  "source": str(p.global_attrs.get("source", "meshviz")),
                  "history": f"{now} written by meshviz"})
    for key, size in (("node", p.n), ("edge", len(edges)), ("face", p.m), ("max", 3), ("two", 2)):
        ds.createDimension(_DIMS[key], size)
    ds.createVariable(TOPOLOGY, "i4").setncatts({  # netCDF-3 attributes: no int64
        "cf_role": "mesh_topology", "long_name": "Topology data of 2D mesh",
        "topology_dimension": np.int32(2),
        "node_coordinates": f"{TOPOLOGY}_node_x {TOPOLOGY}_node_y",
        "node_dimension": _DIMS["node"], "edge_dimension": _DIMS["edge"],
        "face_dimension": _DIMS["face"], "max_face_nodes_dimension": _DIMS["max"],
        "edge_node_connectivity": f"{TOPOLOGY}_edge_nodes",
        "face_node_connectivity": f"{TOPOLOGY}_face_nodes"})
    ds.createVariable(CRS_VAR, "i4").setncatts(_crs_attrs(p))
    on_node = {"mesh": TOPOLOGY, "location": "node", "units": "m"}
    for axis, column in (("x", 0), ("y", 1)):
        create_var(ds, f"{TOPOLOGY}_node_{axis}", p.points[:, column], (_DIMS["node"],), {
            "standard_name": f"projection_{axis}_coordinate",
            "long_name": f"{axis}-coordinate of mesh nodes", **on_node})
    create_var(ds, f"{TOPOLOGY}_node_z", -depth + 0.0, (_DIMS["node"],), {
        "standard_name": "altitude", "long_name": "z-coordinate of mesh nodes (bed level)",
        "positive": "up", "coordinates": f"{TOPOLOGY}_node_x {TOPOLOGY}_node_y",
        "grid_mapping": CRS_VAR, **on_node}, fill_value=float(FILL))
    for name, a, dims, role, what in (
            ("edge_nodes", edges, ("edge", "two"), "edge_node_connectivity",
             "maps every edge to the two nodes that it connects"),
            ("face_nodes", p.triangles, ("face", "max"), "face_node_connectivity",
             "maps every face to the nodes that it defines (counter-clockwise)")):
        create_var(ds, f"{TOPOLOGY}_{name}", (a + 1).astype(np.int32),
                   tuple(_DIMS[d] for d in dims),
                   {"cf_role": role, "mesh": TOPOLOGY, "location": dims[0], "long_name": what,
                    "start_index": np.int32(1)}, fill_value=np.int32(FILL))


def create_var(ds: netCDF4.Dataset, name: str, a: np.ndarray, dims: tuple[str, ...], attrs: dict,
               fill_value: Any = None) -> netCDF4.Variable:
    """An uncompressed variable holding ``a``."""
    v = ds.createVariable(name, a.dtype, dims, fill_value=fill_value)
    v.setncatts(attrs)
    v[...] = a
    return v


def _crs_attrs(p: Payload) -> dict[str, Any]:
    """The CF attributes with the names D-Flow FM and its tools look for (``epsg``,
    ``EPSG_code``, ``wkt``)."""
    out = crs_attrs(p.crs)
    epsg = p.crs.to_epsg() or 0
    out.update({"name": p.crs.name, "epsg": np.int32(epsg),
                "EPSG_code": f"EPSG:{epsg}" if epsg else "", "wkt": out["crs_wkt"]})
    return out


# --------------------------------------------------------------------------------------------
# Summary reader (``meshviz info``)


def summarize(path: Path) -> dict[str, Any]:
    """Summary of a D-Flow FM net file for :func:`meshviz.core.io.read_mesh`: the counts, the
    extents, the CRS, the bed level as depth (positive down)."""
    return summarize_file(path, _summarize)


def _summarize(path: Path, ds: netCDF4.Dataset) -> dict[str, Any]:
    from meshviz.core.io.grd import _edge_counts
    from meshviz.core.io.ugrid import find_topology, grid_mapping_crs, topology_var

    topo = find_topology(path, ds)
    x, y = (ds.variables[n] for n in topo.node_coordinates.split()[:2])
    faces = topology_var(path, ds, topo, "face_node_connectivity")
    edges = topology_var(path, ds, topo, "edge_node_connectivity")
    xv, yv = np.asarray(x[:], float), np.asarray(y[:], float)
    tri = np.asarray(faces[:], np.int64) - int(getattr(faces, "start_index", 0))
    _, n_boundary = _edge_counts(tri, xv.size)
    z = ds.variables.get(f"{topo.name}_node_z")
    zv = None if z is None else np.asarray(z[:], float)
    crs = grid_mapping_crs(ds.variables[CRS_VAR]) if CRS_VAR in ds.variables else None
    return {
        "n_vertices": int(xv.size), "n_elements": int(tri.shape[0]),
        "n_edges": None if edges is None else int(edges.shape[0]),
        "n_boundary_edges": n_boundary, "tag_counts": {}, "segment_counts": {},
        "bbox": (float(xv.min()), float(xv.max()), float(yv.min()), float(yv.max())),
        "lonlat_bbox": None, "crs": None if crs is None else crs.name,
        "node_data": [] if z is None else ["bed level"], "face_data": [],
        "global_attrs": {k: str(ds.getncattr(k)) for k in ds.ncattrs()},
        "depth_range": None if zv is None else (float(-zv.max()), float(-zv.min())),
    }
