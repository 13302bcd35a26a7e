"""Parameters ⇄ TOML (tomllib to read, tomli_w to write)."""

from __future__ import annotations

import tomllib
from pathlib import Path

from meshviz.core.errors import ParameterError, ReadError, WriteError
from meshviz.core.params import PRESETS, Params


def load_params(path) -> Params:
    """Params from a TOML file: sections [metric], [domain], [mesher]; optional ``preset`` key
    (``"coarse"``/``"fine"``) gives the starting values that the sections then override."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            d = tomllib.load(f)
    except FileNotFoundError:
        raise ReadError(f"cannot read {path}: no such file") from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ReadError(f"cannot read {path}: {exc}") from None
    preset = d.get("preset")
    if preset is not None:
        if preset not in PRESETS:
            raise ParameterError(f"{path}: unknown preset {preset!r} (known: {', '.join(PRESETS)})")
        base = PRESETS[preset].to_dict()
        for sec in ("metric", "domain", "mesher"):
            base[sec].update(d.get(sec, {}))
        d = base
    return Params.from_dict(d)


def save_params(path, params: Params) -> Path:
    import tomli_w

    path = Path(path)
    d = params.to_dict()
    # TOML has no null: drop None values (they are the defaults of crs, grid_spacing, hgrad)
    clean = {sec: {k: v for k, v in vals.items() if v is not None} for sec, vals in d.items()}
    try:
        path.write_text(tomli_w.dumps(clean))
    except OSError as exc:
        raise WriteError(f"cannot write {path}: {exc}") from None
    return path
