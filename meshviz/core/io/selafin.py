"""TELEMAC SELAFIN geometry files (``mesh.slf``), in double precision ("SERAFIND").

Layout (big-endian Fortran sequential records, each framed by its byte count)::

    title          80 bytes: 72 of title, then "SERAFIND"
    NBV1 NBV2      1 0: one variable
    name + unit    32 bytes: "BOTTOM" and "M", 16 each
    IPARAM         10 ints, all 0 but IPARAM(1) = 1 (no origin offset, 2-D, no date)
    NELEM NPOIN NDP 1
    IKLE           NELEM x 3 ints, 1-based, counter-clockwise
    IPOBO          NPOIN ints: each node's rank on the boundary (the .cli's K), 0 inside
    X, Y           NPOIN doubles each, metres of the mesh CRS
    time           one double, 0
    BOTTOM         NPOIN doubles: bottom elevation, m, positive up = -depth

TELEMAC reads the geometry in double precision when the title ends in SERAFIND: projected
coordinates in metres lose half a metre at 6 000 km in single precision. SELAFIN has no CRS:
the title names it (``EPSG:32630``, then its name). Depths are raised to the payload's
``min_depth`` first. The boundary node order (IPOBO) is that of :mod:`.telemac_cli`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from meshviz.core.errors import ReadError
from meshviz.core.io.atomic import atomic_path
from meshviz.core.io.grd import crs_token
from meshviz.core.io.payload import Payload
from meshviz.core.io.telemac_cli import boundary_nodes

#: The bottom elevation's name and unit, as TELEMAC's geometry files call it.
BOTTOM = ("BOTTOM", "M")
_INT, _REAL = np.dtype(">i4"), np.dtype(">f8")


def _record(f, payload: bytes) -> None:
    size = np.array([len(payload)], _INT).tobytes()
    f.write(size)
    f.write(payload)
    f.write(size)


def title_of(p: Payload) -> str:
    """72 characters: the CRS code and name (SELAFIN has no other place for the CRS)."""
    token = crs_token(p.crs)
    return f"{token + ' ' if token else ''}{p.crs.name} meshviz geometry"[:72]


def write(p: Payload) -> Path:
    """Write a Mesh payload as a SELAFIN geometry; ``node_data["depth"]`` (m, positive down)
    is required."""
    depth = p.model_depth("the SELAFIN geometry")
    nodes, _ = boundary_nodes(p)
    ipobo = np.zeros(p.n, np.int64)
    ipobo[nodes] = np.arange(1, len(nodes) + 1)
    with atomic_path(p.path) as tmp:
        with open(tmp, "wb") as f:
            _record(f, (title_of(p).ljust(72) + "SERAFIND").encode("ascii", "replace"))
            _record(f, np.array([1, 0], _INT).tobytes())
            _record(f, (BOTTOM[0].ljust(16) + BOTTOM[1].ljust(16)).encode())
            _record(f, np.array([1] + [0] * 9, _INT).tobytes())
            _record(f, np.array([p.m, p.n, 3, 1], _INT).tobytes())
            _record(f, (p.triangles + 1).astype(_INT).tobytes())
            _record(f, ipobo.astype(_INT).tobytes())
            _record(f, p.points[:, 0].astype(_REAL).tobytes())
            _record(f, p.points[:, 1].astype(_REAL).tobytes())
            _record(f, np.array([0.0], _REAL).tobytes())
            _record(f, (-depth + 0.0).astype(_REAL).tobytes())
    return p.path


def summarize(path: Path) -> dict:
    """Summary of a SELAFIN file's geometry and first time step for
    :func:`meshviz.core.io.read_mesh` (single or double precision)."""
    import pyproj

    from meshviz.core.io.grd import _edge_counts

    data = memoryview(path.read_bytes())
    records, at = [], 0
    while at < len(data) and len(records) < 11:
        size = int(np.frombuffer(data, _INT, 1, at)[0])
        records.append(data[at + 4:at + 4 + size])
        at += size + 8
    if len(records) < 10 or len(records[0]) != 80:
        raise ReadError(f"cannot read {path}: not a SELAFIN file (no 80-byte title record)")
    title = bytes(records[0]).decode("ascii", "replace")
    real = _REAL if title[72:] == "SERAFIND" else np.dtype(">f4")
    nvar = int(np.frombuffer(records[1], _INT)[0])
    names = [bytes(records[2 + k][:16]).decode("ascii", "replace").strip() for k in range(nvar)]
    params = np.frombuffer(records[2 + nvar], _INT)
    k = 3 + nvar + (1 if params[9] == 1 else 0)
    nelem, npoin, ndp, _ = np.frombuffer(records[k], _INT).tolist()
    ikle = np.frombuffer(records[k + 1], _INT).reshape(nelem, ndp).astype(np.int64) - 1
    ipobo = np.frombuffer(records[k + 2], _INT)
    x, y = (np.frombuffer(records[k + 3 + i], real).astype(float) for i in (0, 1))
    n_edges, n_boundary = _edge_counts(ikle, npoin)
    depth_range = None
    if BOTTOM[0] in names and len(records) > k + 6 + names.index(BOTTOM[0]):
        z = np.frombuffer(records[k + 6 + names.index(BOTTOM[0])], real)
        depth_range = (float(-z.max()), float(-z.min()))
    words = title.split()
    try:
        crs = pyproj.CRS.from_user_input(words[0]).name if words and ":" in words[0] else None
    except pyproj.exceptions.CRSError:
        crs = None
    return {
        "n_vertices": npoin, "n_elements": nelem, "n_edges": n_edges,
        "n_boundary_edges": n_boundary, "tag_counts": {}, "segment_counts": {},
        "bbox": (float(x.min()), float(x.max()), float(y.min()), float(y.max())),
        "lonlat_bbox": None, "crs": crs, "node_data": names, "face_data": [],
        "global_attrs": {"title": title[:72].strip()}, "depth_range": depth_range,
        "n_boundary_nodes": int(np.count_nonzero(ipobo)),
    }
