"""Mesh files: a registry of formats keyed by name and file suffix, as meshio keeps one.

Use :func:`write_mesh` / :func:`read_mesh`. The format is chosen by name (``fmt="fort14"``) or
else by the file name (``fort.14``, ``mesh.2dm``, ...; see :data:`FORMATS`). Each format is one
module with a ``write(payload)`` function (and ``summarize(path)`` where ``meshviz info`` can
read it); the modules are imported only when used. Every writer goes through
:func:`~meshviz.core.io.atomic.atomic_path`, so a failure leaves neither a partial output nor a
temporary file, and any existing file is kept.

The data and attribute conventions are those of :mod:`meshviz.core.io.payload`.

=============  ================  ================================================================
name           file              what
=============  ================  ================================================================
``nc``         ``mesh.nc``       UGRID-1.0 netCDF-4 (xugrid, uxarray, QGIS, iris), every array
``msh``        ``mesh.msh``      Gmsh MSH 4.1 ASCII, physical groups and node depth
``msh-bin``    ``mesh.msh``      the same in MSH 4.1 binary
``vtu``        ``mesh.vtu``      VTK XML, zlib-compressed appended binary (ParaView), every array
``fort14``     ``fort.14``       ADCIRC grid: lon/lat, depth, open and land boundary strings
``gr3``        ``hgrid.gr3``     SCHISM grid in metres of the CRS, with boundary strings
``ll``         ``hgrid.ll``      the SCHISM grid in lon/lat (written with ``gr3`` by the CLI)
``2dm``        ``mesh.2dm``      SMS 2DM (QGIS reads it): bed elevation, boundary node strings
``dflowfm``    ``mesh_net.nc``   D-Flow FM net file: nodes, net links, cells, bed level, CRS
``pli``        ``mesh_bnd.pli``  D-Flow FM open-boundary polylines (written with ``dflowfm``)
``mike``       ``mesh.mesh``     MIKE 21/3 FM: bathymetry, land and open codes, projection
``telemac``    ``mesh.slf``      TELEMAC SELAFIN geometry (double precision), bottom elevation
``cli``        ``mesh.cli``      TELEMAC boundary conditions (written with ``telemac``)
``fvcom``      ``mesh_grd.dat``  FVCOM grid (metres of the CRS)
``fvcom-dep``  ``mesh_dep.dat``  FVCOM depths (written with ``fvcom``)
``fvcom-obc``  ``mesh_obc.dat``  FVCOM open-boundary nodes (written with ``fvcom``)
=============  ================  ================================================================
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from meshviz.core.errors import ReadError, WriteError

if TYPE_CHECKING:
    import numpy as np

    from meshviz.core.mesh import Mesh

#: Names re-exported from :mod:`.payload`, resolved on first use (PEP 562) so that the registry
#: (what ``meshviz --help`` lists) loads neither numpy nor pyproj.
_PAYLOAD_NAMES = ("DEFAULT_ATTRS", "Payload", "one_line", "prepare_payload", "tag_name")


def __getattr__(name: str):
    if name in _PAYLOAD_NAMES:
        return getattr(importlib.import_module(".payload", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

__all__ = ["FORMATS", "Format", "DEFAULT_ATTRS", "Payload", "prepare_payload", "read_mesh",
           "write_mesh", "format_named", "format_for_path", "tag_name", "one_line"]


@dataclass(frozen=True)
class Format:
    """One registered mesh format.

    Attributes
    ----------
    name : str
        What ``--format`` and ``write_mesh(fmt=...)`` take.
    module : str
        Module holding ``write(payload, **options)`` (and ``summarize(path)`` if readable).
    suffixes : tuple of str
        File suffixes (lower case) that select this format when no name is given.
    filename : str
        Name of the file in an output directory.
    description : str
        One line for help texts.
    options : dict
        Keyword arguments passed to the module's ``write``.
    companions : tuple of str
        Formats the CLI writes along with this one (``gr3`` brings ``ll``).
    readable : bool
        Whether :func:`read_mesh` can summarise it.
    model : bool
        A model grid: depths floored at ``min_depth`` (:func:`write_mesh`).
    companion : bool
        Written only along with another format (``ll`` with ``gr3``), not asked for alone.
    """

    name: str
    module: str
    suffixes: tuple[str, ...]
    filename: str
    description: str
    options: dict = field(default_factory=dict)
    companions: tuple[str, ...] = ()
    readable: bool = False
    model: bool = False
    companion: bool = False

    def load(self):
        return importlib.import_module(self.module)


#: The registry, in the order help texts list it. A file name selects the format whose suffix
#: is the longest that ends it (``mesh_net.nc`` is D-Flow FM, ``mesh.nc`` UGRID); ``.msh`` is
#: ASCII unless ``msh-bin`` is asked for by name.
FORMATS: dict[str, Format] = {f.name: f for f in (
    Format("nc", "meshviz.core.io.ugrid", (".nc",), "mesh.nc",
           "UGRID-1.0 netCDF-4 with the CRS and every data array", readable=True),
    Format("msh", "meshviz.core.io.msh", (".msh",), "mesh.msh",
           "Gmsh MSH 4.1 ASCII with physical groups and node depth", readable=True),
    Format("msh-bin", "meshviz.core.io.msh", (), "mesh.msh",
           "Gmsh MSH 4.1 binary with physical groups and node depth", {"binary": True},
           readable=True),
    Format("vtu", "meshviz.core.io.vtu", (".vtu",), "mesh.vtu",
           "VTK XML unstructured grid, zlib-compressed binary (ParaView)", readable=True),
    Format("fort14", "meshviz.core.io.fort14", (".14",), "fort.14",
           "ADCIRC grid in lon/lat with depth and boundary strings", readable=True, model=True),
    Format("gr3", "meshviz.core.io.gr3", (".gr3",), "hgrid.gr3",
           "SCHISM hgrid.gr3 in metres of the CRS, with depth and boundary strings",
           companions=("ll",), readable=True, model=True),
    Format("ll", "meshviz.core.io.gr3", (".ll",), "hgrid.ll",
           "SCHISM hgrid.ll: hgrid.gr3 in lon/lat", {"lonlat": True}, readable=True, model=True,
           companion=True),
    Format("2dm", "meshviz.core.io.sms2dm", (".2dm",), "mesh.2dm",
           "SMS 2DM (QGIS) with bed elevation and boundary node strings", readable=True,
           model=True),
    Format("dflowfm", "meshviz.core.io.dflowfm", ("_net.nc",), "mesh_net.nc",
           "D-Flow FM (Delft3D FM) UGRID net file: nodes, edges, faces, bed level, the CRS",
           companions=("pli",), readable=True, model=True),
    Format("pli", "meshviz.core.io.pli", (".pli",), "mesh_bnd.pli",
           "D-Flow FM open-boundary polylines, one per open string", readable=True,
           companion=True),
    Format("mike", "meshviz.core.io.mike", (".mesh",), "mesh.mesh",
           "MIKE 21/3 FM mesh: bathymetry, land and open-boundary codes, the projection",
           readable=True, model=True),
    Format("telemac", "meshviz.core.io.selafin", (".slf",), "mesh.slf",
           "TELEMAC SELAFIN geometry (double precision) with the bottom elevation",
           companions=("cli",), readable=True, model=True),
    Format("cli", "meshviz.core.io.telemac_cli", (".cli",), "mesh.cli",
           "TELEMAC boundary conditions: land and prescribed-elevation open nodes",
           readable=True, companion=True),
    Format("fvcom", "meshviz.core.io.fvcom", ("_grd.dat",), "mesh_grd.dat",
           "FVCOM grid (metres of the CRS), with mesh_dep.dat and mesh_obc.dat",
           {"part": "grd"}, companions=("fvcom-dep", "fvcom-obc"), readable=True, model=True),
    Format("fvcom-dep", "meshviz.core.io.fvcom", ("_dep.dat",), "mesh_dep.dat",
           "FVCOM depths, m positive down", {"part": "dep"}, readable=True, model=True,
           companion=True),
    Format("fvcom-obc", "meshviz.core.io.fvcom", ("_obc.dat",), "mesh_obc.dat",
           "FVCOM open-boundary nodes (type 1: elevation)", {"part": "obc"}, readable=True,
           companion=True),
)}


def format_named(name: str) -> Format:
    """The format called ``name``; WriteError listing the known names otherwise."""
    try:
        return FORMATS[name]
    except KeyError:
        raise WriteError(f"unknown mesh format {name!r} (known: {', '.join(FORMATS)})") from None


def format_for_path(path: str | os.PathLike) -> Format | None:
    """The format a file name selects (``fort.14`` -> fort14, ``x_net.nc`` -> dflowfm), or None:
    the one with the longest suffix ending the name."""
    name = Path(path).name.lower()
    hits = [(len(s), -k, f) for k, f in enumerate(FORMATS.values()) for s in f.suffixes
            if name.endswith(s) and len(name) > len(s)]
    return max(hits, key=lambda h: h[:2])[2] if hits else None


def write_mesh(
    path: str | os.PathLike,
    mesh: Mesh,
    *,
    node_data: Mapping[str, np.ndarray] | None = None,
    face_data: Mapping[str, np.ndarray] | None = None,
    attrs: Mapping[str, Mapping[str, Any]] | None = None,
    fmt: str | None = None,
    min_depth: float | None = None,
) -> Path:
    """Write ``mesh`` (and optional per-vertex / per-triangle data) to ``path``.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.
    mesh : Mesh
        The triangulation.
    node_data : mapping of str to (n,) or (n, k) array, optional
        Per-vertex data, e.g. ``{"metric": (n, 3) [m11, m12, m22] in m⁻², "depth": (n,) m}``.
        ``depth`` (metres, positive down) is required by the model grids (:attr:`Format.model`).
    face_data : mapping of str to (m,) or (m, k) array, optional
        Per-triangle data, e.g. ``{"beta": (m,) shape gauge, dimensionless}``.
    attrs : mapping, optional
        ``{"global": {...}, "<data name>": {...}}``, see :mod:`meshviz.core.io.payload`.
    fmt : str, optional
        A name of :data:`FORMATS`; default: chosen by the suffix of ``path``.
    min_depth : float, optional
        The model grids (:attr:`Format.model`) write depths shallower than this, m, as it
        (a model grid needs a positive depth where it has no wetting and drying); the other
        formats store ``node_data["depth"]`` as it is. Default: as it is.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    WriteError
        Unknown format, invalid mesh or data, missing directory, or an I/O failure.
    """
    path = Path(path)
    f = format_named(fmt) if fmt is not None else format_for_path(path)
    if f is None:
        raise WriteError(
            f"cannot write {path}: unknown mesh format {path.suffix!r} ({_supported()})")
    from .payload import prepare_payload

    payload = prepare_payload(path, mesh, node_data, face_data, attrs, min_depth)
    f.load().write(payload, **f.options)
    return path


def read_mesh(path: str | os.PathLike) -> dict[str, Any]:
    """Summarise a mesh file written by :func:`write_mesh` (also most UGRID / MSH 4.1 files).

    Only what the summary holds is read: counts, coordinates for the extents, boundary tags.

    Parameters
    ----------
    path : str or os.PathLike
        A file of any readable format of :data:`FORMATS`, chosen by its name.

    Returns
    -------
    dict
        ``path`` (str), ``format`` (its name in :data:`FORMATS`), ``n_vertices``, ``n_elements``
        (triangles; None in a file that holds no nodes or no cells: mesh.cli, mesh_obc.dat),
        ``n_edges`` (all edges, or None when the file does not list them),
        ``n_boundary_edges`` (int, or None), ``tag_counts`` ({"coast": int, "open": int, ...}: boundary
        edges per kind), ``segment_counts`` ({"open-west": int, ...}: boundary edges per
        segment), ``bbox`` ((x_min, x_max, y_min, y_max): W E S N of the nodes, metres of
        the CRS), ``lonlat_bbox`` ((W, E, S, N) degrees, or None when the file has no lon/lat),
        ``crs`` (CRS name or None), ``node_data`` / ``face_data`` (lists of data array names,
        as passed to :func:`write_mesh`), ``global_attrs`` (dict; netCDF, VTU and the title
        of the grd formats). The model formats add ``depth_range`` ((min, max) m, positive
        down) and, where the file has them, ``strings`` (boundary strings or codes) and
        ``n_boundary_nodes``.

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
    f = format_for_path(path)
    if f is None or not f.readable:
        readable = ", ".join(s for f in FORMATS.values() if f.readable for s in f.suffixes)
        raise ReadError(f"cannot read {path}: unknown mesh format {path.suffix!r} "
                        f"(meshviz info reads {readable})")
    try:
        summary = f.load().summarize(path)
    except ReadError:
        raise
    except (OSError, ValueError, KeyError, IndexError, TypeError, AttributeError, RuntimeError,
            StopIteration) as exc:
        # Anything a truncated or foreign file can trigger in the parsers.
        from .payload import one_line

        raise ReadError(
            f"cannot read {path}: corrupt or unsupported {f.name} file ({one_line(exc)})") from exc
    return {"path": str(path), "format": f.name, **summary}


def _supported() -> str:
    return "supported: " + ", ".join(s for f in FORMATS.values() for s in f.suffixes)
