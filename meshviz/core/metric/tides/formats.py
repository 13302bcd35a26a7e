"""The tidal file formats meshviz reads, as a table of named readers with detection.

``--tide-format`` names a family (``tpxo``, ``fes``, ``ellipse``); each family has one or more
readers, tried in order. With no format given, every reader's ``detect`` is asked in table order.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ...errors import ParameterError, ReadError
from ...params import TIDE_FORMATS
from . import atlas, cfellipse, fes, otis
from .currents import TidalCurrents


@dataclass(frozen=True)
class TideFormat:
    """One reader: ``detect(path) -> bool`` and ``read(path, constituent, bbox) -> TidalCurrents``."""

    name: str
    family: str
    description: str
    detect: Callable[[Path], bool]
    read: Callable[..., TidalCurrents]


FORMATS: tuple[TideFormat, ...] = (
    TideFormat("tpxo-atlas", "tpxo", "TPXO9/10 atlas netCDF: grid_*.nc + u_<con>_*.nc (transports, cm²/s)",
               atlas.detect, atlas.read),
    TideFormat("tpxo-otis", "tpxo", "TPXO in OTIS binary: grid + uv files or a Model_* file (transports, m²/s)",
               otis.detect, otis.read),
    TideFormat("fes", "fes", "FES2014/FES2022 netCDF: eastward (Ua, Ug) + northward (Va, Vg) velocity files",
               fes.detect, fes.read),
    TideFormat("ellipse", "ellipse", "CF netCDF of ellipse parameters (semi-axes, inclination)",
               cfellipse.detect, cfellipse.read),
)

#: ``--tide-format`` values: the families of the readers, in order (and exactly the names
#: :data:`meshviz.core.params.TIDE_FORMATS` lists for the command line).
FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(f.family for f in FORMATS))
if FAMILIES != TIDE_FORMATS:  # pragma: no cover — a table edit that forgot params.TIDE_FORMATS
    raise ImportError(f"the tidal readers' families {FAMILIES} differ from params.TIDE_FORMATS")


def detect_format(path, family: str | None = None) -> TideFormat:
    """The reader for ``path`` (restricted to ``family`` when given); ReadError if none fits."""
    p = Path(path)
    if not p.exists():
        raise ReadError(f"tidal file or directory not found: {p}")
    if family is not None and family not in FAMILIES:
        raise ParameterError(f"unknown tide format {family!r} (choose {', '.join(FAMILIES)})")
    candidates = [f for f in FORMATS if family is None or f.family == family]
    for f in candidates:
        if f.detect(p):
            return f
    wanted = ", ".join(f.description for f in candidates)
    raise ReadError(f"{p}: not a recognised tidal file or model directory (looked for {wanted})")


def read_currents(path, constituent: str = "m2", family: str | None = None, bbox=None) -> TidalCurrents:
    """``constituent`` currents from ``path`` (a file or a model directory) within ``bbox``
    (W, E, S, N degrees, plus a margin; None = everything)."""
    fmt = detect_format(path, family)
    return fmt.read(Path(path), constituent, bbox)
