"""VTK XML UnstructuredGrid files (``.vtu``), written by hand (no vtk/meshio dependency).

Layout, as VTK itself writes it: every DataArray is ``format="appended"`` and its bytes follow
the XML in one ``<AppendedData encoding="raw">`` section, zlib-compressed
(``compressor="vtkZLibDataCompressor"``, ``header_type="UInt64"``): per array a header
``[number of blocks, block size, size of the last block, compressed size of each block]`` then
the compressed blocks of :data:`BLOCK` bytes. ParaView, VTK, pyvista and meshio read it.

The arrays are laid out in the appended section in the reverse of their order in the XML.
VTK does not care (it follows the offsets); meshio 5.3.5 re-encodes raw appended data and looks
arrays up by offset as it goes, which picks the wrong array when a re-encoded offset equals a
later raw one, unless the arrays come in this order.

Two entry points:

- :func:`write_vtu` for any points and cell blocks (e.g. the prisms of an extruded mesh);
- :func:`write` for a :class:`~meshviz.core.mesh.Mesh` payload (the ``vtu`` format of
  :func:`meshviz.core.io.write_mesh`): the ``m`` triangles first (cell ``i`` is triangle ``i``),
  then the ``k`` boundary edges as VTK_LINE cells in mesh order, so coast/open edges can be
  shown and thresholded in ParaView. Points are ``(x, y, 0)`` in metres of the mesh CRS.
  Point data: ``lon``, ``lat`` (degrees), then every ``node_data`` array (``metric`` as a
  3-component array [m11, m12, m22] in m⁻²). Cell data: ``boundary_tag`` (Int8: 0 on triangles,
  1 coast / 2 open on lines), ``boundary_segment`` (Int32: 0 on triangles, the segment label on
  lines: 1 coast, 11 open-west ...; the names in the attributes comment, under
  ``boundary_segment``), then every ``face_data`` array, NaN on the line cells (a line has
  no shape gauge; NaN is what VTK colours as "no value").

The CRS and the attributes (units, long names) have no place in VTK XML; they are kept in two
XML comments, ``<!-- crs_wkt: ... -->`` and ``<!-- meshviz_attrs: {json} -->``, which VTK
ignores and :func:`summarize` reads back.
"""

from __future__ import annotations

import json
import os
import re
import xml.etree.ElementTree as ET
import zlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import IO, Any
from xml.sax.saxutils import quoteattr

import numpy as np
import pyproj

from meshviz.core.errors import ReadError
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.payload import Payload, one_line, payload_from_arrays, tag_name
from meshviz.core.mesh import TAG_NAMES

#: VTK cell type of each cell-block name (vtkCellType.h).
VTK_CELL_TYPES = {"vertex": 1, "line": 3, "triangle": 5, "quad": 9, "tetra": 10,
                  "hexahedron": 12, "wedge": 13, "pyramid": 14}
VTK_LINE = VTK_CELL_TYPES["line"]
VTK_TRIANGLE = VTK_CELL_TYPES["triangle"]
#: Uncompressed bytes per zlib block (VTK's default is 32 KiB; larger blocks compress a little
#: better and keep the block table short).
BLOCK = 1 << 20
#: zlib level: higher levels shrink the file little for much more CPU (docs/performance.md,
#: "Constants and the measurements behind them").
LEVEL = 1
_VTK_TYPES = {
    "int8": "Int8", "uint8": "UInt8", "int16": "Int16", "uint16": "UInt16",
    "int32": "Int32", "uint32": "UInt32", "int64": "Int64", "uint64": "UInt64",
    "float32": "Float32", "float64": "Float64",
}
_NUMPY_TYPES = {v: k for k, v in _VTK_TYPES.items()}
_CRS_COMMENT = re.compile(rb"<!-- crs_wkt: (.*?) -->", re.S)
_ATTRS_COMMENT = re.compile(rb"<!-- meshviz_attrs: (.*?) -->", re.S)


