"""The one reader of parameter files (TOML), shared by the CLI and the GUI.

Layout: the ``parameters`` of ``report.json`` (sections ``[metric]``, ``[domain]``,
``[mesher]``), lengths in metres, plus an optional top-level ``preset = "coarse" | "fine"`` that
gives the starting values the sections then override. Unknown keys and sections are errors.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

from .errors import ParameterError, ReadError, one_line
from .params import PRESETS, Params

_OFF = ("off", "none", "false", "no")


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


def merged_dict(data: dict, preset: str | None = None, where: str = "") -> tuple[str, dict]:
    """(preset name, nested parameter dict): ``preset`` (else ``data["preset"]``, else coarse)
    overridden section by section by ``data``. Values are not validated here (see
    :meth:`Params.from_dict`)."""
    preset = preset or data.get("preset") or "coarse"
    if preset not in PRESETS:
        raise ParameterError(f"{where + ': ' if where else ''}unknown preset {preset!r} "
                             f"(choose {', '.join(sorted(PRESETS))})")
    merged = PRESETS[preset].to_dict()
    for key, value in data.items():
        if key == "preset":
            continue
        if key not in merged:
            merged[key] = value  # from_dict names it as unknown
            continue
        if not isinstance(value, dict):
            raise ParameterError(f"{where + ': ' if where else ''}[{key}] must be a table, "
                                 f"got {type(value).__name__}")
        value = dict(value)
        if isinstance(value.get("hgrad"), str) and value["hgrad"].lower() in _OFF:
            value["hgrad"] = None
        merged[key].update(value)
    return preset, merged


def params_from_dict(merged: dict, where: str = "") -> Params:
    """:meth:`Params.from_dict`, with ``where`` (the file) prefixed to any error."""
    try:
        return Params.from_dict(merged)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}" if where else str(exc)) from None


def load_params(path, preset: str | None = None) -> tuple[str, Params]:
    """(preset name, Params) from the parameter file at ``path``."""
    name, merged = merged_dict(read_toml(path), preset, str(path))
    return name, params_from_dict(merged, str(path))
