"""``meshviz extrude``: prisms on σ-levels from a surface mesh, as a VTU of wedge cells."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import ParameterError

from .common import positive_int


def add_parser(sub) -> None:
    x = sub.add_parser(
        "extrude", help="extrude a surface mesh to σ-level prisms (VTU wedge cells)",
        description=("Extrude a UGRID surface mesh (as meshviz mesh writes it) downwards to N "
                     "terrain-following σ-levels and write the prisms as VTK_WEDGE cells in true "
                     "metres, with per-prism layer, thickness and the column's HC/s (eq. 4)."))
    x.add_argument("mesh", metavar="MESH.nc", help="UGRID netCDF surface mesh")
    x.add_argument("--levels", type=positive_int, default=10, metavar="N",
                   help="number of σ-layers (default: 10)")
    x.add_argument("--stretch", type=float, default=0.0, metavar="THETA",
                   help="refinement towards the seabed, σ_k = sinh(θk/N)/sinh θ (default: 0, uniform)")
    x.add_argument("--min-depth", type=float, default=1.0, metavar="M",
                   help="columns are at least this deep, m (default: 1)")
    x.add_argument("--bathymetry", metavar="FILE", default=None,
                   help="depth from this grid when the mesh file has no node depth "
                        "(default: the bundled ETOPO-5 cut)")
    x.add_argument("--s", type=float, default=None, metavar="S",
                   help="eq. (5)'s s for HC/s (default: the mesh file's parameters)")
    x.add_argument("--depth-floor", type=float, default=None, metavar="M",
                   help="depth floor of eq. (5) for HC, m (default: the mesh file's depth_min, "
                        "else --min-depth)")
    x.add_argument("--out", required=True, metavar="PRISMS.vtu", help="output VTU file")
    x.set_defaults(handler=cmd_extrude)


#: ExtrudeParams field -> its flag, for messages.
_FLAGS = {"levels": "--levels", "stretch": "--stretch", "min_depth": "--min-depth"}
#: No sea is deeper (m).
DEEPEST_SEA = 11_000.0


def check_out(out) -> Path:
    """``--out``: a .vtu file whose directory exists and can be written, checked before any
    work (WriteError / ParameterError naming ``--out`` and what to do)."""
    from meshviz.core.errors import WriteError

    path = Path(out)
    if not str(out).lower().endswith(".vtu"):
        raise ParameterError(f"--out must name a .vtu file, got {out!r}")
    if path.is_dir():
        raise WriteError(f"--out {path} is a directory: give the .vtu file to write")
    if path.is_symlink() and not path.exists():
        raise WriteError(f"--out {path} is a symbolic link to {os.readlink(path)}, which does "
                         "not exist: give another file name, or remove the link")
    parent = path.parent
    if not parent.is_dir():
        raise WriteError(f"cannot write --out {path}: the directory {parent} does not exist; "
                         "create it first")
    probe = parent / f".meshviz-probe-{os.getpid()}"
    try:
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise WriteError(f"cannot write --out {path}: {exc.strerror or exc}") from None
    return path


def _params(args):
    """ExtrudeParams from the flags, a failure worded with the flag; depths deeper than any
    sea refused."""
    from meshviz.core.extrude import ExtrudeParams

    for flag, value in (("--min-depth", args.min_depth), ("--depth-floor", args.depth_floor)):
        if value is not None and value > DEEPEST_SEA:
            raise ParameterError(f"{flag} {value:g} m is deeper than any sea "
                                 f"({DEEPEST_SEA:,.0f} m): every column would be that deep")
    try:
        return ExtrudeParams(levels=args.levels, stretch=args.stretch, min_depth=args.min_depth)
    except ParameterError as exc:
        text = str(exc)
        for name, flag in _FLAGS.items():
            if text.startswith(name + " "):
                raise ParameterError(flag + text[len(name):]) from None
        raise


def cmd_extrude(args: argparse.Namespace, argv: Sequence[str]) -> int:
    from .common import warnings_as_lines

    with warnings_as_lines():  # a grid's warnings as "meshviz: warning:" lines
        return _cmd_extrude(args, argv)


def _cmd_extrude(args: argparse.Namespace, argv: Sequence[str]) -> int:
    import numpy as np

    from meshviz.core.extrude import column_hc, depth_from_bathymetry, extrude, read_surface, write_prisms

    from .streams import write_out

    out = check_out(args.out)
    params = _params(args)
    surf = read_surface(args.mesh)
    lonlat = surf.lonlat
    if lonlat is None and surf.crs is not None:
        from meshviz.core.geo.projection import Projector

        proj = Projector(surf.crs)
        lonlat = np.column_stack(proj.inverse(surf.points[:, 0], surf.points[:, 1]))
    depth, where = surf.depth, "the mesh file"
    if depth is None:
        if lonlat is None:
            raise ParameterError(f"{args.mesh}: no node depth, and no CRS or lon/lat to look it up")
        from meshviz.core.inputs.bathymetry import default_asset_path, load

        path = args.bathymetry or default_asset_path()
        depth, where = depth_from_bathymetry(load(path), lonlat), str(path)
    s = args.s if args.s is not None else surf.s
    if s is not None and not (np.isfinite(s) and s > 0):
        raise ParameterError(f"--s must be a positive number, got {s!r}")
    floor = next(v for v in (args.depth_floor, surf.depth_min, params.min_depth) if v is not None)
    if not (np.isfinite(floor) and floor > 0):
        raise ParameterError(f"--depth-floor must be a positive number of metres, got {floor!r}")
    prisms = extrude(surf.points, surf.triangles, depth, params)
    hc = column_hc(surf.triangles, depth, floor) / s if s is not None else None
    write_prisms(out, prisms, hc, surf.crs)
    write_out(f"{args.out}: {len(surf.triangles):,} columns × {params.levels} σ-layers = "
              f"{len(prisms.wedges):,} wedges (VTK_WEDGE); depth from {where}, "
              f"{prisms.depth.min():.0f}–{prisms.depth.max():.0f} m"
              + (f"; HC/s (s = {s:g}) median {np.median(hc):.2f}, max {hc.max():.2f}" if hc is not None
                 else "; no s known, so no HC/s (give --s)") + "\n")
    return 0
