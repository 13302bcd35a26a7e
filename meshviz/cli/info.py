"""``meshviz info``: summarise a bathymetry grid or a mesh file."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Sequence

from meshviz.core.errors import ReadError


def add_parser(sub) -> None:
    i = sub.add_parser("info", help="summarise a bathymetry grid or a mesh file",
                       description="Summarise a bathymetry (netCDF grid) or a mesh written by "
                                   "meshviz (.nc UGRID, .msh, .vtu).")
    i.add_argument("file", metavar="FILE")
    i.add_argument("--json", action="store_true", help="print the summary as JSON")
    i.set_defaults(handler=cmd_info)


def _is_ugrid(path: Path) -> bool:
    try:
        import netCDF4

        with netCDF4.Dataset(path) as ds:
            return any(getattr(v, "cf_role", None) == "mesh_topology" for v in ds.variables.values())
    except (OSError, RuntimeError, ValueError):
        return False


def cmd_info(args: argparse.Namespace, argv: Sequence[str]) -> int:
    path = Path(args.file)
    if not path.exists():
        raise ReadError(f"cannot read {path}: no such file")
    if not path.is_file():
        raise ReadError(f"cannot read {path}: not a regular file")
    suffix = path.suffix.lower()
    if suffix in (".msh", ".vtu") or (suffix == ".nc" and _is_ugrid(path)):
        from meshviz.core.io import read_mesh

        kind, info = "mesh", read_mesh(path)
    else:
        from meshviz.core.bathymetry import describe, load

        kind, info = "bathymetry", describe(load(path))
    from meshviz.core.report import plain

    info = plain({"kind": kind, **info})
    if args.json:
        print(json.dumps(info, indent=2, ensure_ascii=False))
        return 0
    for key, value in info.items():
        if isinstance(value, dict):
            if not value:
                continue
            print(f"{key}:")
            for k, v in value.items():
                text = v if isinstance(v, str) else json.dumps(v, ensure_ascii=False)
                print(f"  {k}: {text if len(text) <= 100 else text[:97] + '...'}")
        elif isinstance(value, list) and value and all(isinstance(v, (int, float)) or v is None
                                                       for v in value):
            print(f"{key}: " + ", ".join("nan" if v is None else f"{v:g}" for v in value))
        elif isinstance(value, list):
            print(f"{key}: " + (", ".join(map(str, value)) or "-"))
        elif isinstance(value, float):
            print(f"{key}: {value:g}")
        else:
            print(f"{key}: {'n/a' if value is None else value}")
    return 0

