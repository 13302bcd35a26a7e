"""Parameters that are valid but implausible: a length of 6 m where 6 km was meant, s = 10⁶.

Each parameter's own check (:mod:`meshviz.core.params`) refuses what cannot work (h_min ≤ 0,
h_min > h_max). What it accepts can still be a slip of the unit: a bare ``h_min = 6`` in a
parameter file is 6 m, which meshes happily with 4 times the vertices. :func:`implausible`
lists such values from a table of bounds (:data:`BOUNDS`), so that the front ends can warn,
naming the parameter, its value and its unit, before any meshing.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Bound", "BOUNDS", "Finding", "implausible"]


@dataclass(frozen=True)
class Bound:
    """Where a parameter is plausible.

    Attributes
    ----------
    section, field : str
        As in :meth:`meshviz.core.params.Params.to_dict`.
    low, high : float or None
        Plausible range in the core's unit (metres, or dimensionless); None: no bound.
    unit : str
        The core's unit ("m" or "").
    what : str
        What the parameter is, for the message ("element size", ...).
    """

    section: str
    field: str
    low: float | None
    high: float | None
    unit: str
    what: str

    def limit(self, below: bool) -> str:
        """The bound crossed, as text with its unit ("10 m", "1000 km", "1")."""
        v = self.low if below else self.high
        if self.unit == "m" and v >= 1000:
            return f"{v / 1000:g} km"
        return f"{v:g}{f' {self.unit}' if self.unit else ''}"


_SIZE = "element size"
_DEPTH = "depth (the deepest ocean is 11 km)"
_DEPTH_REF = "depth (the paper's are 10 and 25 m; the deepest ocean is 11 km)"
#: The table. Sizes: 10 m (a harbour model's finest) to 1000 km (a tenth of an ocean basin);
#: depths: a decimetre to the deepest ocean; s: the paper's s is below 1 (δσ, a fraction of the
#: water column) and above a thousandth; anisotropy: the paper's largest factor is about 10.
BOUNDS: tuple[Bound, ...] = (
    Bound("metric", "h_star", 10.0, 1e6, "m", _SIZE),
    Bound("metric", "h_min", 10.0, 1e6, "m", _SIZE),
    Bound("metric", "h_max", 10.0, 1e6, "m", _SIZE),
    Bound("domain", "grid_spacing", 10.0, 1e6, "m", "grid spacing"),
    Bound("metric", "D_star", 0.1, 11_000.0, "m", _DEPTH_REF),
    Bound("metric", "depth_min", 0.1, 11_000.0, "m", _DEPTH_REF),
    Bound("metric", "s", 1e-3, 1.0, "", "hydrostatic-consistency factor (the paper's are "
                                        "0.05 and 0.3)"),
    Bound("metric", "max_anisotropy", None, 100.0, "", "anisotropy cap (the paper's "
                                                      "largest factor is about 10)"),
    Bound("domain", "island_area_factor", None, 1e4, "", "island area factor"),
    Bound("domain", "channel_factor", None, 10.0, "", "channel factor"),
    Bound("tides", "tidal_depth", None, 11_000.0, "m", _DEPTH),
    Bound("tides", "tidal_fraction", 1e-3, 100.0, "", "tidal fraction (the default is 0.25)"),
    Bound("tides", "min_speed", None, 10.0, "m/s", "current speed (the fastest tides run at "
                                                   "about 5 m/s)"),
    Bound("mesher", "hausdorff", 1e-3, 10.0, "", "Hausdorff bound (a fraction of the local "
                                                 "size; the default is 0.25)"),
)


@dataclass(frozen=True)
class Finding:
    """One implausible value: ``bound`` and the ``value`` (core unit) that lies outside it."""

    bound: Bound
    value: float

    @property
    def below(self) -> bool:
        return self.bound.low is not None and self.value < self.bound.low

    @property
    def crossed(self) -> str:
        """"under 10 m", "over 1000 km", ..."""
        return f"{'under' if self.below else 'over'} {self.bound.limit(self.below)}"


def implausible(params) -> list[Finding]:
    """The values of ``params`` (:class:`~meshviz.core.params.Params`) outside :data:`BOUNDS`,
    in the table's order."""
    d = params.to_dict()
    out = []
    for b in BOUNDS:
        v = d.get(b.section, {}).get(b.field)
        if v is None or isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        if (b.low is not None and v < b.low) or (b.high is not None and v > b.high):
            out.append(Finding(b, float(v)))
    return out
