"""Gmsh MSH 4.1 mesh files (``mesh.msh``), ASCII or binary, written by hand (no gmsh dependency).

Layout::

    $MeshFormat     4.1 0 8 (ASCII) or 4.1 1 8 (binary, native little-endian, size_t = 8)
    $PhysicalNames  one curve group per boundary segment, numbered by its label and named
                    by it: 1 1 "coast", 1 11 "open-west", 1 12 "open-south", ... (or a
                    domain file's tags: 1 100 "open-100"), then 2 3 "sea"
    $Entities       one curve per segment label (curve tag = physical tag = the label),
                    surface 1 (physical 3, sea, bounded by the curves); bounding boxes
    $Nodes          one block on surface 1 with every vertex; tag = vertex index + 1
    $Elements       triangles (type 2) on surface 1, tags 1..m in mesh order; then the boundary
                    lines (type 1) of each curve in label order, in mesh order within one
    $NodeData       "depth": water depth at each node, metres, positive down (when given)
    $MeshvizCRS     one line: the CRS as WKT (Gmsh and meshio skip unknown sections)

Coordinates are ``x y 0`` in metres of the mesh CRS, printed in their shortest round-trip form
(or as raw doubles in binary), so they read back bit-exactly. A label that does not occur
(e.g. an open side in a closed basin) is left out of every section. Physical tags are
per dimension in Gmsh, so a curve label 3 does not clash with the sea surface's. Other node and face
data are not stored: a MSH view has 1, 3 or 9 components, so the 3-component metric would read
back as a vector, and every extra view would add tens of MB at the fine size.
"""

from __future__ import annotations

import io
import mmap
from pathlib import Path
from typing import IO, Any

import numpy as np
import pyproj

from meshviz.core.errors import ReadError
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.payload import Payload, tag_name
from meshviz.core.io.textfmt import write_rows

#: Physical tag of the sea surface (the curve physical tags are the boundary tags 1 and 2).
SEA = 3
_SIZE_T = np.dtype("<u8")
_INT = np.dtype("<i4")
_DOUBLE = np.dtype("<f8")


def write(p: Payload, binary: bool = False) -> Path:
    """Write a Mesh payload as Gmsh MSH 4.1 (see the module docstring for the layout).

    Parameters
    ----------
    p : Payload
        From :func:`meshviz.core.io.payload.prepare_payload`; ``node_data["depth"]`` (m,
        positive down), if present, is stored as the ``depth`` node view.
    binary : bool
        MSH 4.1 binary instead of ASCII.

    Raises
    ------
    WriteError
        Invalid input or an I/O failure.
    """
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            _Writer(f, p, binary).all()
    return p.path


