"""The parameters a mesh was made with, in words (pure; no Qt).

The explorer never shows a mesh without its parameters: the figures under the histograms name
them (:func:`describe_params`), and while the mesh shown was made with other values than the
panel's, a banner on the map names the ones that differ (:func:`differences`,
:func:`stale_banner`).
"""

from __future__ import annotations

from dataclasses import dataclass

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


@dataclass(frozen=True)
class ShownLabels:
    """One state of the map in words, for the banner, the histograms and the stats alike.

    Attributes
    ----------
    banner : str or None
        The map's banner (None: no banner, the finished mesh of the panel's values is shown).
    kind : str
        The banner's style: "stale" (not yet the finished mesh of the panel's values), "info".
    note : str
        What the histograms show, in a few words ("" for the finished mesh of the panel's
        values): "view mesh, current parameters", "pass 2, current parameters, not final",
        "previous parameters".
    current : bool
        Whether the mesh shown (or the part of it in colour) was made with the panel's values.
    dim : bool
        Whether the mesh layers are drawn dimmer: what is in colour is not yet a finished mesh of
        the panel's values (a mesh of other values, a pass that is not final).
    """

    banner: str | None
    kind: str
    note: str
    current: bool
    dim: bool = False


def shown_labels(what: str, made: Params, now: Params, number: int = 0, final: bool = False,
                 doing: str = "") -> ShownLabels:
    """The words for a ``what`` ("mesh": a finished mesh; "view": the sea in view meshed first,
    the rest of the previous mesh dimmed; "pass": a landed pass ``number`` of a remesh, ``final``
    when it is the finished mesh being measured) made with ``made`` while the panel holds
    ``now``; ``doing`` says what happens next."""
    diff = differences(made, now)
    tail = f" — {doing}" if doing else ""
    if what == "view":
        if not diff:
            return ShownLabels("view mesh of the current parameters; the rest of the sea (dimmed) is "
                               "the previous mesh" + tail, "stale", "view mesh, current parameters", True)
        return ShownLabels("view mesh of earlier values: " + ", ".join(diff) + tail, "stale",
                           "view mesh, earlier values", False, True)
    if what == "pass":
        state = "final pass, measuring the gauges" if final else "not final"
        if not diff:
            return ShownLabels(f"pass {number} of the current parameters, {state}", "stale",
                               f"pass {number}, current parameters, {state}", True, not final)
        return ShownLabels(f"pass {number} of the previous parameters: " + ", ".join(diff) + tail, "stale",
                           f"pass {number}, previous parameters", False, True)
    if not diff:
        return ShownLabels(None, "", "", True)
    return ShownLabels("mesh of the previous parameters: " + ", ".join(diff) + tail, "stale",
                       "previous parameters", False, True)
