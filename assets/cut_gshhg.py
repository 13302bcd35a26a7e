"""Cut GSHHG shorelines of the paper's domain (20°W–13°E, 43°–63°N) into a small GMT file.

Usage (from the repository root, with Debian's ``gmt`` and ``gmt-gshhg-high`` installed)::

    .venv/bin/python assets/cut_gshhg.py [--output PATH] [--resolution h] [--min-area KM2]

It runs::

    gmt coast -R-20/13/43/63 -Dh -A0.25/1/1 -M -W --FORMAT_FLOAT_OUT=%.5f

that is: the high-resolution GSHHG shorelines, level 1 only (the land/ocean coast: no lakes,
whose water is not the sea), features of at least 0.25 km² (the fine preset's island
threshold, h_min² = 0.5 km × 0.5 km), coordinates to 1e-5° (about 1 m), as GMT multi-segment
lines cut at GSHHG's 1° bins (about 1 MB). A provenance header is prepended; a re-run gives
the same bytes. The result is then read back with
:func:`meshviz.core.inputs.coastline.load_coastline` against the bundled ETOPO-5 asset, and the land
polygons and their area are printed; the script exits with status 1 if that fails.
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # run from a checkout without installing meshviz

BBOX = (-20.0, 13.0, 43.0, 63.0)
DEFAULT_OUTPUT = HERE.parent / "meshviz" / "data" / "gshhg_h_nw_europe.gmt"  # package data
BINNED = pathlib.Path("/usr/share/gmt-gshhg/binned_GSHHS_{}.nc")


def gshhg_version(resolution: str) -> str:
    import netCDF4

    with netCDF4.Dataset(str(BINNED).format(resolution)) as ds:
        return str(getattr(ds, "version", "unknown"))


def cut(resolution: str, min_area: float) -> tuple[str, list[str]]:
    w, e, s, n = BBOX
    cmd = ["gmt", "coast", f"-R{w:g}/{e:g}/{s:g}/{n:g}", f"-D{resolution}",
           f"-A{min_area:g}/1/1", "-M", "-W", "--FORMAT_FLOAT_OUT=%.5f"]
    with tempfile.TemporaryDirectory() as scratch:  # GMT leaves a gmt.history in its cwd
        out = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=scratch)
    return out.stdout, cmd


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=pathlib.Path, default=DEFAULT_OUTPUT)
    parser.add_argument("--resolution", default="h", choices=tuple("fhilc"),
                        help="GSHHG resolution (f full, h high, i intermediate, l low, c crude)")
    parser.add_argument("--min-area", type=float, default=0.25,
                        help="smallest feature kept, km² (default 0.25)")
    args = parser.parse_args(argv)
    if shutil.which("gmt") is None:
        print("error: gmt not found (apt-get install gmt gmt-gshhg-high)", file=sys.stderr)
        return 2
    text, cmd = cut(args.resolution, args.min_area)
    version = gshhg_version(args.resolution)
    header = [
        f"# GSHHG {version} shorelines, resolution {args.resolution}, level 1 (land/ocean), "
        f"features >= {args.min_area:g} km2, bbox W {BBOX[0]:g} E {BBOX[1]:g} S {BBOX[2]:g} "
        f"N {BBOX[3]:g} (degrees, WGS 84)",
        "# Wessel, P., and W. H. F. Smith (1996), A global, self-consistent, hierarchical, "
        "high-resolution shoreline database, J. Geophys. Res., 101(B4), 8741-8743.",
        "# Licence: GNU LGPL version 3 or later (GSHHG, The GMT Team); see assets/README.md.",
        f"# Made by: python assets/cut_gshhg.py, running: {' '.join(cmd)}",
    ]
    tmp = args.output.with_name(args.output.name + ".tmp")
    tmp.write_text("\n".join(header) + "\n" + text, encoding="utf-8")
    tmp.replace(args.output)

    from meshviz.core.errors import MeshvizError
    from meshviz.core.inputs.bathymetry import default_asset_path, load
    from meshviz.core.inputs.coastline import load_coastline

    try:
        coast = load_coastline(args.output, BBOX, load(default_asset_path()))
    except MeshvizError as exc:
        print(f"error: {args.output} does not read back: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {args.output}: {args.output.stat().st_size} bytes, {coast.features} lines, "
          f"{coast.polygons} land polygons, land {coast.land_area / 1e6:,.0f} km2 in the bbox")
    return 0


if __name__ == "__main__":
    sys.exit(main())
