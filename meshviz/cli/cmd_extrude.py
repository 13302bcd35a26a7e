"""``meshviz extrude``: prisms on σ-levels from a surface mesh, as a VTU of wedge cells."""

from __future__ import annotations

import argparse
import sys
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


def cmd_extrude(args: argparse.Namespace, argv: Sequence[str]) -> int:
    import numpy as np

    from meshviz.core.extrude import (
        ExtrudeParams,
        column_hc,
        depth_from_bathymetry,
        extrude,
        read_surface,
        write_prisms,
    )

    if not str(args.out).lower().endswith(".vtu"):
        raise ParameterError(f"--out must name a .vtu file, got {args.out!r}")
    params = ExtrudeParams(levels=args.levels, stretch=args.stretch, min_depth=args.min_depth)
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
    write_prisms(args.out, prisms, hc, surf.crs)
    print(f"{args.out}: {len(surf.triangles):,} columns × {params.levels} σ-layers = "
          f"{len(prisms.wedges):,} wedges (VTK_WEDGE); depth from {where}, "
          f"{prisms.depth.min():.0f}–{prisms.depth.max():.0f} m"
          + (f"; HC/s (s = {s:g}) median {np.median(hc):.2f}, max {hc.max():.2f}" if hc is not None
             else "; no s known, so no HC/s (give --s)"), file=sys.stdout)
    return 0