class _Writer:
    def __init__(self, f: IO[bytes], p: Payload, binary: bool):
        self.f, self.p, self.binary = f, p, binary
        # curve entity tag == physical tag == the segment label
        self.curves = [int(t) for t in np.unique(p.labels)]

    def text(self, s: str) -> None:
        self.f.write(s.encode("utf-8"))

    def raw(self, values, dtype: np.dtype) -> None:
        self.f.write(np.asarray(values, dtype=dtype).tobytes())

    def all(self) -> None:
        self.text("$MeshFormat\n")
        if self.binary:
            self.text("4.1 1 8\n")
            self.raw([1], _INT)  # endianness check: the reader sees 1 in its own byte order
            self.text("\n$EndMeshFormat\n")
        else:
            self.text("4.1 0 8\n$EndMeshFormat\n")
        self.physical_names()
        self.entities()
        self.nodes()
        self.elements()
        if "depth" in self.p.node_data and self.p.node_data["depth"].ndim == 1:
            self.node_data("depth", self.p.node_data["depth"])
        # one line whatever pyproj prints; UTF-8 for its non-ASCII remarks ("°")
        wkt = " ".join(self.p.crs.to_wkt().split())
        self.text(f"$MeshvizCRS\n{wkt}\n$EndMeshvizCRS\n")

    def physical_names(self) -> None:
        self.text(f"$PhysicalNames\n{len(self.curves) + 1}\n")
        for t in self.curves:
            self.text(f'1 {t} "{self.p.label_name(t)}"\n')
        self.text(f'2 {SEA} "sea"\n$EndPhysicalNames\n')

    def entities(self) -> None:
        p, curves = self.p, self.curves
        boxes = {t: _bbox(p.points[np.unique(p.edges[p.labels == t])]) for t in curves}
        box = _bbox(p.points)
        self.text("$Entities\n")
        if not self.binary:
            self.text(f"0 {len(curves)} 1 0\n")
            for t in curves:
                # curveTag bbox numPhysicalTags physicalTag numBoundingPoints (no points)
                self.text(f"{t} {_fmt(boxes[t])} 1 {t} 0\n")
            bounding = " ".join(str(t) for t in curves)
            self.text(f"1 {_fmt(box)} 1 {SEA} {len(curves)} {bounding}\n$EndEntities\n")
            return
        self.raw([0, len(curves), 1, 0], _SIZE_T)
        for t in curves:
            self.raw([t], _INT)
            self.raw(boxes[t], _DOUBLE)
            self.raw([1], _SIZE_T)
            self.raw([t], _INT)
            self.raw([0], _SIZE_T)
        self.raw([1], _INT)
        self.raw(box, _DOUBLE)
        self.raw([1], _SIZE_T)
        self.raw([SEA], _INT)
        self.raw([len(curves)], _SIZE_T)
        self.raw(curves, _INT)
        self.text("\n$EndEntities\n")

    def nodes(self) -> None:
        n = self.p.n
        tags = np.arange(1, n + 1)
        x, y = self.p.points[:, 0], self.p.points[:, 1]
        self.text("$Nodes\n")
        if self.binary:
            self.raw([1, n, 1, n], _SIZE_T)
            self.raw([2, 1, 0], _INT)
            self.raw([n], _SIZE_T)
            self.raw(tags, _SIZE_T)
            self.raw(np.column_stack([x, y, np.zeros(n)]), _DOUBLE)
            self.text("\n$EndNodes\n")
            return
        self.text(f"1 {n} 1 {n}\n2 1 0 {n}\n")
        write_rows(self.f, [tags])
        write_rows(self.f, [x, y, np.zeros(n, np.uint8)])
        self.text("$EndNodes\n")

    def elements(self) -> None:
        p = self.p
        blocks = [(2, 1, 2, p.triangles)]
        blocks += [(1, t, 1, p.edges[p.labels == t]) for t in self.curves]
        total = sum(len(b[3]) for b in blocks)
        self.text("$Elements\n")
        if self.binary:
            self.raw([len(blocks), total, 1, total], _SIZE_T)
        else:
            self.text(f"{len(blocks)} {total} 1 {total}\n")
        first = 1
        for dim, entity, etype, conn in blocks:
            tags = np.arange(first, first + len(conn))
            if self.binary:
                self.raw([dim, entity, etype], _INT)
                self.raw([len(conn)], _SIZE_T)
                self.raw(np.column_stack([tags, conn + 1]), _SIZE_T)
            else:
                self.text(f"{dim} {entity} {etype} {len(conn)}\n")
                write_rows(self.f, [tags, *(conn + 1).T])
            first += len(conn)
        self.text("\n$EndElements\n" if self.binary else "$EndElements\n")

    def node_data(self, name: str, values: np.ndarray) -> None:
        n = self.p.n
        # string tag: view name; real tag: time; integer tags: time step, components, count
        self.text(f'$NodeData\n1\n"{name}"\n1\n0.0\n3\n0\n1\n{n}\n')
        if self.binary:
            rec = np.empty(n, dtype=[("tag", _INT), ("value", _DOUBLE)])
            rec["tag"] = np.arange(1, n + 1)
            rec["value"] = values
            self.f.write(rec.tobytes())
            self.text("\n$EndNodeData\n")
        else:
            write_rows(self.f, [np.arange(1, n + 1), values])
            self.text("$EndNodeData\n")


