"""VTK XML UnstructuredGrid mesh files (``mesh.vtu``), written by hand (no vtk/meshio dependency).

Each DataArray is inline binary (``format="binary"``): base64 of its UInt64 byte count followed
by the little-endian data (``header_type="UInt64"``, no compression). Not appended raw: the file
stays well-formed XML, and meshio 5.3.5 mis-reads raw appended files whenever its re-encoded
offsets collide with raw ones. ParaView, VTK, pyvista and meshio read this.

Cells: the ``m`` triangles first (VTK_TRIANGLE = 5, cell ``i`` is triangle ``i``), then the
``k`` boundary edges as VTK_LINE = 3 cells in mesh order, so coast/open edges can be shown and
thresholded in ParaView. Points are ``(x, y, 0)`` in metres of the mesh CRS.

Point data: ``lon``, ``lat`` (degrees), then every ``node_data`` array (``metric`` as a
3-component array [m11, m12, m22] in m⁻²). Cell data: ``boundary_tag`` (Int8: 0 on triangles,
1 coast / 2 open on lines), then every ``face_data`` array stored as Float64 with NaN on the line
cells (a line has no shape gauge; NaN is what VTK colours as "no value"). The CRS is stored as an
XML comment ``<!-- crs_wkt: ... -->`` that VTK ignores and :func:`summarize` reads back.
``attrs`` (units, long names) have no place in VTK XML and are not stored.
"""

from __future__ import annotations

import base64
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import IO, Any
from xml.sax.saxutils import quoteattr

import numpy as np
import pyproj

from meshviz.core.errors import ReadError
from meshviz.core.io import Payload, one_line, prepare_payload, tag_name
from meshviz.core.io.atomic import atomic_path
from meshviz.core.mesh import TAG_NAMES, Mesh

VTK_LINE = 3
VTK_TRIANGLE = 5
_VTK_TYPES = {
    "int8": "Int8", "uint8": "UInt8", "int16": "Int16", "uint16": "UInt16",
    "int32": "Int32", "uint32": "UInt32", "int64": "Int64", "uint64": "UInt64",
    "float32": "Float32", "float64": "Float64",
}
_NUMPY_TYPES = {v: k for k, v in _VTK_TYPES.items()}
_CRS_COMMENT = re.compile(rb"<!-- crs_wkt: (.*?) -->", re.S)


def write(
    path: str | os.PathLike,
    mesh: Mesh,
    *,
    node_data=None,
    face_data=None,
    attrs=None,
) -> Path:
    """Write ``mesh`` as a VTK XML UnstructuredGrid (see the module docstring for the layout).

    Parameters are those of :func:`meshviz.core.io.write_mesh` (``attrs`` is validated but not
    stored). Returns ``path``.

    Raises
    ------
    WriteError
        Invalid input or an I/O failure.
    """
    path = Path(path)
    p = prepare_payload(path, mesh, node_data, face_data, attrs)
    arrays = _arrays(p)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            _write_file(f, p, arrays)
    return path


def _arrays(p: Payload) -> dict[str, list[tuple[str, np.ndarray]]]:
    """The arrays of each XML section, in file order, as little-endian 1-D or 2-D arrays."""
    m, k = p.m, p.edges.shape[0]
    points = np.column_stack([p.points, np.zeros(p.n)])
    connectivity = np.concatenate([p.triangles.ravel(), p.edges.ravel()])
    offsets = np.concatenate([3 * np.arange(1, m + 1), 3 * m + 2 * np.arange(1, k + 1)])
    types = np.concatenate([np.full(m, VTK_TRIANGLE), np.full(k, VTK_LINE)]).astype(np.uint8)

    point_data = [("lon", p.lonlat[:, 0]), ("lat", p.lonlat[:, 1]), *p.node_data.items()]
    cell_data = [("boundary_tag", np.concatenate([np.zeros(m, np.int8), p.tags]))]
    for name, a in p.face_data.items():
        pad = np.full((k, *a.shape[1:]), np.nan)
        cell_data.append((name, np.concatenate([a.astype(np.float64), pad])))
    return {
        "PointData": point_data,
        "CellData": cell_data,
        "Points": [("Points", points)],
        "Cells": [("connectivity", connectivity.astype(np.int64)),
                  ("offsets", offsets.astype(np.int64)), ("types", types)],
    }


