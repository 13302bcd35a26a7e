"""The whole job as small cached steps: bathymetry → projection → sea → metric → mesh → gauges.

:class:`Prepared` holds what depends only on the bathymetry and the domain parameters (the
projected grid, the sea); a :class:`~meshviz.core.metric.paper.MetricField` for any design parameters is
then cheap (``prepared.metric(params)``), which is what the GUI's live sliders need.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Generator, Sequence

import numpy as np

from .errors import BudgetError
from .gauges import hydrostatic
from .gauges.anisotropy import REGIONS, Region, region_table
from .gauges.quality import QualityReport, iter_assess
from .geo.grid import ProjectedGrid
from .geo.polar import is_polar
from .geo.projection import Projector
from .geo.sea import Domain, extract_domain
from .inputs.bathymetry import Bathymetry
from .meshing.isobath import Isobath, deviation
from .meshing.mesher import MeshResult, iter_mesh
from .meshing.optimise import iter_optimise
from .meshing.rework import iter_rework
from .metric.paper import Metric, MetricField
from .metric.timestep import with_time_step
from .params import MetricParams, Params, TideParams
from .progress import Heartbeat, Measuring, Progress, drain, relay


@dataclass(frozen=True, eq=False)
class Prepared:
    """Bathymetry projected and the sea extracted (independent of the metric parameters).

    Attributes
    ----------
    bathymetry : Bathymetry
    grid : ProjectedGrid
        D and ∇D on the projected grid.
    sea : Domain
        The sea with **all** islands; :meth:`domain` applies the island-area threshold.
    seconds : dict
        Timings of the steps, s.
    """

    bathymetry: Bathymetry
    grid: ProjectedGrid
    sea: Domain
    island_area_factor: float = 1.0
    channel_factor: float = 0.0
    seconds: dict = field(default_factory=dict)
    #: Tidal ellipses on ``grid`` (section 5), read by :func:`prepare` when the tides are on.
    tides: object = None
    #: The sources (:class:`meshviz.core.inputs.mosaic.Mosaic`) when :func:`prepare` was handed them
    #: (the CLI always does); ``bathymetry`` is then their blend on the first one's grid. None
    #: when it was handed one :class:`Bathymetry`.
    mosaic: object = None
    _metrics: OrderedDict = field(default_factory=OrderedDict, repr=False)
    # The GUI thread and the meshing worker both ask for metrics: guard the LRU cache.
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def projector(self) -> Projector:
        return self.grid.projector

    def metric(self, params: MetricParams, tides: TideParams | None = None) -> Metric:
        """The metric field for ``params`` (the last few are kept: their grids are costly),
        intersected with the tidal metric when ``tides`` is enabled (section 5)."""
        key = (params, tides if tides is not None and tides.enabled else None)
        with self._lock:
            mf = self._metrics.pop(key, None) or self._build_metric(*key)
            self._metrics[key] = mf
            while len(self._metrics) > 4:
                self._metrics.popitem(last=False)
        return mf

    def _build_metric(self, params: MetricParams, tides: TideParams | None) -> Metric:
        if tides is None:
            return MetricField(self.grid, params)
        from .metric.tides.prepare import tidal_metric

        return tidal_metric(self, params, tides)

    def domain(self, params: MetricParams) -> Domain:
        """The sea with islands smaller than ``island_area_factor · h_min²`` dropped and
        channels narrower than ``channel_factor · h_min`` removed (see DomainParams)."""
        dom = self.sea.with_min_island_area(self.island_area_factor * params.h_min**2)
        k = float(np.median(self.grid.scale))  # projected metres per true metre, for the radius
        return dom.opened(0.5 * self.channel_factor * params.h_min * k)

    @cached_property
    def sea_mask(self) -> np.ndarray:
        """(ny, nx) bool: grid nodes inside the sea polygon (all islands as holes)."""
        g = self.grid
        X, Y = np.meshgrid(g.x, g.y)
        return self.sea.contains(np.column_stack([X.ravel(), Y.ravel()])).reshape(g.shape)

    def predicted_elements(self, params: MetricParams, tides: TideParams | None = None) -> int:
        """Density integral (4/√3)∫dA/(h_par h_perp) over the sea: the ideal element count."""
        return int(round(self.metric(params, tides).density(self.sea_mask)))


def prepare(bathy, params: Params, coastline=None, domain=None) -> Prepared:
    """Project ``bathy`` and extract the sea (see :mod:`~meshviz.core.geo.sea`).

    ``bathy``: a :class:`Bathymetry`, or several bathymetries — a
    :class:`~meshviz.core.inputs.mosaic.Mosaic` or a sequence of sources in priority order (blended
    with the default band), see :mod:`meshviz.core.inputs.mosaic`. ``coastline``
    (:class:`~meshviz.core.inputs.coastline.Coastline`, optional): land that cuts the sea out of the
    bathymetry's water (GSHHG, OSM land polygons, ...). ``domain``
    (:class:`~meshviz.core.inputs.domainfile.DomainFile`, optional): the sea drawn in a file, meshed
    instead of the bathymetry's water.
    """
    t0 = time.perf_counter()
    mosaic = None
    if not isinstance(bathy, Bathymetry):
        from .inputs.mosaic import as_mosaic

        mosaic = as_mosaic(bathy)
        bathy = mosaic.base
    # lon centred on the bbox; a polar cap or a box across a pole gets the polar stereographic
    projector = Projector.for_grid(params.domain.crs, bathy)
    grid = (ProjectedGrid.from_bathymetry(bathy, projector, params.domain.grid_spacing)
            if mosaic is None else mosaic.projected_grid(projector, params.domain.grid_spacing))
    t1 = time.perf_counter()
    land = None if coastline is None else coastline.land
    if domain is not None:
        sea = domain.to_domain(projector, bathy)
    else:
        sea = extract_domain(bathy, projector, 0.0, land=land)
    t2 = time.perf_counter()
    prepared = Prepared(bathy, grid, sea, params.domain.island_area_factor,
                        params.domain.channel_factor, {"grid": t1 - t0, "domain": t2 - t1},
                        mosaic=mosaic)
    if params.tides.enabled:
        from .errors import ParameterError

        if getattr(grid, "turned", False) or is_polar(bathy):  # the ellipses are east/north
            raise ParameterError("tides are not supported within a few hundred km of a pole (the "
                                 "grid's east/north frame turns there): mesh it without --tides")
        from .metric.tides.prepare import with_tides

        prepared = with_tides(prepared, params.tides)
    return prepared


@dataclass(frozen=True, eq=False)
class RunResult:
    """A finished run: the mesh, how it meets the paper's metric, and timings.

    Attributes
    ----------
    metric : Metric
        The reference metric: the paper's (eqs 2–7 with the depth floor and the anisotropy cap).
    mesher_metric : Metric
        What MMG2D was handed: the same object as ``metric``, or with ``params.tides`` enabled
        its intersection with the tidal metric of section 5.
    quality : QualityReport
        β, γ of the mesh against ``metric`` (eqs 8–10): the headline gauges.
    quality_mesher : QualityReport or None
        The same against ``mesher_metric`` when it differs from ``metric``, else None.
    anisotropy : list of dict
        :func:`~meshviz.core.gauges.anisotropy.region_table` of the mesh against ``metric``.
    hydrostatic : dict
        :func:`~meshviz.core.gauges.hydrostatic.summary` of the mesh (eq. 4, rx0).
    """

    prepared: Prepared
    params: Params
    domain: Domain
    metric: Metric
    mesher_metric: Metric
    meshed: MeshResult
    quality: QualityReport
    quality_mesher: QualityReport | None
    anisotropy: list
    hydrostatic: dict
    predicted_elements: int
    seconds: dict
    #: β and γ near the round-1 cuts vs the rest (tiled runs only; see tiling.seam_gauges).
    seams: dict | None = None

    @property
    def mesh(self):
        return self.meshed.mesh


@dataclass(frozen=True, eq=False)
class Targets:
    """What a run of some parameters aims at, decided before meshing.

    Attributes
    ----------
    metric : Metric
        The reference metric: the paper's (eqs 2–7 with the depth floor and the anisotropy cap),
        against which the headline gauges are measured.
    mesher_metric : Metric
        What MMG2D is handed: ``metric`` itself, or with the tides on its intersection with the
        tidal metric of section 5, floored for ``params.mesher.min_dt`` when a time step is asked
        (:mod:`meshviz.core.metric.timestep`).
    predicted : int
        The density integral's element count for ``mesher_metric`` over the sea.
    domain : Domain
        The sea for these parameters (islands and channels below the size thresholds removed).
    """

    metric: Metric
    mesher_metric: Metric
    predicted: int
    domain: Domain


def targets(prepared: Prepared, params: Params) -> Targets:
    """The :class:`Targets` of ``params``; raises :class:`BudgetError` when the density integral
    predicts more than ``params.mesher.max_elements`` elements.

    The reference of the headline gauges is always the paper's metric (eqs 2–7, depth floor and
    anisotropy cap only); every conditioning tried lowered the gauges against it
    (docs/parameters.md, "What the mesher is handed"), so MMG2D gets the paper's metric itself,
    or, with the tides on, its intersection with the tidal metric, whose gauges are then
    reported second.
    """
    metric = prepared.metric(params.metric)
    mesher_metric = prepared.metric(params.metric, params.tides) if params.tides.enabled else metric
    mesher_metric = with_time_step(mesher_metric, params.mesher)  # --min-dt: sizes floored for MMG2D
    predicted = (prepared.predicted_elements(params.metric, params.tides) if params.mesher.min_dt is None
                 else int(round(mesher_metric.density(prepared.sea_mask))))
    check_budget(predicted, params)
    return Targets(metric, mesher_metric, predicted, prepared.domain(params.metric))


def iter_run(
    prepared: Prepared, params: Params, cancel: Callable[[], bool] | None = None,
    regions: Sequence[Region] = REGIONS, tiling=None,
) -> Generator[Progress, None, RunResult]:
    """Mesh and assess; yields :class:`Progress`, returns :class:`RunResult`.

    ``tiling`` (:class:`meshviz.core.meshing.tiling.TilingParams` or None) meshes in parallel
    tiles when the prediction is above its threshold or tiles are asked for.

    ``regions`` are the lon/lat boxes whose realised anisotropy is reported
    (:data:`~meshviz.core.gauges.anisotropy.REGIONS` by default). Raises :class:`BudgetError`
    before meshing when the density integral predicts more than ``params.mesher.max_elements``
    elements.
    """
    t0 = time.perf_counter()
    aims = targets(prepared, params)
    k = 1 if tiling is None else _tile_count(aims, tiling)
    if k > 1:
        from .meshing.tiling.run import iter_tiled_mesh

        meshed = yield from iter_tiled_mesh(aims.domain, aims.mesher_metric, params.mesher, tiling, k, cancel)
    else:
        meshed = yield from iter_mesh(aims.domain, aims.mesher_metric, params.mesher, cancel)
    return (yield from iter_finish(prepared, params, aims, meshed, regions, t0))


def _tile_count(aims: Targets, tiling) -> int:
    """The pipeline's choice of one sea or tiles; a warning when workers or a scheduler were
    asked for a job that does not tile."""
    from .meshing.tiling.plan import tile_count

    k = tile_count(aims.mesher_metric, tiling, aims.predicted)
    if k == 1 and (tiling.workers not in (None, 1) or tiling.scheduler):
        import warnings

        from .errors import MeshvizWarning

        where = f"the Dask scheduler {tiling.scheduler}" if tiling.scheduler else f"{tiling.workers} workers"
        warnings.warn(f"these parameters predict {aims.predicted:,} elements, below the "
                      f"{tiling.threshold:,} from which a mesh is tiled: it is meshed in one "
                      f"piece on this machine, not on {where} (--tiles K tiles it anyway)",
                      MeshvizWarning, stacklevel=3)
    return k


def check_budget(predicted: int, params: Params) -> None:
    """BudgetError before meshing when the density integral predicts more than
    ``params.mesher.max_elements`` elements."""
    if predicted > params.mesher.max_elements:
        raise BudgetError(
            f"these parameters predict about {predicted:,} elements, over the budget of "
            f"{params.mesher.max_elements:,} (raise max_elements or coarsen h_min / h*)"
        )


def iter_optimised(prepared: Prepared, params: Params, aims: Targets, meshed: MeshResult, t0: float | None = None):
    """The optimiser on ``meshed`` (when asked), then the patches around its worst elements meshed
    again (:mod:`meshviz.core.meshing.rework`), validated again; yields Progress, returns the
    MeshResult with the final mesh, ``optimised`` (its counts, ``rework`` among them) and the
    coast fit of the final mesh."""
    if not params.mesher.optimise:
        return meshed
    t = time.perf_counter()
    mesh, info = yield from iter_optimise(meshed.mesh, aims.mesher_metric, prepared.projector, t0)
    # where no local change mends an element, its patch meshed again (meshing/rework.py)
    isobath = Isobath(aims.domain) if params.mesher.move_coast and meshed.coast_fit else None
    mesh, rework = yield from iter_rework(mesh, aims.mesher_metric, params.mesher, prepared.projector, isobath)
    info["rework"] = rework
    coast_fit = meshed.coast_fit
    if rework["coast_free"]:
        # the coast moved in a patch: its deviation and shifts are the final mesh's; its counts
        # stay those after the coast fit (the optimiser's and the patches' changes are theirs)
        coast_fit = {**coast_fit, **deviation(mesh.points, mesh.boundary_edges, mesh.boundary_tags, isobath),
                     "shifted": coast_fit.get("shifted", 0) - rework["shifted_gone"] + rework["shifted_new"]}
    # flips and moves keep every triangle positive by construction; checked again here,
    # since every mesh meshviz returns or writes is validated
    mesh.validate()
    return dataclasses.replace(meshed, mesh=mesh, optimised=info, coast_fit=coast_fit,
                               seconds={**meshed.seconds, "optimise": time.perf_counter() - t})


def iter_finish(prepared: Prepared, params: Params, aims: Targets, meshed: MeshResult,
                regions: Sequence[Region] = REGIONS, t0: float | None = None,
                ) -> Generator[Progress, None, RunResult]:
    """After MMG2D: the optimiser (when asked), the validity check, and the gauges against the
    paper's metric (eqs 8–10), the slope regions and eq. 4; returns the :class:`RunResult`. The
    cold run (:func:`iter_run`) and the warm one (:func:`meshviz.core.remesh.iter_warm`) end
    here. Yields a :class:`Measuring` with the finished mesh before the gauges, then heartbeats."""
    t0 = time.perf_counter() if t0 is None else t0
    meshed = yield from iter_optimised(prepared, params, aims, meshed, t0)
    # every boundary edge named: coast, open-west/south/east/north, or a domain file's tag
    from .geo.segments import label_boundary

    meshed = dataclasses.replace(meshed, mesh=label_boundary(meshed.mesh, aims.domain, prepared.bathymetry.bbox))
    t1 = time.perf_counter()
    npass = len(meshed.passes)
    mesh = meshed.mesh
    yield Measuring("quality", npass, npass, mesh.n_vertices, mesh.n_elements, t1 - t0, "measuring gauges",
                    mesh=mesh)

    def beat(s):  # heartbeats while the edge lengths are measured
        return Heartbeat("quality", npass, npass, mesh.n_vertices, mesh.n_elements, time.perf_counter() - t0,
                         f"measuring gauges: {s:.0f} s", running=s)

    quality = yield from relay(iter_assess(mesh, aims.metric, "paper"), beat)
    quality_mesher = None if aims.mesher_metric is aims.metric else (
        yield from relay(iter_assess(mesh, aims.mesher_metric, getattr(aims.mesher_metric, "label", "paper ∩ tidal")),
                         beat))
    anisotropy = region_table(mesh, aims.metric, regions)
    depth = prepared.grid.sample(mesh.points)[0]
    hydro = hydrostatic.summary(mesh.triangles, depth, params.metric.s, params.metric.depth_min)
    seams = None
    if meshed.cuts is not None:
        from .meshing.tiling.seams import seam_gauges

        seams = seam_gauges(mesh, aims.metric, quality.beta, quality.gamma, quality.edges, meshed.cuts)
    t2 = time.perf_counter()
    seconds = {**prepared.seconds, "mesh": meshed.seconds, "quality": t2 - t1, "run": t2 - t0}
    return RunResult(prepared, params, aims.domain, aims.metric, aims.mesher_metric, meshed, quality,
                     quality_mesher, anisotropy, hydro, aims.predicted, seconds, seams)


def run(bathy: Bathymetry, params: Params, on_progress=None, cancel=None, tiling=None) -> RunResult:
    """Everything, to the end; ``on_progress(Progress)`` is called at each step."""
    return drain(iter_run(prepare(bathy, params), params, cancel, tiling=tiling), on_progress)