def _bbox(xy: np.ndarray) -> list[float]:
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    return [float(lo[0]), float(lo[1]), 0.0, float(hi[0]), float(hi[1]), 0.0]


def _fmt(values: list[float]) -> str:
    return " ".join(repr(v) if v else "0" for v in values)  # Python floats: repr is plain


# --------------------------------------------------------------------------------------------
# Summary reader (MSH 4.1, ASCII or binary, files from meshviz and from Gmsh). It reads the
# section headers, the node coordinates and the element block headers, not the connectivity.


def summarize(path: Path) -> dict[str, Any]:
    """Summary of an MSH 4.1 file for :func:`meshviz.core.io.read_mesh`."""
    with open(path, "rb") as fh:
        if fh.read(12) != b"$MeshFormat\n":
            raise ReadError(f"cannot read {path}: does not start with $MeshFormat "
                            "(not a Gmsh MSH file)")
        fh.seek(0)
        if not fh.seek(0, 2):
            raise ReadError(f"cannot read {path}: empty file")
        with mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) as mm:
            return _Reader(path, mm).summary()


class _Reader:
    def __init__(self, path: Path, mm: mmap.mmap):
        self.path, self.mm = path, mm
        end = mm.find(b"\n", 12)
        version, file_type, data_size = mm[12:end].decode("ascii", "replace").split()[:3]
        if not version.startswith("4.1"):
            raise ReadError(f"cannot read {path}: MSH {version}; only MSH 4.1 is supported")
        self.binary = file_type == "1"
        if self.binary and data_size != "8":
            raise ReadError(f"cannot read {path}: binary MSH with {data_size}-byte size_t")

    def section(self, name: str, required: bool = True) -> tuple[int, int] | None:
        """(start, end) byte offsets of the body of ``$name`` (after its header line)."""
        head = self.mm.find(f"\n${name}\n".encode())
        if head < 0:
            if required:
                raise ReadError(f"cannot read {self.path}: missing ${name} section")
            return None
        start = head + len(name) + 3
        end = self.mm.find(f"$End{name}".encode(), start)
        if end < 0:
            raise ReadError(f"cannot read {self.path}: section ${name} is not closed "
                            "(truncated file?)")
        return start, end

    def summary(self) -> dict[str, Any]:
        names = {}  # (dim, physical tag) -> name
        span = self.section("PhysicalNames", required=False)
        if span:
            for line in self.mm[span[0]:span[1]].decode("utf-8").splitlines()[1:]:
                if line.strip():
                    dim, tag, name = line.split(maxsplit=2)
                    names[(int(dim), int(tag))] = name.strip('"')
        curve_phys = self.curve_physicals(self.section("Entities"))
        xy = self.node_coordinates(self.section("Nodes"))
        blocks = self.element_blocks(self.section("Elements"))

        n_tri = n_lines = 0
        groups: dict[str, int] = {}
        for _dim, entity, etype, count in blocks:
            if etype == 2:
                n_tri += count
            elif etype == 1:
                n_lines += count
                for phys in curve_phys.get(entity, []):
                    key = names.get((1, phys), tag_name(phys))
                    groups[key] = groups.get(key, 0) + count
        # The kinds from the segments' names ("open-west" is open); other groups as they are.
        counts = {"coast": 0, "open": 0}
        for key, count in groups.items():
            kind = next((k for k in ("coast", "open") if key == k or key.startswith(k + "-")),
                        key)
            counts[kind] = counts.get(kind, 0) + count
        crs = None
        span = self.section("MeshvizCRS", required=False)
        if span:
            try:
                crs = pyproj.CRS.from_wkt(self.mm[span[0]:span[1]].decode("utf-8").strip()).name
            except (pyproj.exceptions.CRSError, UnicodeDecodeError):
                crs = None
        node_data = []
        pos = 0
        while (pos := self.mm.find(b"\n$NodeData\n", pos)) >= 0:
            pos += 11
            line = self.mm[pos + 2:self.mm.find(b"\n", pos + 2)]
            node_data.append(line.decode("utf-8", "replace").strip().strip('"'))
        depth = self.depth_values() if "depth" in node_data else None
        return {
            "depth_range": None if depth is None or not len(depth) else
            (float(depth.min()), float(depth.max())),
            "n_vertices": int(xy.shape[0]),
            "n_elements": n_tri,
            "n_edges": None,
            "n_boundary_edges": n_lines,
            "tag_counts": counts,
            "segment_counts": groups,
            "bbox": (tuple(float(v) for v in (xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(),
                                              xy[:, 1].max())) if len(xy) else None),
            "lonlat_bbox": None,
            "crs": crs,
            "node_data": node_data,
            "face_data": [],
            "global_attrs": {},
        }

    def depth_values(self) -> np.ndarray | None:
        """The ``depth`` view's values (the $NodeData meshviz writes: one string tag, one real,
        three integers, then ``tag value`` per node, text or binary), or None."""
        at = self.mm.find(b'$NodeData\n1\n"depth"\n')
        if at < 0:
            return None
        head = self.mm[at:at + 200].split(b"\n")
        n = int(head[8])
        start = at + sum(len(h) + 1 for h in head[:9])
        if self.binary:
            rec = np.frombuffer(self.mm, dtype=[("tag", _INT), ("value", _DOUBLE)], count=n,
                                offset=start)
            return rec["value"].copy()
        end = self.mm.find(b"$EndNodeData", start)
        return np.loadtxt(io.BytesIO(self.mm[start:end]), usecols=1, ndmin=1)

    def curve_physicals(self, span: tuple[int, int]) -> dict[int, list[int]]:
        """Curve entity tag -> physical tags, from $Entities."""
        start, _ = span
        out: dict[int, list[int]] = {}
        if not self.binary:
            lines = self.mm[span[0]:span[1]].decode("utf-8").splitlines()
            n_points, n_curves = (int(v) for v in lines[0].split()[:2])
            for line in lines[1 + n_points:1 + n_points + n_curves]:
                v = line.split()
                n_phys = int(v[7])
                out[int(v[0])] = [int(t) for t in v[8:8 + n_phys]]
            return out
        pos = start
        counts = np.frombuffer(self.mm, _SIZE_T, 4, pos)
        pos += 32
        for _ in range(int(counts[0])):  # points: tag, xyz, physicals
            pos += 4 + 24
            k = int(np.frombuffer(self.mm, _SIZE_T, 1, pos)[0])
            pos += 8 + 4 * k
        for _ in range(int(counts[1])):
            tag = int(np.frombuffer(self.mm, _INT, 1, pos)[0])
            pos += 4 + 48
            k = int(np.frombuffer(self.mm, _SIZE_T, 1, pos)[0])
            out[tag] = np.frombuffer(self.mm, _INT, k, pos + 8).tolist()
            pos += 8 + 4 * k
            k = int(np.frombuffer(self.mm, _SIZE_T, 1, pos)[0])
            pos += 8 + 4 * k
        return out

    def node_coordinates(self, span: tuple[int, int]) -> np.ndarray:
        """(n, 2) x, y of every node, from $Nodes."""
        pos, end = span
        if self.binary:
            n_blocks, n_nodes = (int(v) for v in np.frombuffer(self.mm, _SIZE_T, 2, pos))
            pos += 32
            parts = []
            for _ in range(n_blocks):
                parametric = int(np.frombuffer(self.mm, _INT, 3, pos)[2])
                count = int(np.frombuffer(self.mm, _SIZE_T, 1, pos + 12)[0])
                pos += 20 + 8 * count
                width = 3 + (0 if not parametric else 3)  # ignore parametric coordinates
                xyz = np.frombuffer(self.mm, _DOUBLE, width * count, pos).reshape(count, width)
                parts.append(xyz[:, :2])
                pos += 8 * width * count
        else:
            lines = _Lines(self.mm, pos, end)
            n_blocks, n_nodes = (int(v) for v in lines.next().split()[:2])
            parts = []
            for _ in range(n_blocks):
                _dim, _entity, parametric, count = (int(v) for v in lines.next().split())
                lines.skip(count)  # node tags
                # numpy's C parser, x and y only; no Python object per number
                block = np.loadtxt(io.BytesIO(lines.take(count)), usecols=(0, 1), ndmin=2)
                if block.shape[0] != count:
                    raise ValueError(f"a $Nodes block announces {count} nodes")
                parts.append(block)
        xy = np.concatenate(parts) if parts else np.zeros((0, 2))
        if xy.shape[0] != n_nodes:
            raise ValueError(f"$Nodes announces {n_nodes} nodes but holds {xy.shape[0]}")
        return xy

    def element_blocks(self, span: tuple[int, int]) -> list[tuple[int, int, int, int]]:
        """(dim, entity, element type, count) of each block of $Elements."""
        pos, end = span
        out = []
        if self.binary:
            n_blocks = int(np.frombuffer(self.mm, _SIZE_T, 1, pos)[0])
            pos += 32
            for _ in range(n_blocks):
                dim, entity, etype = (int(v) for v in np.frombuffer(self.mm, _INT, 3, pos))
                count = int(np.frombuffer(self.mm, _SIZE_T, 1, pos + 12)[0])
                pos += 20
                out.append((dim, entity, etype, count))
                pos += 8 * count * (1 + _NODES_PER_TYPE.get(etype, 0))
                if etype not in _NODES_PER_TYPE:
                    raise ValueError(f"element type {etype} is not supported")
            return out
        lines = _Lines(self.mm, pos, end)
        n_blocks = int(lines.next().split()[0])
        for _ in range(n_blocks):
            dim, entity, etype, count = (int(v) for v in lines.next().split())
            lines.skip(count)
            out.append((dim, entity, etype, count))
        return out


