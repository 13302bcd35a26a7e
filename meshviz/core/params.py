"""Parameters as frozen, validated dataclasses, and the presets of Table 1.

All lengths are in **metres** here (the CLI and GUI show km). Every safeguard that the paper's
formulas do not print is a named parameter with its reason given in its docstring.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

from .errors import ParameterError


class FieldError(ParameterError):
    """A single parameter breaks its own rule; carries what a front end needs to re-word it.

    Attributes
    ----------
    field : str
        The parameter's name (e.g. ``"h_min"``).
    rule : str
        What it must be, e.g. ``"must be a positive number"``.
    value : object
        The value given.
    """

    def __init__(self, field: str, rule: str, value):
        self.field, self.rule, self.value = field, rule, value
        self.section: str | None = None  # set by Params.from_dict
        super().__init__(f"{field} {rule}, got {shown(value)}")


def shown(value) -> str:
    """A value as a user wrote it: TOML words for booleans and "nothing" for a missing value,
    numbers with up to 6 significant digits, text in quotes."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, str):
        return f'"{value}"'
    return str(value)


def _number(name: str, value, *, low: float = 0.0, low_open: bool = True,
            high: float | None = None) -> None:
    """``value`` must be a real number (not a boolean), finite, > low (or ≥ low), ≤ high."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > low if low_open else value >= low) and (high is None or value <= high)
    if not ok:
        if high is not None:
            rule = f"must be a number in [{low:g}, {high:g}]"
        elif low == 0:
            rule = "must be a positive number" if low_open else "must be a number ≥ 0"
        else:
            rule = f"must be a number {'>' if low_open else '≥'} {low:g}"
        raise FieldError(name, rule, value)


def _integer(name: str, value, low: int, high: int | None = None) -> None:
    if not (isinstance(value, int) and not isinstance(value, bool) and value >= low
            and (high is None or value <= high)):
        rule = (f"must be an integer in {low}..{high}" if high is not None
                else "must be a positive integer" if low == 1 else f"must be an integer ≥ {low}")
        raise FieldError(name, rule, value)


def _positive(name: str, value) -> None:
    _number(name, value)


@dataclass(frozen=True)
class MetricParams:
    """Design parameters of the metric, section 2 and Table 1.

    Attributes
    ----------
    D_star : float
        Reference depth D* of eq. (3), metres.
    h_star : float
        Target size h* at depth D* (eq. 3), metres.
    s : float
        Hydrostatic-consistency factor of eq. (5), dimensionless, 0 < s (the paper: s < δσ at the
        seabed; 0.3 coarse, 0.05 fine).
    h_min, h_max : float
        Bounds of h_par in eq. (6), metres.
    depth_min : float
        **Safeguard** (not printed in the paper): the depth D in the length scale of eq. (5) is
        ``max(D, depth_min)``, metres (eq. 6 keeps the true D). At the 0 m isobath D → 0 while
        ∇D does not, so eq. (5) gives h_perp → 0 along every coast; the paper's ETOPO-5 meshes
        have no such collapse, so some floor was implied. Default D*.
    max_anisotropy : float
        **Safeguard** (not printed in the paper): h_perp is raised to at least
        ``h_par / max_anisotropy``. Section 4 reports a largest anisotropy factor
        r = h_par/h_perp of "about 10".

    These two safeguards are the only departures from eqs (2)–(7): the metric built from these
    parameters (:class:`~meshviz.core.metric.paper.MetricField`) is the reference of every gauge.
    """

    D_star: float = 25.0
    h_star: float = 6_000.0
    s: float = 0.3
    h_min: float = 6_000.0
    h_max: float = 38_000.0
    depth_min: float = 25.0
    max_anisotropy: float = 10.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if f.name != "max_anisotropy":
                _positive(f.name, getattr(self, f.name))
        _number("max_anisotropy", self.max_anisotropy, low=1.0, low_open=False)
        if self.h_min > self.h_max:
            raise ParameterError(
                f"h_min ({self.h_min / 1e3:g} km) must not exceed h_max ({self.h_max / 1e3:g} km)"
            )


@dataclass(frozen=True)
class DomainParams:
    """How the sea is cut out of the bathymetry (section 4: coastline from ETOPO-5's 0 m isobath).

    Attributes
    ----------
    crs : str or None
        Target CRS ("EPSG:32630", a PROJ string, WKT); None picks the UTM zone of the bbox centre.
    grid_spacing : float or None
        Spacing of the projected grid on which D is resampled and ∇D differenced, metres; None
        uses the source grid's finest spacing over the bbox.
    island_area_factor : float
        Islands smaller than ``island_area_factor * h_min**2`` are dropped (merged into the sea):
        an island narrower than about one element cannot be resolved by the mesh anyway.
    channel_factor : float
        **Safeguard** (not in the paper): sea channels, spikes and slivers narrower than
        ``channel_factor * h_min`` are removed (morphological opening of the sea polygon). The 5′
        isobath has one-cell spikes in fjords that only degenerate elements can fill; 0 keeps all.
    """

    crs: str | None = None
    grid_spacing: float | None = None
    island_area_factor: float = 1.0
    channel_factor: float = 0.5

    def __post_init__(self) -> None:
        if self.crs is not None and not isinstance(self.crs, str):
            raise FieldError("crs", "must be text such as \"EPSG:32630\"", self.crs)
        if self.grid_spacing is not None:
            _positive("grid_spacing", self.grid_spacing)
        for name in ("island_area_factor", "channel_factor"):
            _number(name, getattr(self, name), low=0.0, low_open=False)


@dataclass(frozen=True)
class MesherParams:
    """Controls of the MMG2D loop.

    Attributes
    ----------
    hgrad : float or None
        **Safeguard**: MMG2D's metric gradation (ratio of sizes of neighbouring edges); None
        switches gradation off so the mesh follows the paper's metric as given.
    along_factor : float
        **Correction**, dimensionless, ≥ 1: MMG2D is handed h∥ ÷ ``along_factor`` where the
        metric is anisotropic (never below h⊥; h⊥ and the direction as the metric asks). MMG2D
        reads the metric at the vertices only; along a curving isobath an edge of length h∥
        spans a metric that turns within it, and eq. 9 measures it longer than MMG2D does (on
        coarse with 1: median 1.07 on the edges where r > 3, 1.02 elsewhere). The optimiser and
        every gauge use the metric as asked. 1 hands MMG2D the metric itself
        (docs/parameters.md, "What the mesher is handed").
    max_passes : int
        Remeshing passes at most (metric re-evaluated from the bathymetry at each pass).
    tolerance : float
        Stop when the vertex count changes by less than this fraction between passes.
    hausdorff : float
        The discrete coastline stays within ``hausdorff * h`` of the 0 m isobath polyline, with h
        the local boundary edge length (0.25 = a quarter of the local size).
    max_elements : int
        Element budget: a request whose predicted size exceeds it is refused before meshing.
    move_coast : bool
        Let MMG2D move the coast's vertices (within ``hausdorff`` × h_min of its input), putting
        them back on the 0 m isobath and splitting the edges that stray beyond the bound after
        every pass (:mod:`meshviz.core.meshing.coastfit`); no pass with the coast fixed follows.
        After the passes, coast vertices closer than the metric allows are merged
        (:mod:`~meshviz.core.meshing.coastrepair`) or slid along the isobath
        (:mod:`~meshviz.core.meshing.coastslide`) within the bound. False freezes the coast at
        its first discretisation (required edges throughout).
    optimise : bool
        After MMG2D, flip edges and move interior vertices where β < 0.6 in the metric MMG2D was
        handed, integrated along the edges as the gauges do (:mod:`meshviz.core.meshing.optimise`); the
        boundary and the elements' anisotropy are kept. False leaves MMG2D's mesh as it is.
    min_dt : float or None
        A time step the mesh must allow, seconds (``--min-dt``): before meshing, both sizes of
        the metric MMG2D is handed are raised to at least ``min_dt · √(g D) / courant``
        (:mod:`meshviz.core.metric.timestep`); the headline gauges stay against the paper's
        metric. None (the default) asks for none.
    courant : float
        The Courant number the model runs at, dimensionless, > 0 (``--courant``; 1 by
        default): the mesh allows Δt = courant × shortest edge / √(g D) per element.
    """

    hgrad: float | None = None
    along_factor: float = 1.03
    max_passes: int = 4
    tolerance: float = 0.01
    hausdorff: float = 0.25
    max_elements: int = 6_000_000
    move_coast: bool = True
    optimise: bool = True
    min_dt: float | None = None
    courant: float = 1.0

    def __post_init__(self) -> None:
        for name in ("move_coast", "optimise"):
            if not isinstance(getattr(self, name), bool):
                raise FieldError(name, "must be true or false", getattr(self, name))
        if self.hgrad is not None:
            try:
                _number("hgrad", self.hgrad, low=1.0)
            except FieldError as exc:
                raise FieldError("hgrad", 'must be a number > 1 or "off"', exc.value) from None
        _number("along_factor", self.along_factor, low=1.0, low_open=False)
        _integer("max_passes", self.max_passes, 1, 20)
        _positive("tolerance", self.tolerance)
        _positive("hausdorff", self.hausdorff)
        _integer("max_elements", self.max_elements, 1)
        if self.min_dt is not None:
            _number("min_dt", self.min_dt)
        _number("courant", self.courant)


#: The tidal file families ``TideParams.format`` (``--tide-format``) names; the readers of each
#: are in :mod:`meshviz.core.metric.tides.formats`, which checks its table against this list. Here, so
#: that the command line lists them without loading a reader.
TIDE_FORMATS: tuple[str, ...] = ("tpxo", "fes", "ellipse")


@dataclass(frozen=True)
class TideParams:
    """Tidal-ellipse anisotropy on the shelf (section 5, Fig. 6); off while ``path`` is None.

    On the shelf the privileged direction is the constituent's current-ellipse major axis, h_par
    is eq. (6)'s and h_perp = h_par / r with r = clip(tidal_fraction · major/minor, 1,
    max_anisotropy); this tidal metric is intersected with the bathymetric one (see
    :mod:`meshviz.core.metric.tides.tidalmetric`).

    Attributes
    ----------
    path : str or None
        Tidal file or model directory (TPXO OTIS or atlas netCDF, FES, CF ellipse file).
    format : str or None
        ``"tpxo"``, ``"fes"`` or ``"ellipse"``; None detects it from the files.
    constituent : str
        Constituent whose ellipses steer the metric (the paper: M2).
    tidal_depth : float
        The shelf: tides act where D < tidal_depth, metres (the paper's shelf break, 200 m).
    blend_width : float
        The tidal anisotropy fades out smoothly (smoothstep of log r) as D goes from
        ``tidal_depth − blend_width`` to ``tidal_depth``, metres; 0 = a sharp cut.
    tidal_fraction : float
        The "adequate fraction" of section 5: r = tidal_fraction · major/minor, dimensionless,
        > 0. The default 0.25 is calibrated on an Irish-Sea-shaped synthetic case so that the
        North and St George's Channels each get a median element anisotropy closest to 3
        (``scripts/tidal_fraction.py``).
    isotropy_threshold : float
        Where r < isotropy_threshold the tide is taken as rotary and the metric stays
        isotropic (as the bathymetry makes it), dimensionless, ≥ 1.
    min_speed : float
        **Safeguard**: where the semi-major axis is slower than this, m/s, the tide gives no
        direction (a weak current's axis is noise, and it does not channel the flow).
    """

    path: str | None = None
    format: str | None = None
    constituent: str = "m2"
    tidal_depth: float = 200.0
    blend_width: float = 50.0
    tidal_fraction: float = 0.25
    isotropy_threshold: float = 1.1
    min_speed: float = 0.01

    def __post_init__(self) -> None:
        if self.path is not None and not (isinstance(self.path, str) and self.path.strip()):
            raise ParameterError(f"tides path must be a non-empty string or None, got {self.path!r}")
        if self.format is not None and not (isinstance(self.format, str) and self.format.isidentifier()):
            raise ParameterError(f"tide format must be a name such as 'tpxo', got {self.format!r}")
        if not (isinstance(self.constituent, str) and self.constituent.strip().isalnum()):
            raise ParameterError(f"constituent must be a name such as 'm2', got {self.constituent!r}")
        _positive("tidal_depth", self.tidal_depth)
        _positive("tidal_fraction", self.tidal_fraction)
        for name in ("blend_width", "min_speed"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(f"{name} must be ≥ 0, got {v!r}")
        if self.blend_width > self.tidal_depth:
            raise ParameterError(f"blend_width ({self.blend_width:g} m) must not exceed "
                                 f"tidal_depth ({self.tidal_depth:g} m)")
        if not (isinstance(self.isotropy_threshold, (int, float)) and self.isotropy_threshold >= 1):
            raise ParameterError(f"isotropy_threshold must be ≥ 1, got {self.isotropy_threshold!r}")

    @property
    def enabled(self) -> bool:
        return self.path is not None


@dataclass(frozen=True)
class Params:
    """Everything one run needs besides the bathymetry."""

    metric: MetricParams = field(default_factory=MetricParams)
    domain: DomainParams = field(default_factory=DomainParams)
    mesher: MesherParams = field(default_factory=MesherParams)
    tides: TideParams = field(default_factory=TideParams)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Params":
        """Build from a nested dict (TOML / JSON); unknown keys are errors, missing keep defaults."""
        parts = {}
        for name, klass in (("metric", MetricParams), ("domain", DomainParams), ("mesher", MesherParams),
                            ("tides", TideParams)):
            sub = d.get(name, {})
            if not isinstance(sub, dict):
                raise ParameterError(f"[{name}] must be a table of parameters, got {shown(sub)}")
            sub = dict(sub)
            known = {f.name for f in fields(klass)}
            unknown = set(sub) - known
            if unknown:
                raise ParameterError(f"unknown {name} parameter(s): {', '.join(sorted(unknown))}")
            try:
                parts[name] = klass(**sub)
            except FieldError as exc:
                exc.section = name
                raise
            except TypeError as exc:  # wrong type reaching a comparison
                raise ParameterError(f"bad {name} parameters: {exc}") from None
        unknown = set(d) - {"metric", "domain", "mesher", "tides", "preset"}
        if unknown:
            raise ParameterError(f"unknown parameter section(s): {', '.join(sorted(unknown))}")
        return cls(**parts)


#: Table 1, coarse column (safeguards chosen to reproduce its counts; see docs/parameters.md and
#: docs/reproducing-table1.md).
COARSE = Params(metric=MetricParams())

#: Table 1, fine column.
FINE = Params(
    metric=MetricParams(
        D_star=10.0, h_star=500.0, s=0.05, h_min=500.0, h_max=5_000.0,
        depth_min=10.0, max_anisotropy=10.0,
    ),
)

PRESETS = {"coarse": COARSE, "fine": FINE}

#: Table 1's printed results, for comparison in reports.
TABLE1 = {
    "coarse": {"vertices": 29_121, "elements": 55_209, "edges": 84_355, "beta": 0.83, "gamma": 0.87},
    "fine": {"vertices": 865_754, "elements": 1_714_057, "edges": 2_579_855, "beta": 0.87, "gamma": 0.89},
}
