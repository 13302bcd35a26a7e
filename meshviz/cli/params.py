"""Parameters of ``meshviz mesh`` / ``gui``: the preset, then ``--params``, then the flags."""

from __future__ import annotations

import argparse
import math

from meshviz.core.errors import ParameterError
from meshviz.core.paramfile import merged_dict, params_from_dict, read_toml

from .tides import apply as apply_tide_flags

#: flag dest -> (section, key, factor to metres, shown name, unit); values must be > 0.
POSITIVE_FLAGS = {
    "D_star": ("metric", "D_star", 1.0, "--D-star", "m"),
    "h_star": ("metric", "h_star", 1e3, "--h-star", "km"),
    "s": ("metric", "s", 1.0, "--s", ""),
    "h_min": ("metric", "h_min", 1e3, "--h-min", "km"),
    "h_max": ("metric", "h_max", 1e3, "--h-max", "km"),
    "depth_min": ("metric", "depth_min", 1.0, "--depth-min", "m"),
    "max_anisotropy": ("metric", "max_anisotropy", 1.0, "--max-anisotropy", ""),
}
#: flag dest -> (section, shown name); values must be ≥ 0.
NONNEGATIVE_FLAGS = {
    "island_area_factor": ("domain", "--island-area-factor"),
    "channel_factor": ("domain", "--channel-factor"),
}


def resolve_params(args: argparse.Namespace):
    """(preset name, Params) from the preset, ``--params`` and the flags (later wins)."""
    path = getattr(args, "params", None)
    where = path or ""
    toml = read_toml(path) if path else {}
    preset, merged = merged_dict(toml, getattr(args, "preset", None), where)
    for dest, (section, key, factor, flag, unit) in POSITIVE_FLAGS.items():
        v = getattr(args, dest, None)
        if v is None:
            continue
        if not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{flag} must be a positive number{' of ' + unit if unit else ''}, "
                                 f"got {v:g}")
        merged[section][key] = v * factor
    for dest, (section, flag) in NONNEGATIVE_FLAGS.items():
        v = getattr(args, dest, None)
        if v is None:
            continue
        if not (math.isfinite(v) and v >= 0):
            raise ParameterError(f"{flag} must be a number ≥ 0, got {v:g}")
        merged[section][dest] = v
    if getattr(args, "move_coast", None) is not None:
        merged["mesher"]["move_coast"] = args.move_coast
    if hasattr(args, "hgrad"):
        merged["mesher"]["hgrad"] = args.hgrad
    for dest, flag in (("max_passes", "--max-passes"), ("max_elements", "--max-elements")):
        v = getattr(args, dest, None)
        if v is None:
            continue
        if v <= 0:
            raise ParameterError(f"{flag} must be a positive integer, got {v}")
        merged["mesher"][dest] = v
    if getattr(args, "crs", None):
        merged["domain"]["crs"] = args.crs
    apply_tide_flags(args, merged)
    return preset, params_from_dict(merged, where)
