"""The whole job as small cached steps: bathymetry → projection → sea → metric → mesh → gauges.

:class:`Prepared` holds what depends only on the bathymetry and the domain parameters (the
projected grid, the sea); a :class:`~meshviz.core.metric.MetricField` for any design parameters is
then cheap (``prepared.metric(params)``), which is what the GUI's live sliders need.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Generator

import numpy as np

from .bathymetry import Bathymetry
from .domain import Domain, extract_domain
from .errors import BudgetError
from .grid import ProjectedGrid
from .mesher import MeshResult, iter_mesh
from .metric import MetricField
from .params import MetricParams, Params
from .progress import Progress, drain
from .projection import Projector, resolve_crs
from .quality import QualityReport, assess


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
    _metrics: OrderedDict = field(default_factory=OrderedDict, repr=False)
    # The GUI thread and the meshing worker both ask for metrics: guard the LRU cache.
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def projector(self) -> Projector:
        return self.grid.projector

    def metric(self, params: MetricParams) -> MetricField:
        """The metric field for ``params`` (the last few are kept: their grids are costly)."""
        with self._lock:
            mf = self._metrics.pop(params, None) or MetricField(self.grid, params)
            self._metrics[params] = mf
            while len(self._metrics) > 4:
                self._metrics.popitem(last=False)
        return mf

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

    def predicted_elements(self, params: MetricParams) -> int:
        """Density integral (4/√3)∫dA/(h_par h_perp) over the sea: the ideal element count."""
        return int(round(self.metric(params).density(self.sea_mask)))


def prepare(bathy: Bathymetry, params: Params) -> Prepared:
    """Project ``bathy`` and extract the sea (see :mod:`~meshviz.core.domain`)."""
    t0 = time.perf_counter()
    projector = Projector(resolve_crs(params.domain.crs, bathy.bbox))
    grid = ProjectedGrid.from_bathymetry(bathy, projector, params.domain.grid_spacing)
    t1 = time.perf_counter()
    sea = extract_domain(bathy, projector, 0.0)
    t2 = time.perf_counter()
    return Prepared(bathy, grid, sea, params.domain.island_area_factor,
                    params.domain.channel_factor, {"grid": t1 - t0, "domain": t2 - t1})


@dataclass(frozen=True, eq=False)
class RunResult:
    """A finished run: the mesh, its gauges against both metrics, and timings."""

    prepared: Prepared
    params: Params
    domain: Domain
    metric: MetricField
    meshed: MeshResult
    quality: QualityReport
    quality_raw: QualityReport
    predicted_elements: int
    seconds: dict
    #: β and γ near the round-1 cuts vs the rest (tiled runs only; see tiling.seam_gauges).
    seams: dict | None = None

    @property
    def mesh(self):
        return self.meshed.mesh


def iter_run(
    prepared: Prepared, params: Params, cancel: Callable[[], bool] | None = None, tiling=None,
) -> Generator[Progress, None, RunResult]:
    """Mesh and assess; yields :class:`Progress`, returns :class:`RunResult`.

    ``tiling`` (:class:`meshviz.core.tiling.TilingParams` or None) meshes in parallel tiles when
    the prediction is above its threshold or tiles are asked for.

    Raises :class:`BudgetError` before meshing when the density integral predicts more than
    ``params.mesher.max_elements`` elements.
    """
    t0 = time.perf_counter()
    metric = prepared.metric(params.metric)
    predicted = prepared.predicted_elements(params.metric)
    if predicted > params.mesher.max_elements:
        raise BudgetError(
            f"these parameters predict about {predicted:,} elements, over the budget of "
            f"{params.mesher.max_elements:,} (raise max_elements or coarsen h_min / h*)"
        )
    domain = prepared.domain(params.metric)
    meshed = yield from iter_mesh(domain, metric, params.mesher, cancel, tiling)
    t1 = time.perf_counter()
    npass = len(meshed.passes)
    yield Progress("quality", npass, npass, meshed.mesh.n_vertices, meshed.mesh.n_elements,
                   t1 - t0, "measuring gauges")
    quality = assess(meshed.mesh, metric, "mesher")
    quality_raw = assess(meshed.mesh, metric.with_params(params.metric.raw()), "raw")
    seams = None
    if meshed.cuts is not None:
        from .tiling import seam_gauges

        seams = seam_gauges(meshed.mesh, metric, quality.beta, quality.gamma, quality.edges, meshed.cuts)
    t2 = time.perf_counter()
    seconds = {**prepared.seconds, "mesh": meshed.seconds, "quality": t2 - t1, "run": t2 - t0}
    return RunResult(prepared, params, domain, metric, meshed, quality, quality_raw, predicted, seconds, seams)


def run(bathy: Bathymetry, params: Params, on_progress=None, cancel=None, tiling=None) -> RunResult:
    """Everything, to the end; ``on_progress(Progress)`` is called at each step."""
    return drain(iter_run(prepare(bathy, params), params, cancel, tiling), on_progress)
