"""The one reader of parameter files (TOML), shared by the CLI and the GUI.

Layout: the ``parameters`` of ``report.json`` (sections ``[metric]``, ``[domain]``,
``[mesher]``), plus an optional top-level ``preset = "coarse" | "fine"`` that gives the starting
values the sections then override. Unknown keys and sections are errors.

Lengths (:data:`LENGTH_FIELDS`) are metres when written as bare numbers, or a number with a unit
as text: ``h_min = "6 km"``, ``D_star = "25 m"`` (units: :data:`LENGTH_UNITS`); times
(:data:`TIME_FIELDS`) seconds, or ``min_dt = "30 s"`` (units: :data:`TIME_UNITS`).
``hgrad = "off"`` switches MMG2D's gradation off.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..errors import ParameterError, ReadError, one_line
from ..params import PRESETS, FieldError, Params, shown
from .units import KNOWN, METRES_PER, hint, unit_phrase

_OFF = ("off", "none", "false", "no")

#: Parameters that are lengths, per section: they accept unit strings.
LENGTH_FIELDS = {"metric": ("D_star", "h_star", "h_min", "h_max", "depth_min"),
                 "domain": ("grid_spacing",)}
#: Parameters that are times, per section: they accept unit strings (``min_dt = "30 s"``).
TIME_FIELDS = {"mesher": ("min_dt",)}
#: Unit spellings -> seconds per unit.
TIME_UNITS = {"s": 1.0, "sec": 1.0, "second": 1.0, "seconds": 1.0, "min": 60.0, "minute": 60.0,
              "minutes": 60.0, "h": 3600.0, "hour": 3600.0, "hours": 3600.0}
#: Unit spellings -> metres per unit (m, km, cm, ft, fathom, nmi, ...: :mod:`meshviz.core.inputs.units`).
LENGTH_UNITS = METRES_PER
_QUANTITY = re.compile(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z][A-Za-z _\-]*?)"
                       r"\s*\Z")

#: The note the budget error carries when lengths came from a file.
BARE_METRES = 'bare numbers in a parameter file are metres: write h_min = "6 km" for kilometres'


def read_toml(path) -> dict:
    """The TOML file at ``path`` as a dict; ReadError / ParameterError with one clear line."""
    p = Path(path)
    if not p.is_file():
        raise ReadError(f"parameter file not found: {p}" if not p.exists()
                        else f"parameter path is not a file: {p}")
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{p}: not valid TOML ({one_line(exc)})") from None
    except OSError as exc:
        raise ReadError(f"cannot read {p}: {exc.strerror or one_line(exc)}") from None


def length(value, name: str = "value"):
    """A length in metres from a bare number (metres) or text ``"<number> <unit>"``.

    Anything else is returned unchanged, for the parameter's own check to refuse.

    Raises
    ------
    ParameterError
        Text that is not a number with a known length unit.
    """
    if not isinstance(value, str):
        return value
    match = _QUANTITY.match(value)
    unit = unit_phrase(match.group(2)) if match else ""
    if unit not in LENGTH_UNITS:
        raise ParameterError(f'{name} must be a length such as 25000, "25 km" or "500 m" '
                             f"(units: {KNOWN}), got {shown(value)}{hint(unit)}")
    return float(match.group(1)) * LENGTH_UNITS[unit]


def duration(value, name: str = "value"):
    """A time in seconds from a bare number (seconds) or text ``"<number> <unit>"`` (s, min,
    h); anything else unchanged, for the parameter's own check to refuse."""
    if not isinstance(value, str):
        return value
    match = _QUANTITY.match(value)
    unit = match.group(2).strip().lower() if match else ""
    if unit not in TIME_UNITS:
        raise ParameterError(f'{name} must be a time such as 30, "30 s" or "2 min" (units: s, min, h), '
                             f"got {shown(value)}")
    return float(match.group(1)) * TIME_UNITS[unit]


def merged_dict(data: dict, preset: str | None = None, where: str = "") -> tuple[str, dict]:
    """(preset name, nested parameter dict): ``preset`` (else ``data["preset"]``, else coarse)
    overridden section by section by ``data``, lengths converted to metres. Values are not
    validated here (see :meth:`Params.from_dict`)."""
    prefix = f"{where}: " if where else ""
    preset = preset or data.get("preset") or "coarse"
    if preset not in PRESETS:
        raise ParameterError(f"{prefix}unknown preset {shown(preset)} "
                             f"(choose {', '.join(sorted(PRESETS))})")
    merged = PRESETS[preset].to_dict()
    for key, value in data.items():
        if key == "preset":
            continue
        if key not in merged:
            merged[key] = value  # from_dict names it as unknown
            continue
        if not isinstance(value, dict):
            raise ParameterError(f"{prefix}[{key}] must be a table, got {shown(value)}")
        value = dict(value)
        if isinstance(value.get("hgrad"), str) and value["hgrad"].lower() in _OFF:
            value["hgrad"] = None
        for names, convert in ((LENGTH_FIELDS, length), (TIME_FIELDS, duration)):
            for name in names.get(key, ()):
                if name in value:
                    try:
                        value[name] = convert(value[name], name)
                    except ParameterError as exc:
                        raise ParameterError(f"{prefix}{exc}") from None
        merged[key].update(value)
    return preset, merged


def params_from_dict(merged: dict, where: str = "") -> Params:
    """:meth:`Params.from_dict`, with ``where`` (the file) prefixed to any error; lengths are
    said to be metres."""
    try:
        return Params.from_dict(merged)
    except FieldError as exc:
        number = isinstance(exc.value, (int, float)) and not isinstance(exc.value, bool)
        unit = (" m" if number and exc.field in LENGTH_FIELDS.get(exc.section or "", ())
                else " s" if number and exc.field in TIME_FIELDS.get(exc.section or "", ()) else "")
        msg = f"{exc.field} {exc.rule}, got {shown(exc.value)}{unit}"
        raise ParameterError(f"{where}: {msg}" if where else msg) from None
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}" if where else str(exc)) from None


def load_params(path, preset: str | None = None) -> tuple[str, Params]:
    """(preset name, Params) from the parameter file at ``path``."""
    name, merged = merged_dict(read_toml(path), preset, str(path))
    return name, params_from_dict(merged, str(path))
