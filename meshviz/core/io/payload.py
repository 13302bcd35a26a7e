"""What every writer receives: a validated :class:`Payload` of points, cell blocks and data.

A payload is built either from a :class:`~meshviz.core.mesh.Mesh` (:func:`prepare_payload`: the
triangles are the one cell block, the tagged boundary edges and lon/lat come along) or from bare
arrays (:func:`payload_from_arrays`: any points of dimension 2 or 3 and any cell blocks, e.g. the
prisms of an extruded mesh). Validation happens here once, so every format refuses the same
input with the same message, and nothing is written when it fails.

Data and attributes
-------------------
``node_data`` maps a name to a ``(n,)`` or ``(n, k)`` numeric array (one row per vertex);
``face_data`` a name to a ``(m,)`` or ``(m, k)`` array (one row per triangle) or, for several
cell blocks, a list of per-block arrays. Names are identifiers (``[A-Za-z_][A-Za-z0-9_]*``),
unique across both dicts. ``"metric"`` is special: it must be ``(n, 3)`` holding
``[m11, m12, m22]`` in m⁻². Arrays keep the dtype they are given (the writers store float32 as
float32), booleans become int8.

``attrs`` is an optional dict of dicts::

    attrs = {
        "global": {"title": "...", "parameters": json.dumps(params)},   # file attributes
        "beta": {"long_name": "shape gauge (eq. 8)", "units": "1"},     # per data array
    }

Every key other than ``"global"`` must name an entry of ``node_data`` or ``face_data``. Values
are strings, numbers or sequences of numbers; dicts and other sequences are stored as JSON text.
Defaults exist for ``metric``, ``beta``, ``depth``, ``h_par`` and ``h_perp``
(:data:`DEFAULT_ATTRS`) and are overridden key by key.
"""

from __future__ import annotations

import dataclasses
import json
import re
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyproj

from meshviz.core.errors import WriteError
from meshviz.core.errors import one_line as _one_line
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES, Mesh

#: Nodes per cell of each cell-block name (meshio's names; VTK's wedge is a 6-node prism).
CELL_NODES = {"vertex": 1, "line": 2, "triangle": 3, "quad": 4, "tetra": 4, "pyramid": 5,
              "wedge": 6, "hexahedron": 8}

#: Default attributes of the well-known data arrays (the caller's ``attrs`` override them).
DEFAULT_ATTRS: dict[str, dict[str, str]] = {
    "metric": {"long_name": "metric tensor [m11, m12, m22] (Legrand et al. 2007, eq. 2)",
               "units": "m-2"},
    "beta": {"long_name": "shape gauge beta (Legrand et al. 2007, eq. 8)", "units": "1"},
    "depth": {"standard_name": "sea_floor_depth_below_geoid",
              "long_name": "water depth D at the vertex", "units": "m", "positive": "down"},
    "h_par": {"long_name": "target size along the isobaths h_par (eq. 6)", "units": "m"},
    "h_perp": {"long_name": "target size across the isobaths h_perp (eq. 7)", "units": "m"},
}

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
#: Every edge of each mesh written in this process (a mesh is hashed by identity).
_EDGES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: A boundary label's name: one word (CF flag_meanings are blank-separated words).
_LABEL = re.compile(r"[A-Za-z0-9_.+@-]+\Z")
# names a user's data cannot take: the writers store their own there (mesh_node_x, VTU's lon/lat, ...)
_RESERVED_NODE = {"x", "y", "lon", "lat"}
_RESERVED_FACE = {"nodes", "boundary_tag", "boundary_segment"}


