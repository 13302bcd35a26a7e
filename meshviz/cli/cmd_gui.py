"""``meshviz gui``: open the explorer (Qt is imported only here, and only when run)."""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
from typing import Sequence

from meshviz.bookmarks import BOOKMARKS
from meshviz.core.errors import MeshvizError, one_line

from .common import err, km_type, list_type, scale_type
from .inputflags import add_source_arguments
from .tideflags import add_arguments as add_tide_arguments
from .tideflags import tide_params


def add_parser(sub) -> None:
    u = sub.add_parser("gui", help="open the interactive designer (needs meshviz[gui])",
                       description="Open the interactive mesh designer (PySide6; install with "
                                   "pip install 'meshviz[gui]').")
    add_source_arguments(u, "netCDF bathymetry; repeatable, as for meshviz mesh: the first sets "
                            "the domain and each later one wins where it has data (default: the "
                            "bundled ETOPO-5 cut)")
    u.add_argument("--grid-spacing", dest="grid_spacing", type=km_type, metavar="KM", default=None,
                   help="spacing of the projected grid D and ∇D are sampled on, km (default: the "
                        "bathymetry's finest node spacing)")
    u.add_argument("--coastline", metavar="FILE", default=None,
                   help="land polygons or coastline lines cutting the sea (as meshviz mesh)")
    u.add_argument("--params", metavar="FILE.toml", default=None, help="parameter file (metres)")
    u.add_argument("--layers", type=list_type, metavar="a,b,c", default=None,
                   help="comma-separated layers to show, e.g. bathymetry,mesh,cfl,boundary "
                        "(docs/explorer.md lists them; cfl: the time step per element)")
    u.add_argument("--camera", metavar="NAME", default=None,
                   help=f"named camera view: {', '.join(BOOKMARKS)} (default: full)")
    u.add_argument("--screenshot", metavar="PNG", default=None,
                   help="render, save a screenshot to PNG and quit")
    u.add_argument("--scale", type=scale_type, metavar="N", default=1,
                   help="screenshot scale factor (default: 1)")
    add_tide_arguments(u)
    u.add_argument("--caption", action="store_true",
                   help="add a caption line (layers, parameters, counts, beta, gamma) under the screenshot")
    u.add_argument("--view-bbox", nargs=4, type=float, metavar=("W", "E", "S", "N"), default=None,
                   help="mesh only this region of the map, degrees (as 'Mesh this view' does)")
    u.set_defaults(handler=cmd_gui)


def _has_display() -> bool:
    if sys.platform in ("win32", "darwin"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _check(args) -> None:
    """The flags that launch() would refuse only after Qt and the window are up."""
    from meshviz.core.errors import ParameterError

    if args.screenshot and not str(args.screenshot).lower().endswith(".png"):
        # the map is saved as PNG whatever the name says; a .jpg holding PNG bytes misleads
        raise ParameterError(f"--screenshot must name a .png file, got {args.screenshot}")
    if not (float(args.scale).is_integer() and 1 <= args.scale <= 8):
        raise ParameterError(f"--scale must be an integer in 1..8 (the screen size times it), "
                             f"got {args.scale:g}")
    if args.grid_spacing is not None and not args.grid_spacing > 0:
        raise ParameterError(f"--grid-spacing must be a distance > 0 km, got {args.grid_spacing:g}")
    if args.blend is not None and len(args.bathymetry or []) < 2:
        raise ParameterError("--blend needs two or more --bathymetry files")
    for path in args.bathymetry or []:
        if not os.path.isfile(path):
            raise ParameterError(f"--bathymetry {path}: " + ("no such file" if not os.path.exists(path)
                                                               else "not a file"))


def cmd_gui(args: argparse.Namespace, argv: Sequence[str]) -> int:
    _check(args)
    if not os.environ.get("QT_QPA_PLATFORM") and not _has_display():
        # Qt aborts (core dump) without a display: a --screenshot reruns under Xvfb (offscreen has no GL for VTK)
        xvfb = shutil.which("xvfb-run")
        if args.screenshot and xvfb and not os.environ.get("MESHVIZ_UNDER_XVFB"):
            env = dict(os.environ, MESHVIZ_UNDER_XVFB="1")
            cmd = [xvfb, "-a", "-s", "-screen 0 1920x1200x24", sys.executable, "-m", "meshviz", *argv]
            return subprocess.run(cmd, env=env).returncode
        raise MeshvizError("no display available for the GUI (DISPLAY / WAYLAND_DISPLAY unset); "
                           + ("install xvfb for headless --screenshot" if args.screenshot
                              else "run it on a desktop, or under xvfb-run with --screenshot"))
    try:
        from meshviz.ui.launch import LaunchOptions, launch
    except ImportError as exc:
        err(f"the GUI is not installed ({one_line(exc)}); install it with: pip install 'meshviz[gui]'")
        return 1
    tides = tide_params(args) if args.tides else None
    # Qt runs Python only in its callbacks, where a SIGTERM / SIGHUP handler's exception is lost
    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, signal.SIG_DFL)
    bathymetry = args.bathymetry
    if bathymetry is not None and len(bathymetry) == 1:
        bathymetry = bathymetry[0]
    return int(launch(LaunchOptions(
        preset=args.preset, bathymetry=bathymetry, bbox=args.bbox, params_file=args.params,
        layers=args.layers, camera=args.camera, screenshot=args.screenshot, scale=args.scale,
        crs=args.crs, caption=args.caption, view_bbox=args.view_bbox, tides=tides,
        coastline=args.coastline, blend_km=args.blend, grid_spacing_km=args.grid_spacing,
    )) or 0)

