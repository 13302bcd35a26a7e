"""Tides in the pipeline: read once per file onto the projected grid, then a metric per parameters."""

from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict

from ...errors import ParameterError
from ...params import MetricParams, TideParams
from .field import TidalField
from .formats import read_currents
from .tidalmetric import TidalMetric


def load_field(path: str, constituent: str, family: str | None, grid, bbox) -> TidalField:
    """The constituent's ellipses from ``path`` on ``grid`` (bbox in degrees W, E, S, N)."""
    currents = read_currents(path, constituent, family, bbox)
    return TidalField.from_currents(currents, grid)


def with_tides(prepared, p: TideParams):
    """``prepared`` with the tidal field of ``p`` (file, format, constituent) read onto its grid."""
    t0 = time.perf_counter()
    field = load_field(p.path, p.constituent, p.format, prepared.grid, prepared.bathymetry.bbox)
    seconds = {**prepared.seconds, "tides": time.perf_counter() - t0}
    return dataclasses.replace(prepared, tides=(_key(p), field), seconds=seconds,
                               _metrics=OrderedDict())


def _key(p: TideParams) -> tuple:
    return (p.path, p.format, p.constituent.lower())


def tidal_metric(prepared, params: MetricParams, p: TideParams) -> TidalMetric:
    """The bathymetric metric of ``params`` intersected with the tidal one of ``p``."""
    if prepared.tides is None or prepared.tides[0] != _key(p):
        raise ParameterError(f"tides {p.path!r} ({p.constituent}) were not read for this bathymetry "
                             "(prepare again with these tide parameters)")
    from ..paper import MetricField

    return TidalMetric(MetricField(prepared.grid, params), prepared.tides[1], p)
