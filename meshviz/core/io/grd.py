"""The "grd" layout that ADCIRC's fort.14 and SCHISM's hgrid.gr3 / hgrid.ll share.

::

    title
    NE NP
    i x y depth                      NP lines, 1-based
    i 3 n1 n2 n3                     NE lines, counter-clockwise
    N = Number of open boundaries
    N = Total number of open boundary nodes
    n [type] = Number of nodes for open boundary k      then n node numbers, one a line
    N = Number of land boundaries
    N = Total number of land boundary nodes
    n type = Number of nodes for land boundary k        then n node numbers, one a line

The "= ..." text after the counts is a comment for the reader of the file; both models read
the counts list-directed and ignore the rest of the line.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.textfmt import write_rows


@dataclass(frozen=True)
class GrdStrings:
    """The boundary strings of a grd file.

    Attributes
    ----------
    opens, lands : lists of ((p,) int, type)
        0-based node strings in order; the type follows the count (None: none, as gr3's open
        boundaries).
    names : (open names, land names), optional
        A name per string, written after its count line's "=" comment (``... boundary 2:
        open-west``).
    """

    opens: list
    lands: list
    names: tuple | None = None


def write_grd(path: Path, title: str, xy: np.ndarray, depth: np.ndarray, triangles: np.ndarray,
              strings: GrdStrings) -> None:
    """Write the layout above, atomically.

    Parameters
    ----------
    xy : (n, 2) float
        Node coordinates as the model wants them (lon/lat or metres).
    depth : (n,) float
        Metres, positive down.
    triangles : (m, 3) int
        0-based, counter-clockwise.
    strings : GrdStrings
        The open and land strings.
    """
    opens, lands, names = strings.opens, strings.lands, strings.names
    n, m = len(xy), len(triangles)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as f:
            f.write(f"{title}\n{m} {n}\n".encode())
            write_rows(f, [np.arange(1, n + 1), xy[:, 0], xy[:, 1], depth])
            write_rows(f, [np.arange(1, m + 1), np.full(m, 3), *(triangles + 1).T])
            for kind, strings, labels in (("open", opens, names[0] if names else None),
                                          ("land", lands, names[1] if names else None)):
                f.write(f"{len(strings)} = Number of {kind} boundaries\n"
                        f"{sum(len(nodes) for nodes, _ in strings)} = Total number of {kind} "
                        "boundary nodes\n".encode())
                for k, (nodes, flag) in enumerate(strings, 1):
                    head = f"{len(nodes)}" if flag is None else f"{len(nodes)} {flag}"
                    tail = f": {labels[k - 1]}" if labels else ""
                    f.write(f"{head} = Number of nodes for {kind} boundary {k}{tail}\n".encode())
                    write_rows(f, [nodes + 1])


# --------------------------------------------------------------------------------------------
# Summary reader (``meshviz info``): fort.14, hgrid.gr3 and hgrid.ll by the layout above, from
# meshviz or from any other tool. Boundary edges are counted from the triangles (an edge of one
# triangle), so they do not depend on how a tool closes its strings.


def summarize(path: Path, geographic: bool, kind: str) -> dict:
    """Summary of a grd-layout file for :func:`meshviz.core.io.read_mesh`.

    ``geographic``: the coordinates are lon/lat (fort.14 with ICS = 2, hgrid.ll); ``kind``
    names the file in messages. Besides the keys of ``read_mesh``: ``depth_range`` ((min,
    max) m, positive down), ``strings`` (one dict per boundary string: ``kind`` "open" or
    "land", ``name`` (meshviz's, else "open k" / "land k"), ``nodes``, ``type`` (IBTYPE or
    the land flag, None for open ones)).
    """
    with open(path, "rb") as fh:
        lines = fh.read().splitlines()
    if len(lines) < 2:
        raise ValueError(f"not a {kind} file: fewer than two lines")
    head = lines[1].split()
    try:
        ne, np_ = int(head[0]), int(head[1])
    except (IndexError, ValueError):
        raise ValueError(f"line 2 is not 'NE NP' (not a {kind} file?)") from None
    if len(lines) < 2 + np_ + ne:
        raise ValueError(f"it announces {np_} nodes and {ne} elements but has "
                         f"{len(lines)} lines (truncated?)")
    import io

    nodes = np.loadtxt(io.BytesIO(b"\n".join(lines[2:2 + np_])), usecols=(1, 2, 3), ndmin=2)
    elems = np.loadtxt(io.BytesIO(b"\n".join(lines[2 + np_:2 + np_ + ne])), dtype=np.int64,
                       usecols=(1, 2, 3, 4), ndmin=2)
    if nodes.shape[0] != np_ or elems.shape[0] != ne:
        raise ValueError("node or element block is short")
    tri = elems[elems[:, 0] == 3][:, 1:] - 1
    strings = _strings(lines[2 + np_ + ne:])
    n_edges, n_boundary = _edge_counts(tri, np_)
    counts = {"open": 0, "coast": 0}
    segments: dict[str, int] = {}
    any_open = any(s["kind"] == "open" for s in strings)
    for s in strings:
        # fort.14 repeats a closed string's first node; gr3's islands and open-less mainland close without it
        closed = not s["repeats_first"] and kind != "fort.14" and s["kind"] == "land" and (
            s["type"] == 1 or not any_open)
        edges = s["nodes"] if closed else s["nodes"] - 1
        key = "open" if s["kind"] == "open" else "coast"
        counts[key] += edges
        name = s["name"].split(".")[0] if s.get("named") else key
        segments[name] = segments.get(name, 0) + edges
    title = lines[0].decode("utf-8", "replace").strip()
    xy = nodes[:, :2]
    bbox = (float(xy[:, 0].min()), float(xy[:, 0].max()), float(xy[:, 1].min()),
            float(xy[:, 1].max())) if len(xy) else None
    return {
        "n_vertices": int(np_),
        "n_elements": int(len(tri)),
        "n_edges": n_edges,
        "n_boundary_edges": n_boundary,
        "tag_counts": counts,
        "segment_counts": segments,
        "bbox": None if geographic else bbox,  # metres of a projected CRS only
        "lonlat_bbox": bbox if geographic else None,
        "crs": "WGS 84 (lon/lat)" if geographic else _crs_from_title(title),
        "node_data": ["depth"],
        "face_data": [],
        "global_attrs": {"title": title},
        "depth_range": (float(nodes[:, 2].min()), float(nodes[:, 2].max())) if np_ else None,
        "strings": [{k: v for k, v in s.items() if k not in ("named", "repeats_first")}
                    for s in strings],
    }


def _edge_counts(tri: np.ndarray, n: int) -> tuple[int, int]:
    """(all edges, boundary edges) of a triangulation (m, 3) 0-based over ``n`` nodes."""
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    key = np.sort(e.min(axis=1) * n + e.max(axis=1))
    first = np.concatenate([[True], key[1:] != key[:-1]])
    runs = np.diff(np.concatenate([np.flatnonzero(first), [len(key)]]))
    return int(first.sum()), int(np.count_nonzero(runs == 1))


def _strings(lines: list[bytes]) -> list[dict]:
    """The boundary strings after the element block (NOPE, NETA, ...; NBOU, NVEL, ...)."""
    out = []
    it = iter(lines)
    for kind in ("open", "land"):
        try:
            count = int(next(it).split()[0])
            next(it)
        except StopIteration:
            break  # a grid without boundary information (SCHISM allows it)
        for k in range(1, count + 1):
            head = next(it).decode("utf-8", "replace")
            numbers, _, comment = head.partition("=")
            values = numbers.split()
            size = int(values[0])
            ids = [int(next(it).split()[0]) for _ in range(size)]
            name = comment.rsplit(":", 1)[1].strip() if ":" in comment else f"{kind} {k}"
            out.append({"kind": kind, "name": name, "nodes": size,
                        "type": int(values[1]) if len(values) > 1 else None,
                        "named": ":" in comment,
                        "repeats_first": size > 1 and ids[0] == ids[-1]})
    return out


def crs_token(crs) -> str | None:
    """The CRS as one word pyproj parses (``EPSG:32630``), or None when it has no authority code."""
    found = crs.to_authority(min_confidence=90) if crs is not None else None
    return None if found is None else f"{found[0]}:{found[1]}"


def grd_title(crs, text: str) -> str:
    """A title line that starts with the CRS's code, then ``text``: pyschism takes the first
    word of the title that pyproj parses as the grid's CRS, and words such as a version
    number ("0.1.0") parse too, so the code comes first."""
    token = crs_token(crs)
    return (f"{token} {text}" if token else text)[:80]


def _crs_from_title(title: str) -> str | None:
    """The CRS a grd title names: its first word when pyproj parses it as an authority code
    (``EPSG:32630 meshviz grid, ...``), else the name in meshviz's older titles
    ("meshviz grid, <name>, metres, ..."), else None."""
    import pyproj

    words = title.split()
    if words and ":" in words[0]:
        try:
            return pyproj.CRS.from_user_input(words[0]).name
        except pyproj.exceptions.CRSError:
            pass
    parts = [p.strip() for p in title.split(",")]
    if len(parts) >= 3 and parts[0] == "meshviz grid" and parts[2] == "metres":
        return parts[1]
    return None