def write_vtu(
    path: str | os.PathLike,
    points: np.ndarray,
    cells: dict[str, np.ndarray],
    point_data: dict[str, np.ndarray] | None = None,
    cell_data: dict[str, Any] | None = None,
    attrs: dict[str, dict[str, Any]] | None = None,
    *,
    crs=None,
) -> Path:
    """Write points and cell blocks as a zlib-compressed binary VTU file, atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    points : (n, 3) or (n, 2) float
        Vertex coordinates, metres (z = 0 is added to 2-D points).
    cells : dict of str to (m_b, k_b) int
        Cell blocks in file order: ``{"triangle": (m, 3), "wedge": (m, 6), "line": (m, 2), ...}``
        (names of :data:`VTK_CELL_TYPES`), 0-based vertex indices. A VTK wedge is the prism
        (0, 1, 2) below (3, 4, 5), with vertex ``i + 3`` above vertex ``i``, and (0, 1, 2)
        clockwise seen from the top face.
    point_data : dict of str to (n,) or (n, c) array, optional
    cell_data : dict, optional
        Per cell: each value is either a list of per-block arrays, one per entry of ``cells``,
        or one array over all cells (blocks concatenated in the order of ``cells``).
    attrs : dict of dict, optional
        ``{"global": {...}, name: {"units": ..., ...}}``, kept in an XML comment.
    crs : pyproj.CRS or str, optional
        The CRS of ``points``, kept in an XML comment.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    WriteError
        Invalid arrays (the message names the array) or an I/O failure; nothing is left behind.
    """
    p = payload_from_arrays(Path(path), points, cells, point_data, cell_data, attrs, crs)
    blocks = [(VTK_CELL_TYPES[name], conn) for name, conn in p.cells.items()]
    cell_arrays = [(name, np.concatenate(parts)) for name, parts in p.cell_data.items()]
    _write(p, blocks, list(p.node_data.items()), cell_arrays)
    return p.path


def write(p: Payload) -> Path:
    """Write a Mesh payload (see the module docstring); the ``vtu`` format's writer."""
    k = p.edges.shape[0]
    triangles = p.triangles
    m = len(triangles)
    point_arrays = [("lon", p.lonlat[:, 0]), ("lat", p.lonlat[:, 1]), *p.node_data.items()]
    cell_arrays = [("boundary_tag", np.concatenate([np.zeros(m, np.int8), p.tags])),
                   ("boundary_segment", np.concatenate([np.zeros(m, np.int32), p.labels]))]
    for name, a in p.face_data.items():
        a = a if a.dtype.kind == "f" else a.astype(np.float64)
        pad = np.full((k, *a.shape[1:]), np.nan, dtype=a.dtype)
        cell_arrays.append((name, np.concatenate([a, pad])))
    labels = np.unique(p.labels)
    segments = {"flag_values": labels.tolist(),
                "flag_meanings": " ".join(p.label_name(t) for t in labels)}
    _write(p, [(VTK_TRIANGLE, triangles), (VTK_LINE, p.edges)], point_arrays, cell_arrays,
           {"boundary_segment": segments})
    return p.path


def _write(p: Payload, blocks, point_arrays, cell_arrays, extra_attrs=None) -> None:
    points = p.points if p.points.shape[1] == 3 else np.column_stack([p.points, np.zeros(p.n)])
    ncells = sum(len(c) for _, c in blocks)
    connectivity = np.concatenate([c.ravel() for _, c in blocks])
    offsets = np.cumsum(np.concatenate([np.full(len(c), c.shape[1]) for _, c in blocks]))
    # Int32 indices when they fit (VTK reads either); half the bytes of Int64.
    index = np.int32 if max(p.n, len(connectivity)) < 2**31 else np.int64
    types = np.concatenate([np.full(len(c), t, np.uint8) for t, c in blocks])
    sections = [
        ("PointData", point_arrays),
        ("CellData", cell_arrays),
        ("Points", [("Points", points)]),
        ("Cells", [("connectivity", connectivity.astype(index)),
                   ("offsets", offsets.astype(index)), ("types", types)]),
    ]
    arrays = [a for _, items in sections for _, a in items]
    encoded = _encode_all(arrays)
    # Appended section in reverse XML order (see the module docstring): offsets follow suit.
    offsets_of, pos = {}, 0
    for i in reversed(range(len(arrays))):
        offsets_of[i] = pos
        pos += len(encoded[i])
    comments = []
    if p.crs is not None:
        # "--" may not occur inside an XML comment; WKT never needs it but stay well-formed.
        comments.append("crs_wkt: " + " ".join(p.crs.to_wkt().split()).replace("--", "- -"))
    meta = {"global": p.global_attrs, **p.var_attrs, **(extra_attrs or {})}
    if any(meta.values()):
        text = json.dumps(meta, ensure_ascii=False, default=_json_default)
        comments.append("meshviz_attrs: " + text.replace("--", "-\\u002d"))  # valid JSON escape
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            _xml(f, p.n, ncells, sections, offsets_of, comments)
            f.write(b'<AppendedData encoding="raw">\n_')
            for i in reversed(range(len(arrays))):
                f.write(encoded[i])
            # meshio cuts the data at the last newline before </AppendedData>: end with one.
            f.write(b"\n</AppendedData>\n</VTKFile>\n")


