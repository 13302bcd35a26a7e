"""The tide flags of ``meshviz mesh`` and ``gui`` (section 5): one argument group, one merge."""

from __future__ import annotations

import argparse
import math

from meshviz.core.errors import ParameterError
from meshviz.core.params import TideParams

_D = TideParams()

#: flag dest -> (TideParams key, shown name, unit, must be > 0 (else ≥ 0))
NUMBERS = {
    "tidal_fraction": ("tidal_fraction", "--tidal-fraction", "", True),
    "tidal_depth": ("tidal_depth", "--tidal-depth", "m", True),
    "tidal_blend": ("blend_width", "--tidal-blend", "m", False),
    "tidal_isotropy": ("isotropy_threshold", "--tidal-isotropy", "", True),
    "tidal_min_speed": ("min_speed", "--tidal-min-speed", "m/s", False),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The 'tides' argument group."""
    from meshviz.core.params import TIDE_FORMATS as FAMILIES

    g = parser.add_argument_group("tides (section 5: M2 ellipses steer the shelf metric)")
    g.add_argument("--tides", metavar="PATH", default=None,
                   help="tidal model: a TPXO OTIS folder or Model_* file, a TPXO9/10 atlas folder, "
                        "an FES folder (eastward_velocity/, northward_velocity/) or a CF ellipse "
                        "file (default: none, bathymetry only)")
    g.add_argument("--tide-format", dest="tide_format", choices=FAMILIES, default=None,
                   help="format of --tides (default: detected)")
    g.add_argument("--constituent", default=None,
                   help=f"constituent whose ellipses are used (default: {_D.constituent})")
    g.add_argument("--tidal-fraction", dest="tidal_fraction", type=float, metavar="F", default=None,
                   help=f"r = F · major/minor, > 0, dimensionless (default: {_D.tidal_fraction:g})")
    g.add_argument("--tidal-depth", dest="tidal_depth", type=float, metavar="M", default=None,
                   help=f"tides act where D < this depth, m (default: {_D.tidal_depth:g})")
    g.add_argument("--tidal-blend", dest="tidal_blend", type=float, metavar="M", default=None,
                   help=f"the tidal anisotropy fades out over this many metres of depth up to "
                        f"--tidal-depth (default: {_D.blend_width:g})")
    g.add_argument("--tidal-isotropy", dest="tidal_isotropy", type=float, metavar="R", default=None,
                   help=f"r below this stays isotropic, ≥ 1 (default: {_D.isotropy_threshold:g})")
    g.add_argument("--tidal-min-speed", dest="tidal_min_speed", type=float, metavar="M/S", default=None,
                   help=f"safeguard: currents slower than this give no direction, m/s "
                        f"(default: {_D.min_speed:g})")


def apply(args: argparse.Namespace, merged: dict) -> None:
    """Write the tide flags given into ``merged['tides']`` (metres, m/s)."""
    t = merged.setdefault("tides", {})
    for dest, key in (("tides", "path"), ("tide_format", "format"), ("constituent", "constituent")):
        v = getattr(args, dest, None)
        if v is not None:
            t[key] = str(v)
    for dest, (key, flag, unit, positive) in NUMBERS.items():
        v = getattr(args, dest, None)
        if v is None:
            continue
        if not math.isfinite(v) or (v <= 0 if positive else v < 0):
            raise ParameterError(f"{flag} must be a number {'> 0' if positive else '≥ 0'}"
                                 f"{' (' + unit + ')' if unit else ''}, got {v:g}")
        t[key] = v


def tide_params(args: argparse.Namespace, base: TideParams | None = None) -> TideParams:
    """TideParams from the flags over ``base`` (for the GUI, which has no merged dict)."""
    import dataclasses

    merged = {"tides": dataclasses.asdict(base or TideParams())}
    apply(args, merged)
    try:
        return TideParams(**merged["tides"])
    except TypeError as exc:
        raise ParameterError(f"bad tide parameters: {exc}") from None
