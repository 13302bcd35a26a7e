"""The parameters a mesh was made with, in words (pure; no Qt).

The explorer never shows a mesh without its parameters: the figures under the histograms name
them (:func:`describe_params`), and while the mesh shown was made with other values than the
panel's, a banner on the map names the ones that differ (:func:`differences`,
:func:`stale_banner`).
"""

from __future__ import annotations

from meshviz.core.params import Params

#: (field, label, display scale, unit) of the metric parameters as the panel shows them.
METRIC_TEXT = (
    ("D_star", "D*", 1.0, "m"),
    ("h_star", "h*", 1e-3, "km"),
    ("s", "s", 1.0, ""),
    ("h_min", "h_min", 1e-3, "km"),
    ("h_max", "h_max", 1e-3, "km"),
    ("depth_min", "depth_min", 1.0, "m"),
    ("max_anisotropy", "max r", 1.0, ""),
)


def _value(mp, field: str, scale: float, unit: str) -> str:
    v = getattr(mp, field) * scale
    return f"{v:.4g}" + (f" {unit}" if unit else "")


def describe_tides(params: Params) -> str:
    """'tides on (m2, tidal_fraction 0.25)' or 'tides off'."""
    tp = params.tides
    if not tp.enabled:
        return "tides off"
    return f"tides on ({tp.constituent}, tidal_fraction {tp.tidal_fraction:g})"


def describe_params(params: Params) -> str:
    """All metric parameters in display units, and whether the tides are on:
    'D*=25 m, h*=6 km, s=0.3, …, max r=10, tides off'."""
    mp = params.metric
    parts = [f"{label}={_value(mp, f, k, u)}" for f, label, k, u in METRIC_TEXT]
    return ", ".join(parts + [describe_tides(params)])


def differences(made: Params, now: Params) -> list[str]:
    """The values of ``made`` that differ from ``now``, each with the current one:
    ['s 0.3 (now 0.25)', 'h_min 6 km (now 7.9 km)']."""
    out = []
    for f, label, k, u in METRIC_TEXT:
        a, b = _value(made.metric, f, k, u), _value(now.metric, f, k, u)
        if getattr(made.metric, f) != getattr(now.metric, f):
            out.append(f"{label} {a} (now {b})")
    if made.tides != now.tides:
        out.append(f"{describe_tides(made)} (now {describe_tides(now).removeprefix('tides ')})")
    return out


def stale_banner(made: Params, now: Params, doing: str = "") -> str | None:
    """The banner over a mesh made with ``made`` while the panel holds ``now`` (None when they
    are the same): the values it was made with, then ``doing`` (what happens next)."""
    diff = differences(made, now)
    if not diff:
        return None
    return "mesh of the previous parameters: " + ", ".join(diff) + (f" — {doing}" if doing else "")