def _write_file(f: IO[bytes], p: Payload, arrays: dict[str, list[tuple[str, np.ndarray]]]) -> None:
    f.write(b'<?xml version="1.0"?>\n'
            b'<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            b'header_type="UInt64">\n')
    # "--" may not occur inside an XML comment; WKT never needs it but stay well-formed anyway.
    wkt = " ".join(p.crs.to_wkt().split()).replace("--", "- -")
    f.write(f"<!-- crs_wkt: {wkt} -->\n<UnstructuredGrid>\n".encode("utf-8"))
    f.write(f'<Piece NumberOfPoints="{p.n}" NumberOfCells="{p.m + p.edges.shape[0]}">\n'.encode())
    for section, items in arrays.items():
        f.write(f"<{section}>\n".encode())
        for name, a in items:
            a = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<"))
            # NumberOfComponents only for 2-D arrays: 1 is VTK's default, and stating it makes
            # meshio read 1-D arrays back as (n, 1).
            ncomp = "" if a.ndim == 1 else f' NumberOfComponents="{a.shape[1]}"'
            f.write(f'<DataArray type="{_VTK_TYPES[a.dtype.name]}" Name={quoteattr(name)}'
                    f'{ncomp} format="binary">'.encode())
            # One base64 stream of UInt64 byte count + data, as VTK itself writes it.
            f.write(base64.b64encode(np.uint64(a.nbytes).astype("<u8").tobytes() + a.tobytes()))
            f.write(b"</DataArray>\n")
        f.write(f"</{section}>\n".encode())
    f.write(b"</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")


# --------------------------------------------------------------------------------------------
# Summary reader (VTK XML UnstructuredGrid, single piece, ascii or uncompressed base64 arrays)


def summarize(path: Path) -> dict[str, Any]:
    """Summary of a ``.vtu`` file for :func:`meshviz.core.io.read_mesh`."""
    data = path.read_bytes()
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        # Also what appended raw binary VTU files (valid for VTK, not XML) end up as.
        raise ReadError(f"cannot read {path}: not a VTK XML file, or one with raw appended "
                        f"data, which is not supported ({one_line(exc)})") from exc
    if root.tag != "VTKFile" or root.get("type") != "UnstructuredGrid":
        raise ReadError(f"cannot read {path}: not a VTK XML UnstructuredGrid file")
    if root.get("compressor") or root.find("AppendedData") is not None:
        raise ReadError(f"cannot read {path}: compressed or appended VTU data is not supported")
    pieces = root.findall("./UnstructuredGrid/Piece")
    if len(pieces) != 1:
        raise ReadError(
            f"cannot read {path}: {len(pieces)} pieces; only single-piece VTU is supported")
    piece = pieces[0]
    endian = ">" if root.get("byte_order") == "BigEndian" else "<"
    header = np.dtype(endian + ("u8" if root.get("header_type") == "UInt64" else "u4"))

    def read(el: ET.Element) -> np.ndarray:
        dtype = np.dtype(_NUMPY_TYPES[el.get("type")]).newbyteorder(endian)
        fmt = el.get("format", "ascii")
        if fmt == "binary":
            raw = base64.b64decode("".join((el.text or "").split()))
            nbytes = int(np.frombuffer(raw, header, 1)[0])
            a = np.frombuffer(raw, dtype, nbytes // dtype.itemsize, header.itemsize)
        elif fmt == "ascii":
            a = np.array((el.text or "").split(), dtype=dtype)
        else:
            raise ValueError(f"DataArray {el.get('Name')!r} has unsupported format {fmt!r}")
        ncomp = int(el.get("NumberOfComponents") or 1)
        return a.reshape(-1, ncomp) if ncomp > 1 else a

    points = read(piece.find("./Points/DataArray"))
    types = read(piece.find("./Cells/DataArray[@Name='types']"))
    point_arrays = {el.get("Name"): el for el in piece.findall("./PointData/DataArray")}
    cell_arrays = {el.get("Name"): el for el in piece.findall("./CellData/DataArray")}

    lines = types == VTK_LINE
    counts = {name: 0 for name in TAG_NAMES.values()}
    if "boundary_tag" in cell_arrays:
        tags = read(cell_arrays["boundary_tag"])[lines]
        for t in np.unique(tags).tolist():
            counts[tag_name(t)] = int(np.count_nonzero(tags == t))
    lonlat_bbox = None
    if "lon" in point_arrays and "lat" in point_arrays:
        lon, lat = read(point_arrays["lon"]), read(point_arrays["lat"])
        lonlat_bbox = (float(lon.min()), float(lat.min()), float(lon.max()), float(lat.max()))

    crs = None
    match = _CRS_COMMENT.search(data, 0, data.find(b"<UnstructuredGrid"))
    if match:
        try:
            crs = pyproj.CRS.from_wkt(match.group(1).decode("utf-8")).name
        except (pyproj.exceptions.CRSError, UnicodeDecodeError):
            crs = None
    xy = points.reshape(-1, 3)[:, :2]
    return {
        "n_vertices": int(xy.shape[0]),
        "n_elements": int(np.count_nonzero(types == VTK_TRIANGLE)),
        "n_boundary_edges": int(np.count_nonzero(lines)),
        "tag_counts": counts,
        "bbox": (tuple(float(v) for v in (*xy.min(axis=0), *xy.max(axis=0)))
                 if len(xy) else None),
        "lonlat_bbox": lonlat_bbox,
        "crs": crs,
        "node_data": [n for n in point_arrays if n not in ("lon", "lat")],
        "face_data": [n for n in cell_arrays if n != "boundary_tag"],
        "global_attrs": {},
    }
