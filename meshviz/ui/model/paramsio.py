"""Parameters ⇄ TOML: the core's reader, tomli_w to write."""

from __future__ import annotations

from pathlib import Path

from meshviz.core.inputs import paramfile
from meshviz.core.io.atomic import atomic_path
from meshviz.core.params import Params


def load_params(path, preset: str | None = None) -> Params:
    """Params from a TOML file, read as the CLI reads it (:mod:`meshviz.core.inputs.paramfile`):
    ``preset`` (else the file's ``preset`` key, else coarse) overridden by its sections."""
    return paramfile.load_params(path, preset)[1]


def save_params(path, params: Params) -> Path:
    import tomli_w

    path = Path(path)
    d = params.to_dict()
    # TOML has no null: drop None values (they are the defaults of crs, grid_spacing, hgrad)
    clean = {sec: {k: v for k, v in vals.items() if v is not None} for sec, vals in d.items()}
    # Atomic (a failed save keeps the old file); atomic_path raises WriteError naming ``path``.
    with atomic_path(path) as tmp:
        tmp.write_text(tomli_w.dumps(clean), encoding="utf-8")
    return path
