"""A pass of a warm remesh that has landed, made displayable while the job goes on.

The core's warm remesh (``iter_warm``) yields each MMG2D pass as it lands,
a :class:`~meshviz.core.progress.MeshLanded`; the explorer shows it at
once, dimmed and marked "pass k, not final", with its gauges measured against the paper's
metric like a finished run's (eqs 8–10), so the histograms and the β layer follow the passes too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from meshviz.core.gauges.quality import QualityReport, assess
from meshviz.core.metric.timestep import with_time_step

from .geometry import build_geometry


@dataclass(frozen=True, eq=False)
class LandedPass:
    """What the map and the histograms need of a landed pass (the attributes of a RunResult
    they read).

    Attributes
    ----------
    mesh : Mesh
    params : Params
        The parameters the pass was made for.
    number : int
        The pass, 1-based.
    final : bool
        The last pass of its job (the gauges of the finished run follow).
    prepared : Prepared
    metric : Metric
        The paper's metric of ``params`` (the reference of :attr:`quality`).
    quality : QualityReport
    """

    mesh: object
    params: object
    number: int
    final: bool
    prepared: object
    metric: object
    quality: QualityReport
    predicted_elements: int
    quality_mesher: object = None
    hydrostatic: object = None


def pass_job(post, prepared, mesh, params, number: int, final: bool, key):
    """Worker: the gauges and the map geometry of a landed pass; returns (key, geometry)."""
    metric = prepared.metric(params.metric)
    landed = LandedPass(mesh, params, number, final, prepared, metric,
                        assess(mesh, metric, "paper"), prepared.predicted_elements(params.metric, params.tides))
    return key, build_geometry(landed)


def as_previous(result, landed):
    """``result`` (a RunResult of the same bathymetry) with a landed pass in its place: its
    mesh, the parameters it was made for, their metrics, sea and predicted size — what
    :func:`meshviz.core.remesh.iter_warm` reads of its ``previous`` — so that the next warm job
    starts from the newest mesh when a new slider value supersedes a job at a pass. The gauges
    are still ``result``'s (the warm remesh measures its own). Worker thread: the sea of other
    parameters is recomputed."""
    prepared, params = result.prepared, landed.params
    metric = prepared.metric(params.metric)
    mesher = prepared.metric(params.metric, params.tides) if params.tides.enabled else metric
    mesher = with_time_step(mesher, params.mesher)  # --min-dt
    return dataclasses.replace(
        result, params=params, metric=metric, mesher_metric=mesher,
        domain=prepared.domain(params.metric),
        predicted_elements=prepared.predicted_elements(params.metric, params.tides),
        meshed=dataclasses.replace(result.meshed, mesh=landed.mesh))