def _xml(f: IO[bytes], n: int, ncells: int, sections, offsets_of: dict[int, int],
         comments: list[str]) -> None:
    out = ['<?xml version="1.0"?>\n'
           '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
           'header_type="UInt64" compressor="vtkZLibDataCompressor">\n']
    out += [f"<!-- {c} -->\n" for c in comments]
    out.append(f'<UnstructuredGrid>\n<Piece NumberOfPoints="{n}" NumberOfCells="{ncells}">\n')
    i = 0
    for section, items in sections:
        out.append(f"<{section}>\n")
        for name, a in items:
            # NumberOfComponents for 2-D arrays only: stating VTK's default 1 makes meshio read (n, 1)
            ncomp = "" if a.ndim == 1 else f' NumberOfComponents="{a.shape[1]}"'
            out.append(f'<DataArray type="{_VTK_TYPES[a.dtype.name]}" Name={quoteattr(name)}'
                       f'{ncomp} format="appended" offset="{offsets_of[i]}"/>\n')
            i += 1
        out.append(f"</{section}>\n")
    out.append("</Piece>\n</UnstructuredGrid>\n")
    f.write("".join(out).encode("utf-8"))


def _encode_all(arrays: list[np.ndarray]) -> list[bytes]:
    """Each array as VTK's compressed-block header + zlib blocks; blocks in parallel threads
    (zlib releases the GIL)."""
    raw = [np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<")).tobytes() for a in arrays]
    jobs = [(i, lo) for i, r in enumerate(raw) for lo in range(0, len(r), BLOCK)]
    workers = max(1, min(4, os.cpu_count() or 1))
    with ThreadPoolExecutor(workers) as pool:
        done = list(pool.map(lambda j: zlib.compress(raw[j[0]][j[1]:j[1] + BLOCK], LEVEL), jobs))
    per_array: list[list[bytes]] = [[] for _ in arrays]
    for (i, _), c in zip(jobs, done):
        per_array[i].append(c)
    out = []
    for r, comp in zip(raw, per_array):
        last = len(r) - (len(comp) - 1) * BLOCK if comp else 0
        header = np.array([len(comp), BLOCK, last, *(len(c) for c in comp)], dtype="<u8")
        out.append(header.tobytes() + b"".join(comp))
    return out


def _json_default(v):
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    raise TypeError(f"{type(v).__name__} is not JSON serialisable")


# --------------------------------------------------------------------------------------------
# Summary reader: single-piece VTU, arrays ascii, inline binary (uncompressed) or raw appended
# (compressed or not). Only the arrays the summary needs are decoded.


def summarize(path: Path) -> dict[str, Any]:
    """Summary of a ``.vtu`` file for :func:`meshviz.core.io.read_mesh`."""
    with open(path, "rb") as fh:
        data = fh.read()
    piece, read = _open_piece(path, data)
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
        lonlat_bbox = _bbox(read(point_arrays["lon"]), read(point_arrays["lat"]))
    crs, global_attrs, meta = _comments(data[:data.find(b"<UnstructuredGrid")])
    segment_counts = {}
    if "boundary_segment" in cell_arrays:
        seg = read(cell_arrays["boundary_segment"])[lines]
        flags = meta.get("boundary_segment", {}) if isinstance(meta, dict) else {}
        names = dict(zip(flags.get("flag_values", []),
                         str(flags.get("flag_meanings", "")).split()))
        for t in np.unique(seg).tolist():
            segment_counts[names.get(t, str(t))] = int(np.count_nonzero(seg == t))
    xy = points.reshape(-1, 3)[:, :2]
    depth = read(point_arrays["depth"]) if "depth" in point_arrays else None
    return {
        "depth_range": None if depth is None or depth.ndim != 1 or not len(depth) else
        (float(depth.min()), float(depth.max())),
        "n_vertices": int(xy.shape[0]),
        "n_elements": int(np.count_nonzero(types == VTK_TRIANGLE)),
        "n_edges": None,
        "n_boundary_edges": int(np.count_nonzero(lines)),
        "tag_counts": counts,
        "segment_counts": segment_counts,
        "bbox": _bbox(xy[:, 0], xy[:, 1]),
        "lonlat_bbox": lonlat_bbox,
        "crs": crs,
        "node_data": [n for n in point_arrays if n not in ("lon", "lat")],
        "face_data": [n for n in cell_arrays if n not in ("boundary_tag", "boundary_segment")],
        "global_attrs": global_attrs,
    }


def _bbox(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float] | None:
    if len(x) == 0:
        return None
    return (float(x.min()), float(x.max()), float(y.min()), float(y.max()))


def _open_piece(path: Path, data: bytes):
    """The single Piece of a VTU file and a function reading one of its DataArrays."""
    start = data.find(b"<AppendedData")
    try:
        if start < 0:
            root = ET.fromstring(data)
            appended = None
        else:
            root = ET.fromstring(data[:start] + b"</VTKFile>")
            tag_end = data.index(b">", start)
            if b'encoding="raw"' not in data[start:tag_end]:
                raise ReadError(f"cannot read {path}: base64 appended VTU data is not supported")
            appended = data.index(b"_", tag_end) + 1
    except ET.ParseError as exc:
        raise ReadError(f"cannot read {path}: not a VTK XML file ({one_line(exc)})") from exc
    if root.tag != "VTKFile" or root.get("type") != "UnstructuredGrid":
        raise ReadError(f"cannot read {path}: not a VTK XML UnstructuredGrid file")
    pieces = root.findall("./UnstructuredGrid/Piece")
    if len(pieces) != 1:
        raise ReadError(
            f"cannot read {path}: {len(pieces)} pieces; only single-piece VTU is supported")
    compressor = root.get("compressor")
    if compressor not in (None, "vtkZLibDataCompressor"):
        raise ReadError(f"cannot read {path}: compressor {compressor} is not supported")
    endian = ">" if root.get("byte_order") == "BigEndian" else "<"
    header = np.dtype(endian + ("u8" if root.get("header_type") == "UInt64" else "u4"))

    def read(el: ET.Element) -> np.ndarray:
        dtype = np.dtype(_NUMPY_TYPES[el.get("type")]).newbyteorder(endian)
        fmt = el.get("format", "ascii")
        if fmt == "appended":
            if appended is None:
                raise ValueError(f"DataArray {el.get('Name')!r} is appended but there is no "
                                 "AppendedData")
            raw = _decode(data, appended + int(el.get("offset")), header, compressor is not None)
            a = np.frombuffer(raw, dtype)
        elif fmt == "binary" and compressor is None:
            import base64

            raw = base64.b64decode("".join((el.text or "").split()))
            nbytes = int(np.frombuffer(raw, header, 1)[0])
            a = np.frombuffer(raw, dtype, nbytes // dtype.itemsize, header.itemsize)
        elif fmt == "ascii":
            a = np.array((el.text or "").split(), dtype=dtype)
        else:
            raise ValueError(f"DataArray {el.get('Name')!r} has unsupported format {fmt!r}")
        ncomp = int(el.get("NumberOfComponents") or 1)
        return a.reshape(-1, ncomp) if ncomp > 1 else a

    return pieces[0], read


def _comments(head: bytes) -> tuple[str | None, dict, dict]:
    """(CRS name, global attributes, all attributes) from meshviz's XML comments."""
    crs = None
    match = _CRS_COMMENT.search(head)
    if match:
        try:
            crs = pyproj.CRS.from_wkt(match.group(1).decode("utf-8")).name
        except (pyproj.exceptions.CRSError, UnicodeDecodeError):
            crs = None
    global_attrs, meta = {}, {}
    match = _ATTRS_COMMENT.search(head)
    if match:
        try:
            meta = json.loads(match.group(1).decode("utf-8"))
            global_attrs = meta.get("global", {})
        except (ValueError, UnicodeDecodeError, AttributeError):
            global_attrs, meta = {}, {}
    return crs, global_attrs, meta


def _decode(data: bytes, pos: int, header: np.dtype, compressed: bool) -> bytes:
    """The bytes of one raw appended array starting at ``pos``."""
    size = header.itemsize
    if not compressed:
        nbytes = int(np.frombuffer(data, header, 1, pos)[0])
        out = data[pos + size:pos + size + nbytes]
        if len(out) != nbytes:
            raise ValueError("appended array is truncated")
        return out
    nblocks = int(np.frombuffer(data, header, 1, pos)[0])
    table = np.frombuffer(data, header, 3 + nblocks, pos).astype(np.int64)
    at = pos + (3 + nblocks) * size
    parts = []
    for c in table[3:]:
        chunk = data[at:at + int(c)]
        if len(chunk) != c:
            raise ValueError("appended array is truncated")
        parts.append(zlib.decompress(chunk))
        at += int(c)
    return b"".join(parts)