#: Nodes of the Gmsh element types a 2-D mesh holds (point, line, triangle, quadrangle).
_NODES_PER_TYPE = {15: 1, 1: 2, 2: 3, 3: 4}


class _Lines:
    """Line access to a byte range of the file; skipping lines costs one vectorised scan."""

    def __init__(self, mm: mmap.mmap, start: int, end: int):
        self.mm, self.pos, self.end = mm, start, end
        self._nl: np.ndarray | None = None
        self._i = 0

    def _newlines(self) -> np.ndarray:
        if self._nl is None:
            self._nl = self.pos + np.flatnonzero(
                np.frombuffer(self.mm, np.uint8, self.end - self.pos, self.pos) == 10)
            self._i = 0
        return self._nl

    def _advance(self, k: int) -> tuple[int, int]:
        nl = self._newlines()
        while self._i < len(nl) and nl[self._i] < self.pos:
            self._i += 1
        j = self._i + k - 1
        if k <= 0:
            return self.pos, self.pos
        if j >= len(nl):
            raise ValueError("section ends early (truncated file?)")
        start, self.pos = self.pos, int(nl[j]) + 1
        self._i = j + 1
        return start, self.pos

    def next(self) -> str:
        while True:
            a, b = self._advance(1)
            line = self.mm[a:b].decode("utf-8").strip()
            if line:
                return line

    def skip(self, k: int) -> None:
        self._advance(k)

    def take(self, k: int) -> bytes:
        a, b = self._advance(k)
        return self.mm[a:b]
