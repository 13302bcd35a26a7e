"""Mesh writers (UGRID netCDF, Gmsh MSH 4.1, VTK XML) and the summary reader of ``meshviz info``.

Use :func:`write_mesh` / :func:`read_mesh`; the format is chosen by the file suffix
(:data:`SUFFIXES`). Every writer goes through :func:`~meshviz.core.io.atomic.atomic_path`, so a
failure leaves neither a partial output nor a temporary file, and any existing file is kept.

Data and attributes
-------------------
``node_data`` maps a name to a ``(n,)`` or ``(n, k)`` numeric array (one row per vertex),
``face_data`` a name to a ``(m,)`` or ``(m, k)`` array (one row per triangle). Names are
identifiers (``[A-Za-z_][A-Za-z0-9_]*``), unique across both dicts. ``"metric"`` is special: it
must be ``(n, 3)`` holding ``[m11, m12, m22]`` in m⁻².

``attrs`` is an optional dict of dicts::

    attrs = {
        "global": {"title": "...", "parameters": json.dumps(params)},   # file attributes
        "beta": {"long_name": "shape gauge (eq. 8)", "units": "1"},     # per data array
    }

Every key other than ``"global"`` must name an entry of ``node_data`` or ``face_data``. Values
are strings, numbers or sequences of numbers; dicts and other sequences are stored as JSON text.
Defaults exist for ``metric`` and ``beta`` (:data:`DEFAULT_ATTRS`) and are overridden key by key.
Only the netCDF writer stores attributes; MSH and VTU have no place for them.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pyproj

from meshviz.core.errors import ReadError, WriteError
from meshviz.core.errors import one_line as _one_line
from meshviz.core.mesh import COAST, OPEN, TAG_NAMES, Mesh

__all__ = ["SUFFIXES", "DEFAULT_ATTRS", "Payload", "prepare_payload", "read_mesh", "write_mesh"]

#: File suffix -> format name. Writer modules are imported lazily (they import this package).
SUFFIXES = {".nc": "ugrid", ".msh": "msh", ".vtu": "vtu"}

#: Default attributes of the well-known data arrays (the caller's ``attrs`` override them).
DEFAULT_ATTRS: dict[str, dict[str, str]] = {
    "metric": {"long_name": "metric tensor [m11, m12, m22]", "units": "m-2"},
    "beta": {"long_name": "shape gauge beta (Legrand et al. 2007, eq. 8)", "units": "1"},
}

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# Names that would collide with what the writers store themselves (mesh_node_x, ..., the VTU
# point arrays lon/lat, mesh_face_nodes and the VTU cell array boundary_tag).
_RESERVED_NODE = {"x", "y", "lon", "lat"}
_RESERVED_FACE = {"nodes", "boundary_tag"}


@dataclass(frozen=True, eq=False)
class Payload:
    """Validated, normalised writer input.

    Attributes
    ----------
    points : (n, 2) float64
        Vertex coordinates, metres of ``crs``.
    lonlat : (n, 2) float64
        Vertex longitude / latitude, degrees.
    triangles : (m, 3) int64
        0-based vertex indices, all in ``[0, n)``.
    edges : (k, 2) int64
        0-based vertex indices of the boundary edges.
    tags : (k,) int8
        :data:`~meshviz.core.mesh.COAST` or :data:`~meshviz.core.mesh.OPEN` per edge.
    crs : pyproj.CRS
        CRS of ``points``.
    node_data, face_data : dict of str to ndarray
        ``(n,)``/``(n, k)`` and ``(m,)``/``(m, k)`` arrays (bool converted to int8).
    global_attrs : dict of str to Any
        File attributes given by the caller (already JSON-encoded where needed).
    var_attrs : dict of str to dict
        Attributes per data name: :data:`DEFAULT_ATTRS` updated with the caller's.
    """

    points: np.ndarray
    lonlat: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    tags: np.ndarray
    crs: pyproj.CRS
    node_data: dict[str, np.ndarray]
    face_data: dict[str, np.ndarray]
    global_attrs: dict[str, Any]
    var_attrs: dict[str, dict[str, Any]]

    @property
    def n(self) -> int:
        return int(self.points.shape[0])

    @property
    def m(self) -> int:
        return int(self.triangles.shape[0])


def write_mesh(
    path: str | os.PathLike,
    mesh: Mesh,
    *,
    node_data: Mapping[str, np.ndarray] | None = None,
    face_data: Mapping[str, np.ndarray] | None = None,
    attrs: Mapping[str, Mapping[str, Any]] | None = None,
) -> Path:
    """Write ``mesh`` (and optional per-vertex / per-triangle data) to ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        Output file; its suffix picks the format: ``.nc`` UGRID-1.0 netCDF4, ``.msh`` Gmsh MSH
        4.1 ASCII (geometry and boundary tags only, data is validated but not stored), ``.vtu``
        VTK XML UnstructuredGrid.
    mesh : Mesh
        The triangulation.
    node_data : mapping of str to (n,) or (n, k) array, optional
        Per-vertex data, e.g. ``{"metric": (n, 3) [m11, m12, m22] in m⁻²}``.
    face_data : mapping of str to (m,) or (m, k) array, optional
        Per-triangle data, e.g. ``{"beta": (m,) shape gauge, dimensionless}``.
    attrs : mapping, optional
        ``{"global": {...}, "<data name>": {...}}``, see the module docstring.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    WriteError
        Unknown suffix, invalid mesh or data, missing directory, or an I/O failure.
    """
    path = Path(path)
    fmt = SUFFIXES.get(path.suffix.lower())
    if fmt is None:
        raise WriteError(
            f"cannot write {path}: unknown mesh format {path.suffix!r} ({_supported()})")
    writer = _module(fmt).write
    return writer(path, mesh, node_data=node_data, face_data=face_data, attrs=attrs)


def read_mesh(path: str | os.PathLike) -> dict[str, Any]:
    """Summarise a mesh file written by :func:`write_mesh` (also most UGRID / MSH 4.1 files).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.nc``, ``.msh`` or ``.vtu`` file.

    Returns
    -------
    dict
        ``path`` (str), ``format`` ("ugrid", "msh" or "vtu"), ``n_vertices``, ``n_elements``
        (triangles), ``n_boundary_edges`` (int), ``tag_counts`` ({"coast": int, "open": int,
        ...}: boundary edges per tag), ``bbox`` ((xmin, ymin, xmax, ymax) of the nodes, metres of
        the CRS), ``lonlat_bbox`` ((lon_min, lat_min, lon_max, lat_max) degrees, or None when the
        file has no lon/lat), ``crs`` (CRS name or None), ``node_data`` / ``face_data`` (lists of
        data array names, as passed to :func:`write_mesh`), ``global_attrs`` (dict; netCDF only,
        else empty).

    Raises
    ------
    ReadError
        Missing, unreadable, unknown-format or corrupt file (one-line message naming the file).
    """
    path = Path(path)
    if not path.exists():
        raise ReadError(f"cannot read {path}: no such file")
    if not path.is_file():
        raise ReadError(f"cannot read {path}: not a regular file")
    fmt = SUFFIXES.get(path.suffix.lower())
    if fmt is None:
        raise ReadError(
            f"cannot read {path}: unknown mesh format {path.suffix!r} ({_supported()})")
    try:
        summary = _module(fmt).summarize(path)
    except ReadError:
        raise
    except (OSError, ValueError, KeyError, IndexError, TypeError, AttributeError, RuntimeError,
            StopIteration) as exc:
        # Anything a truncated or foreign file can trigger in the parsers.
        raise ReadError(
            f"cannot read {path}: corrupt or unsupported {fmt} file ({one_line(exc)})") from exc
    return {"path": str(path), "format": fmt, **summary}


def prepare_payload(
    path: Path,
    mesh: Mesh,
    node_data: Mapping[str, np.ndarray] | None = None,
    face_data: Mapping[str, np.ndarray] | None = None,
    attrs: Mapping[str, Mapping[str, Any]] | None = None,
) -> Payload:
    """Validate the writer input and return it normalised; nothing is written.

    Raises
    ------
    WriteError
        Naming ``path`` and the offending array: wrong shape or dtype, non-finite coordinates,
        vertex index out of range, unknown boundary tag, bad data name or attribute.
    """

    def fail(msg: str) -> WriteError:
        return WriteError(f"cannot write {path}: {msg}")

    points = _float_array(mesh.points, "mesh.points", fail)
    if points.ndim != 2 or points.shape[1] != 2 or points.shape[0] < 3:
        raise fail(f"mesh.points has shape {points.shape}, expected (n >= 3, 2)")
    n = points.shape[0]
    lonlat = _float_array(mesh.lonlat, "mesh.lonlat", fail)
    if lonlat.shape != (n, 2):
        raise fail(f"mesh.lonlat has shape {lonlat.shape}, expected ({n}, 2)")
    for name, a in (("mesh.points", points), ("mesh.lonlat", lonlat)):
        if not np.isfinite(a).all():
            raise fail(f"{name} contains NaN or infinite values")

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
    try:
        crs = pyproj.CRS.from_user_input(mesh.crs)
    except pyproj.exceptions.CRSError as exc:
        raise fail(f"mesh.crs is not a valid CRS ({one_line(exc)})") from exc

    m = triangles.shape[0]
    nodes = _data_dict(node_data, "node_data", n, "n", _RESERVED_NODE, fail)
    faces = _data_dict(face_data, "face_data", m, "m", _RESERVED_FACE, fail)
    both = nodes.keys() & faces.keys()
    if both:
        raise fail(f"data name(s) {sorted(both)} used in both node_data and face_data")
    if "metric" in nodes and nodes["metric"].shape != (n, 3):
        raise fail(f"node_data['metric'] has shape {nodes['metric'].shape}, expected ({n}, 3) "
                   "[m11, m12, m22]")
    global_attrs, var_attrs = _attrs(attrs, set(nodes) | set(faces), fail)
    return Payload(points, lonlat, triangles, edges, tags.astype(np.int8), crs, nodes, faces,
                   global_attrs, var_attrs)


def one_line(exc: BaseException) -> str:
    """``str(exc)`` on one line (parsers and netCDF can produce multi-line text), else its type."""
    return _one_line(exc) or type(exc).__name__


def _supported() -> str:
    return "supported: " + ", ".join(SUFFIXES)


def _module(fmt: str):
    # Imported here, not at the top: the writer modules import helpers from this package.
    if fmt == "ugrid":
        from meshviz.core.io import ugrid as mod
    elif fmt == "msh":
        from meshviz.core.io import msh as mod
    else:
        from meshviz.core.io import vtu as mod
    return mod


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


def _data_dict(data, what: str, rows: int, sym: str, reserved: set[str],
               fail) -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for name, value in (data or {}).items():
        if not isinstance(name, str) or not _NAME.match(name):
            raise fail(f"{what} name {name!r} is not an identifier ([A-Za-z_][A-Za-z0-9_]*)")
        if name in reserved:
            raise fail(f"{what} name {name!r} is reserved (used by the writers)")
        a = np.asarray(value)
        if a.dtype.kind == "b":
            a = a.astype(np.int8)  # netCDF and VTK have no boolean type
        if a.dtype.kind not in "fiu":
            raise fail(f"{what}[{name!r}] has dtype {a.dtype}, expected numbers")
        if a.ndim not in (1, 2) or a.shape[0] != rows or (a.ndim == 2 and a.shape[1] == 0):
            raise fail(f"{what}[{name!r}] has shape {a.shape}, "
                       f"expected ({sym}={rows},) or ({sym}={rows}, k)")
        out[name] = np.ascontiguousarray(a)
    return out


def _attrs(attrs, names: set[str], fail) -> tuple[dict[str, Any], dict[str, dict[str, Any]]]:
    attrs = dict(attrs or {})
    unknown = set(attrs) - names - {"global"}
    if unknown:
        raise fail(f"attrs has entries {sorted(unknown)} that match no node_data/face_data name")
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


def tag_name(tag: int) -> str:
    """Name of a boundary tag ("coast", "open"), or the number as text for foreign tags."""
    return TAG_NAMES.get(int(tag), str(int(tag)))