@dataclass(frozen=True, eq=False)
class Payload:
    """Validated, normalised writer input.

    Attributes
    ----------
    path : pathlib.Path
        The file being written (for messages).
    points : (n, 2) or (n, 3) float64
        Vertex coordinates, metres of ``crs``.
    cells : dict of str to (m_b, k_b) int64
        Cell blocks in file order, keyed by :data:`CELL_NODES` names; 0-based vertex indices.
    edges : (k, 2) int64
        0-based vertex indices of the boundary edges (empty when there are none).
    tags : (k,) int8
        :data:`~meshviz.core.mesh.COAST` or :data:`~meshviz.core.mesh.OPEN` per edge.
    crs : pyproj.CRS or None
        CRS of ``points`` (None: unknown).
    lonlat : (n, 2) float64 or None
        Vertex longitude / latitude, degrees.
    node_data : dict of str to ndarray
        ``(n,)`` / ``(n, k)`` arrays.
    cell_data : dict of str to list of ndarray
        One ``(m_b,)`` / ``(m_b, k)`` array per cell block.
    global_attrs : dict of str to Any
        File attributes given by the caller (already JSON-encoded where needed).
    var_attrs : dict of str to dict
        Attributes per data name: :data:`DEFAULT_ATTRS` updated with the caller's.
    source : Mesh or None
        The mesh the payload was made from (:func:`prepare_payload`), for what only a mesh
        knows (its unique edges).
    labels : (k,) int32
        The boundary segment of each edge (:attr:`Mesh.boundary_labels`; the tags when the
        mesh has none): what the model formats split their node strings by, and the Gmsh
        physical groups and UGRID segment flags.
    label_names : dict of int to str
        The name of each label ("coast", "open-west", "open-100" ...).
    min_depth : float or None
        Depths shallower than this, m, are written as it by the model formats (fort.14,
        hgrid.gr3 / .ll, 2DM); None: as they are (``write_mesh(min_depth=...)``).
    """

    path: Path
    points: np.ndarray
    cells: dict[str, np.ndarray]
    edges: np.ndarray
    tags: np.ndarray
    crs: pyproj.CRS | None
    lonlat: np.ndarray | None
    node_data: dict[str, np.ndarray]
    cell_data: dict[str, list[np.ndarray]]
    global_attrs: dict[str, Any]
    var_attrs: dict[str, dict[str, Any]]
    source: Mesh | None = None
    labels: np.ndarray | None = None
    label_names: dict | None = None
    min_depth: float | None = None

    def __post_init__(self) -> None:
        if self.labels is None:
            object.__setattr__(self, "labels", np.asarray(self.tags, np.int32))
        if self.label_names is None:
            object.__setattr__(self, "label_names",
                               {int(t): tag_name(t) for t in np.unique(self.labels)})

    def model_depth(self, why: str) -> np.ndarray:
        """``node_data["depth"]`` as (n,) float64, raised to :attr:`min_depth` where it is
        shallower (the depth a model grid gets), or a WriteError saying why it is needed."""
        depth = self.require_node_data("depth", why)
        return depth if self.min_depth is None else np.maximum(depth, self.min_depth)

    def label_name(self, label: int) -> str:
        return self.label_names.get(int(label), str(int(label)))

    def all_edges(self) -> np.ndarray:
        """Every edge of the source mesh, (e, 2) as :meth:`Mesh.edges` gives them; sorted once
        per mesh in this process (mesh.nc and the D-Flow FM net file both list them)."""
        mesh = self.mesh
        edges = _EDGES.get(mesh)
        if edges is None:
            edges = _EDGES[mesh] = mesh.edges()
        return edges

    @property
    def mesh(self) -> Mesh:
        """The source mesh; WriteError for a payload made from bare arrays."""
        if self.source is None:
            raise self.fail("this format needs a Mesh, not bare arrays")
        return self.source

    @property
    def n(self) -> int:
        return int(self.points.shape[0])

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3) int64, the triangle block; WriteError if the payload has other cells."""
        if list(self.cells) != ["triangle"]:
            raise self.fail(f"this format holds triangles only, got cell blocks {list(self.cells)}")
        return self.cells["triangle"]

    @property
    def m(self) -> int:
        return int(self.triangles.shape[0])

    @property
    def face_data(self) -> dict[str, np.ndarray]:
        """Per-triangle data of a triangle-only payload, ``{name: (m,) or (m, k)}``."""
        self.triangles  # noqa: B018 - validates that there is a single triangle block
        return {name: blocks[0] for name, blocks in self.cell_data.items()}

    def fail(self, msg: str) -> WriteError:
        return WriteError(f"cannot write {self.path}: {msg}")

    def require_node_data(self, name: str, why: str) -> np.ndarray:
        """``node_data[name]`` as (n,) float64, or a WriteError saying why the format needs it."""
        a = self.node_data.get(name)
        if a is None or a.ndim != 1:
            raise self.fail(f"{why} needs node_data[{name!r}], a (n,) array")
        return a.astype(np.float64, copy=False)


def prepare_payload(
    path: Path,
    mesh: Mesh,
    node_data: Mapping[str, np.ndarray] | None = None,
    face_data: Mapping[str, np.ndarray] | None = None,
    attrs: Mapping[str, Mapping[str, Any]] | None = None,
    min_depth: float | None = None,
) -> Payload:
    """Validate a mesh and its data and return them as a triangle-only Payload; nothing is written.

    ``min_depth`` (m): the model formats write depths shallower than it as it.

    Raises
    ------
    WriteError
        Naming ``path`` and the offending array: wrong shape or dtype, non-finite coordinates,
        vertex index out of range, unknown boundary tag, bad data name or attribute.
    """
    path = Path(path)

    def fail(msg: str) -> WriteError:
        return WriteError(f"cannot write {path}: {msg}")

    points = _points(mesh.points, "mesh.points", (2,), fail)
    n = points.shape[0]
    lonlat = _float_array(mesh.lonlat, "mesh.lonlat", fail)
    if lonlat.shape != (n, 2):
        raise fail(f"mesh.lonlat has shape {lonlat.shape}, expected ({n}, 2)")
    if not np.isfinite(lonlat).all():
        raise fail("mesh.lonlat contains NaN or infinite values")
    triangles = _index_array(mesh.triangles, "mesh.triangles", 3, n, fail)
    if triangles.shape[0] == 0:
        raise fail("mesh has no triangles")
    edges = _index_array(mesh.boundary_edges, "mesh.boundary_edges", 2, n, fail)
    if edges.shape[0] == 0:
        raise fail("mesh has no boundary edges")
    tags = np.asarray(mesh.boundary_tags)
    if tags.shape != (edges.shape[0],) or tags.dtype.kind not in "iu":
        raise fail(f"mesh.boundary_tags has shape {tags.shape} and dtype {tags.dtype}, "
                   f"expected ({edges.shape[0]},) integers")
    bad = ~np.isin(tags, (COAST, OPEN))
    if bad.any():
        raise fail(f"mesh.boundary_tags has values {sorted(set(tags[bad].tolist()))[:5]}, "
                   f"expected {COAST} (coast) or {OPEN} (open)")
    labels = mesh.boundary_labels
    names = None
    if labels is not None:
        labels = np.asarray(labels)
        if labels.shape != tags.shape or labels.dtype.kind not in "iu":
            raise fail(f"mesh.boundary_labels has shape {labels.shape} and dtype {labels.dtype}, "
                       f"expected ({edges.shape[0]},) integers")
        if labels.size and not (0 < labels.min() and labels.max() < 2**31):
            raise fail("mesh.boundary_labels must be positive 32-bit integers")
        labels = labels.astype(np.int32)
        names = {int(k): str(v) for k, v in (mesh.label_names or {}).items()}
        for k in np.unique(labels).tolist():
            names.setdefault(int(k), str(k))
        bad_names = [v for v in names.values() if not _LABEL.match(v)]
        if bad_names:
            raise fail(f"boundary label names must be words of letters, digits, '-', '_' or "
                       f"'.', got {bad_names[:3]}")
    crs = _crs(mesh.crs, fail)
    cells = {"triangle": triangles}
    nodes = _node_dict(node_data, n, fail)
    faces = _cell_dict(face_data, cells, "face_data", fail)
    if min_depth is not None and not (np.isfinite(min_depth) and min_depth >= 0):
        raise fail(f"min_depth must be a depth ≥ 0 m, got {min_depth!r}")
    fields = {"points": points, "cells": cells, "edges": edges, "tags": tags.astype(np.int8),
              "crs": crs, "lonlat": lonlat, "node_data": nodes, "cell_data": faces,
              "source": mesh}
    return dataclasses.replace(_finish(path, fields, attrs, fail), labels=labels,
                               label_names=names,
                               min_depth=None if min_depth is None else float(min_depth))


def payload_from_arrays(
    path: Path,
    points: np.ndarray,
    cells: Mapping[str, np.ndarray],
    point_data: Mapping[str, np.ndarray] | None = None,
    cell_data: Mapping[str, Any] | None = None,
    attrs: Mapping[str, Mapping[str, Any]] | None = None,
    crs=None,
) -> Payload:
    """A Payload from bare arrays: ``points`` (n, 2|3), ``cells`` {block name: (m_b, k_b)}.

    ``cell_data`` values are either a list of per-block arrays (one per entry of ``cells``, in
    its order) or one array over all cells, blocks concatenated in that order. There are no
    boundary edges and no lon/lat.

    Raises
    ------
    WriteError
        As :func:`prepare_payload`; also an unknown block name or a block of the wrong width.
    """
    path = Path(path)

    def fail(msg: str) -> WriteError:
        return WriteError(f"cannot write {path}: {msg}")

    pts = _points(points, "points", (2, 3), fail)
    n = pts.shape[0]
    if not isinstance(cells, Mapping) or not cells:
        raise fail("cells must be a non-empty dict of cell blocks, e.g. {'triangle': (m, 3)}")
    blocks = {}
    for name, conn in cells.items():
        if name not in CELL_NODES:
            raise fail(f"unknown cell block {name!r} (known: {', '.join(CELL_NODES)})")
        blocks[name] = _index_array(conn, f"cells[{name!r}]", CELL_NODES[name], n, fail)
    nodes = _node_dict(point_data, n, fail)
    faces = _cell_dict(cell_data, blocks, "cell_data", fail)
    fields = {"points": pts, "cells": blocks, "edges": np.zeros((0, 2), np.int64),
              "tags": np.zeros(0, np.int8), "crs": None if crs is None else _crs(crs, fail),
              "lonlat": None, "node_data": nodes, "cell_data": faces}
    return _finish(path, fields, attrs, fail)


def _finish(path: Path, fields: dict, attrs, fail) -> Payload:
    """The Payload of validated ``fields`` (every attribute but the attributes and the
    labels), once the data names and ``attrs`` are checked."""
    nodes, faces = fields["node_data"], fields["cell_data"]
    both = nodes.keys() & faces.keys()
    if both:
        raise fail(f"data name(s) {sorted(both)} used in both node and cell data")
    # in the data's own order (a set's order changes with the process's string hashing)
    global_attrs, var_attrs = _attrs(attrs, [*nodes, *faces], fail)
    return Payload(path=path, global_attrs=global_attrs, var_attrs=var_attrs, **fields)


def one_line(exc: BaseException) -> str:
    """``str(exc)`` on one line (parsers and netCDF can produce multi-line text), else its type."""
    return _one_line(exc) or type(exc).__name__


def tag_name(tag: int) -> str:
    """Name of a boundary tag ("coast", "open"), or the number as text for foreign tags."""
    return TAG_NAMES.get(int(tag), str(int(tag)))


# --------------------------------------------------------------------------------------------
# validation helpers


def _crs(value, fail) -> pyproj.CRS:
    try:
        return pyproj.CRS.from_user_input(value)
    except pyproj.exceptions.CRSError as exc:
        raise fail(f"the CRS is not valid ({one_line(exc)})") from exc


def _points(a, name: str, dims: tuple[int, ...], fail) -> np.ndarray:
    points = _float_array(a, name, fail)
    if points.ndim != 2 or points.shape[1] not in dims or points.shape[0] < 3:
        width = " or ".join(str(d) for d in dims)
        raise fail(f"{name} has shape {points.shape}, expected (n >= 3, {width})")
    if not np.isfinite(points).all():
        raise fail(f"{name} contains NaN or infinite values")
    return points


def _float_array(a, name: str, fail) -> np.ndarray:
    a = np.asarray(a)
    if a.dtype.kind not in "fiu":
        raise fail(f"{name} has dtype {a.dtype}, expected float")
    return np.ascontiguousarray(a, dtype=np.float64)


def _index_array(a, name: str, width: int, n: int, fail) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim != 2 or a.shape[1] != width or a.dtype.kind not in "iu":
        raise fail(f"{name} has shape {a.shape} and dtype {a.dtype}, "
                   f"expected (*, {width}) integers")
    if a.size and (a.min() < 0 or a.max() >= n):
        raise fail(f"{name} has vertex indices in [{a.min()}, {a.max()}], expected [0, {n - 1}]")
    return np.ascontiguousarray(a, dtype=np.int64)


def _data_array(value, where: str, rows: int, sym: str, fail) -> np.ndarray:
    a = np.asarray(value)
    if a.dtype.kind == "b":
        a = a.astype(np.int8)  # netCDF and VTK have no boolean type
    if a.dtype.kind not in "fiu":
        raise fail(f"{where} has dtype {a.dtype}, expected numbers")
    if a.ndim not in (1, 2) or a.shape[0] != rows or (a.ndim == 2 and a.shape[1] == 0):
        raise fail(f"{where} has shape {a.shape}, expected ({sym}={rows},) or ({sym}={rows}, k)")
    return np.ascontiguousarray(a)


def _check_name(name, what: str, reserved: set[str], fail) -> None:
    if not isinstance(name, str) or not _NAME.match(name):
        raise fail(f"{what} name {name!r} is not an identifier ([A-Za-z_][A-Za-z0-9_]*)")
    if name in reserved:
        raise fail(f"{what} name {name!r} is reserved (used by the writers)")


def _node_dict(data, n: int, fail) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name, value in (data or {}).items():
        _check_name(name, "node_data", _RESERVED_NODE, fail)
        out[name] = _data_array(value, f"node_data[{name!r}]", n, "n", fail)
    if "metric" in out and out["metric"].shape != (n, 3):
        raise fail(f"node_data['metric'] has shape {out['metric'].shape}, expected ({n}, 3) "
                   "[m11, m12, m22]")
    return out


def _cell_dict(data, cells: dict[str, np.ndarray], what: str, fail) -> dict[str, list]:
    sizes = [len(c) for c in cells.values()]
    total = sum(sizes)
    out: dict[str, list[np.ndarray]] = {}
    for name, value in (data or {}).items():
        _check_name(name, what, _RESERVED_FACE, fail)
        if isinstance(value, Sequence) and not isinstance(value, np.ndarray) and len(value) and \
                all(isinstance(v, np.ndarray) for v in value):
            if len(value) != len(sizes):
                raise fail(f"{what}[{name!r}] has {len(value)} blocks, expected {len(sizes)} "
                           f"(one per cell block: {', '.join(cells)})")
            out[name] = [_data_array(v, f"{what}[{name!r}][{i}]", s, "m", fail)
                         for i, (v, s) in enumerate(zip(value, sizes))]
        else:
            a = _data_array(value, f"{what}[{name!r}]", total, "m", fail)
            out[name] = np.split(a, np.cumsum(sizes)[:-1]) if len(sizes) > 1 else [a]
    return out


def _attrs(attrs, names: list[str], fail) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    attrs = dict(attrs or {})
    unknown = set(attrs) - set(names) - {"global"}
    if unknown:
        raise fail(f"attrs has entries {sorted(unknown)} that match no node or cell data name")
    global_attrs = _attr_values(attrs.get("global") or {}, "attrs['global']", fail)
    var_attrs = {}
    for name in names:
        merged = dict(DEFAULT_ATTRS.get(name, {}))
        merged.update(_attr_values(attrs.get(name) or {}, f"attrs[{name!r}]", fail))
        var_attrs[name] = merged
    return global_attrs, var_attrs


def _attr_values(d, where: str, fail) -> dict[str, Any]:
    if not isinstance(d, Mapping):
        raise fail(f"{where} must be a dict, got {type(d).__name__}")
    out = {}
    for key, value in d.items():
        if not isinstance(key, str) or not _NAME.match(key):
            raise fail(f"{where} key {key!r} is not an identifier")
        out[key] = _attr_value(value, f"{where}[{key!r}]", fail)
    return out


def _attr_value(v, where: str, fail):
    """A netCDF-storable attribute value: str, int, float, or a 1-D numeric array."""
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (str, int, float, np.integer, np.floating)):
        return v
    if isinstance(v, (list, tuple, np.ndarray)):
        a = np.asarray(v)
        if a.ndim == 1 and a.size and a.dtype.kind in "fiu":
            return a
    try:
        return json.dumps(v.tolist() if isinstance(v, np.ndarray) else v)
    except (TypeError, ValueError) as exc:
        raise fail(f"{where} cannot be stored as an attribute ({one_line(exc)})") from exc
