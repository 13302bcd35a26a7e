"""Gmsh MSH 4.1 ASCII mesh files (``mesh.msh``), written by hand (no gmsh dependency).

Layout::

    $MeshFormat     4.1 0 8
    $PhysicalNames  1 1 "coast", 1 2 "open", 2 3 "sea"
    $Entities       curve 1 (physical 1, coast), curve 2 (physical 2, open),
                    surface 1 (physical 3, sea, bounded by curves 1 and 2); bounding boxes
    $Nodes          one block on surface 1 with every vertex; tag = vertex index + 1
    $Elements       triangles (type 2) on surface 1, tags 1..m in mesh order; then coast lines
                    (type 1) on curve 1 and open lines on curve 2, tags m+1.. in mesh order
    $MeshvizCRS     one line: the CRS as WKT (Gmsh and meshio skip unknown sections)

Coordinates are ``x y 0`` in metres of the mesh CRS, printed with ``repr`` so they read back
bit-exactly. A curve whose tag does not occur (e.g. a closed basin without open boundary) is
left out of every section. Node and face data are not stored: MSH views would need 1, 3 or 9
components and a 3-component metric would read as a vector.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import numpy as np
import pyproj

from meshviz.core.errors import ReadError
from meshviz.core.io import Payload, prepare_payload, tag_name
from meshviz.core.io.atomic import atomic_path
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES, Mesh

#: Physical tag of the sea surface (the curve physical tags are the boundary tags 1 and 2).
SEA = 3
_CHUNK = 100_000  # rows formatted per write: bounded memory, few Python-level calls


def write(
    path: str | os.PathLike,
    mesh: Mesh,
    *,
    node_data=None,
    face_data=None,
    attrs=None,
) -> Path:
    """Write ``mesh`` as Gmsh MSH 4.1 ASCII (see the module docstring for the layout).

    Parameters are those of :func:`meshviz.core.io.write_mesh`; ``node_data``, ``face_data``
    and ``attrs`` are validated (so every format rejects the same input) but not stored.
    Returns ``path``.

    Raises
    ------
    WriteError
        Invalid input or an I/O failure.
    """
    path = Path(path)
    p = prepare_payload(path, mesh, node_data, face_data, attrs)
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as f:
            _write_sections(f, p)
    return path


def _write_sections(f: IO[str], p: Payload) -> None:
    curves = [t for t in (COAST, OPEN) if np.any(p.tags == t)]  # curve entity tag == boundary tag
    f.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
    _physical_names(f, curves)
    _entities(f, p, curves)
    _nodes(f, p)
    _elements(f, p, curves)
    # The WKT of pyproj is one line; keep it so in case a future pyproj pretty-prints. It may
    # hold non-ASCII text (e.g. "°" in remarks), hence the UTF-8 file encoding.
    wkt = " ".join(p.crs.to_wkt().split())
    f.write(f"$MeshvizCRS\n{wkt}\n$EndMeshvizCRS\n")


def _physical_names(f: IO[str], curves: list[int]) -> None:
    f.write(f"$PhysicalNames\n{len(curves) + 1}\n")
    for t in curves:
        f.write(f'1 {t} "{TAG_NAMES[t]}"\n')
    f.write(f'2 {SEA} "sea"\n$EndPhysicalNames\n')


def _bbox_text(xy: np.ndarray) -> str:
    lo, hi = xy.min(axis=0).tolist(), xy.max(axis=0).tolist()  # Python floats: repr is plain
    return f"{lo[0]!r} {lo[1]!r} 0 {hi[0]!r} {hi[1]!r} 0"


def _entities(f: IO[str], p: Payload, curves: list[int]) -> None:
    f.write(f"$Entities\n0 {len(curves)} 1 0\n")
    for t in curves:
        used = np.unique(p.edges[p.tags == t])
        # curveTag bbox numPhysicalTags physicalTag numBoundingPoints (no point entities)
        f.write(f"{t} {_bbox_text(p.points[used])} 1 {t} 0\n")
    bounding = " ".join(str(t) for t in curves)
    f.write(f"1 {_bbox_text(p.points)} 1 {SEA} {len(curves)} {bounding}\n$EndEntities\n")


def _nodes(f: IO[str], p: Payload) -> None:
    n = p.n
    f.write(f"$Nodes\n1 {n} 1 {n}\n2 1 0 {n}\n")
    tags = np.arange(1, n + 1)
    for lo in range(0, n, _CHUNK):
        f.write("".join(f"{t}\n" for t in tags[lo:lo + _CHUNK].tolist()))
    for lo in range(0, n, _CHUNK):
        rows = p.points[lo:lo + _CHUNK].tolist()
        f.write("".join(f"{x!r} {y!r} 0\n" for x, y in rows))
    f.write("$EndNodes\n")


def _elements(f: IO[str], p: Payload, curves: list[int]) -> None:
    blocks: list[tuple[int, int, int, np.ndarray]] = [(2, 1, 2, p.triangles)]
    blocks += [(1, t, 1, p.edges[p.tags == t]) for t in curves]
    total = sum(len(b[3]) for b in blocks)
    f.write(f"$Elements\n{len(blocks)} {total} 1 {total}\n")
    first = 1
    for dim, entity, etype, conn in blocks:
        f.write(f"{dim} {entity} {etype} {len(conn)}\n")
        for row in _element_rows(conn, first):
            f.write(row)
        first += len(conn)
    f.write("$EndElements\n")


def _element_rows(conn: np.ndarray, first: int) -> Iterator[str]:
    """Text of ``elementTag nodeTag...`` lines, in chunks; node tags are 1-based."""
    width = conn.shape[1]
    fmt = " ".join(["{}"] * (width + 1)) + "\n"
    for lo in range(0, len(conn), _CHUNK):
        block = np.column_stack([np.arange(first + lo, first + lo + len(conn[lo:lo + _CHUNK])),
                                 conn[lo:lo + _CHUNK] + 1])
        yield "".join(fmt.format(*r) for r in block.tolist())


# --------------------------------------------------------------------------------------------
# Summary reader (MSH 4.1 ASCII; enough of the format for files from meshviz and from Gmsh)


def summarize(path: Path) -> dict[str, Any]:
    """Summary of an MSH 4.1 ASCII file for :func:`meshviz.core.io.read_mesh`."""
    sections = _read_sections(path)
    fmt = sections.get("MeshFormat")
    if not fmt:
        raise ReadError(f"cannot read {path}: no $MeshFormat section (not a Gmsh MSH file)")
    version, file_type = fmt[0].split()[:2]
    if not version.startswith("4.1") or file_type != "0":
        kind = "binary" if file_type != "0" else "ASCII"
        raise ReadError(f"cannot read {path}: MSH {version} {kind}; "
                        "only MSH 4.1 ASCII is supported")
    for required in ("Entities", "Nodes", "Elements"):
        if required not in sections:
            raise ReadError(f"cannot read {path}: missing ${required} section")

    names = {}  # (dim, physical tag) -> name
    for line in sections.get("PhysicalNames", [])[1:]:
        dim, tag, name = line.split(maxsplit=2)
        names[(int(dim), int(tag))] = name.strip('"')
    curve_phys = _curve_physicals(sections["Entities"])
    xy = _node_coordinates(sections["Nodes"])

    n_tri = n_lines = 0
    counts = {name: 0 for name in TAG_NAMES.values()}
    lines = iter(sections["Elements"])
    n_blocks = int(next(lines).split()[0])
    for _ in range(n_blocks):
        dim, entity, etype, count = (int(v) for v in next(lines).split())
        for _ in range(count):
            next(lines)
        if etype == 2:
            n_tri += count
        elif etype == 1:
            n_lines += count
            for phys in curve_phys.get(entity, []):
                key = names.get((1, phys), tag_name(phys))
                counts[key] = counts.get(key, 0) + count

    crs = None
    if sections.get("MeshvizCRS"):
        try:
            crs = pyproj.CRS.from_wkt(sections["MeshvizCRS"][0]).name
        except pyproj.exceptions.CRSError:
            crs = None
    return {
        "n_vertices": int(xy.shape[0]),
        "n_elements": n_tri,
        "n_boundary_edges": n_lines,
        "tag_counts": counts,
        "bbox": (tuple(float(v) for v in (*xy.min(axis=0), *xy.max(axis=0)))
                 if len(xy) else None),
        "lonlat_bbox": None,
        "crs": crs,
        "node_data": [],
        "face_data": [],
        "global_attrs": {},
    }


def _read_sections(path: Path) -> dict[str, list[str]]:
    """``{"Nodes": [non-empty lines between $Nodes and $EndNodes], ...}``."""
    sections: dict[str, list[str]] = {}
    current: list[str] | None = None
    name = ""
    with open(path, encoding="utf-8", errors="strict") as f:
        first = True
        for raw in f:
            line = raw.strip()
            if first and line and line != "$MeshFormat":
                raise ReadError(f"cannot read {path}: does not start with $MeshFormat "
                                "(not a Gmsh MSH ASCII file)")
            first = first and not line
            if line.startswith("$End"):
                if current is None or line[4:] != name:
                    raise ReadError(f"cannot read {path}: unexpected {line}")
                sections[name] = current
                current = None
            elif line.startswith("$") and current is None:
                name, current = line[1:], []
            elif current is not None and line:
                current.append(line)
    if current is not None:
        raise ReadError(f"cannot read {path}: section ${name} is not closed (truncated file?)")
    return sections


def _curve_physicals(lines: list[str]) -> dict[int, list[int]]:
    """Curve entity tag -> physical tags, from the $Entities lines."""
    n_points, n_curves = (int(v) for v in lines[0].split()[:2])
    out = {}
    for line in lines[1 + n_points:1 + n_points + n_curves]:
        v = line.split()
        n_phys = int(v[7])
        out[int(v[0])] = [int(t) for t in v[8:8 + n_phys]]
    return out


def _node_coordinates(lines: list[str]) -> np.ndarray:
    """(n, 2) x, y of every node, from the $Nodes lines."""
    it = iter(lines)
    n_blocks, n_nodes = (int(v) for v in next(it).split()[:2])
    xy = []
    for _ in range(n_blocks):
        _dim, _entity, _parametric, count = (int(v) for v in next(it).split())
        for _ in range(count):
            next(it)  # node tags
        for _ in range(count):
            xy.append(next(it).split()[:2])  # parametric coordinates follow x y z; ignored
    a = np.array(xy, dtype=float).reshape(-1, 2)
    if a.shape[0] != n_nodes:
        raise ValueError(f"$Nodes announces {n_nodes} nodes but holds {a.shape[0]}")
    return a
