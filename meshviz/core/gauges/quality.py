"""Mesh quality gauges of section 3: shape gauge β_e (eq. 8) and edge gauge γ_f (eq. 10).

Edge lengths in the metric, eq. (9), are integrated along each straight edge by a composite
3-point Gauss–Legendre rule, pieces no longer than one cell of the metric's grid
(:func:`~meshviz.core.metric.paper.segment_lengths`), the metric evaluated from the bathymetry at every
quadrature point — not one midpoint sample and not interpolated from the vertices.

In a metric that varies inside an element, the three metric edge lengths need not satisfy the
triangle inequality; eq. (8) then gives β = 0 (the product under its root is negative).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Generator

import numpy as np

from ..mesh import Mesh
from ..metric.paper import Metric, segment_lengths

SQRT2 = float(np.sqrt(2.0))

#: Histogram bins on [0, 1] (values outside are clipped into the end bins).
HIST_BINS = np.linspace(0.0, 1.0, 51)


#: Edges from which the lengths are measured in forked processes, one per core.
PARALLEL_EDGES = 40_000


def iter_edge_lengths(mesh: Mesh, metric: Metric, edges: np.ndarray | None = None,
                      chunk: int = 16_384, workers: int | None = None) -> Generator[float, None, np.ndarray]:
    """b_f of eq. (9) for each edge (e, 2) of ``mesh`` (all unique edges by default), shape (e,);
    yields the seconds elapsed every 0.5 s while forked processes measure (heartbeats).

    Any :class:`Metric` is sampled through ``tensor_at`` in chunks of ``chunk`` edges (small
    enough for the temporaries to stay in cache: docs/performance.md, "Constants and the
    measurements behind them"), the chunks spread over ``workers`` forked processes (default: the cores) from
    :data:`PARALLEL_EDGES` edges.
    """
    import os

    from ..executor import fork_map

    edges = mesh.edges() if edges is None else edges
    pts = mesh.points

    def lengths(start: int, stop: int) -> np.ndarray:
        out = np.empty(stop - start)
        for s in range(start, stop, chunk):
            e = edges[s:min(s + chunk, stop)]
            out[s - start:s - start + len(e)] = segment_lengths(pts[e[:, 0]], pts[e[:, 1]], metric)
        return out

    w = workers or os.cpu_count() or 1
    if w <= 1 or len(edges) < PARALLEL_EDGES:
        return lengths(0, len(edges))
    cuts = np.linspace(0, len(edges), w + 1).astype(int)
    gen = fork_map(lengths, [(int(a), int(b)) for a, b in zip(cuts[:-1], cuts[1:])])
    while True:
        try:
            tick = next(gen)
        except StopIteration as stop:
            return np.concatenate(stop.value)
        yield tick.seconds


def edge_lengths(mesh: Mesh, metric: Metric, edges: np.ndarray | None = None,
                 chunk: int = 16_384, workers: int | None = None) -> np.ndarray:
    """:func:`iter_edge_lengths` to the end: b_f of eq. (9) per edge, shape (e,)."""
    return _last(iter_edge_lengths(mesh, metric, edges, chunk, workers))


def _last(gen):
    while True:
        try:
            next(gen)
        except StopIteration as stop:
            return stop.value


def shape_gauge(b: np.ndarray) -> np.ndarray:
    """β_e of eq. (8) from the three metric edge lengths ``b`` (m, 3) of each element → (m,).

    β = √(3 b Π(b − 2 b_i)) / (b max_i b_i), b the perimeter; 1 for an equilateral triangle,
    0 for a degenerate one. A product < 0 (edge lengths violating the triangle inequality, possible
    in a varying metric) gives 0.
    """
    per = b.sum(axis=1)
    prod = np.prod(per[:, None] - 2.0 * b, axis=1)
    return np.sqrt(np.maximum(3.0 * per * prod, 0.0)) / (per * b.max(axis=1))


def edge_gauge(b: np.ndarray) -> np.ndarray:
    """γ_f = 1 − |b_f − 1| of eq. (10); 1 for a unit edge, may be negative for long edges."""
    return 1.0 - np.abs(b - 1.0)


def summary(values: np.ndarray) -> dict:
    """Mean, min, percentiles 1 / 5 / 50 and a histogram normalised to unit area on [0, 1]."""
    hist, _ = np.histogram(np.clip(values, 0.0, 1.0), bins=HIST_BINS, density=True)
    p1, p5, p50 = np.percentile(values, [1, 5, 50])
    return {
        "mean": float(values.mean()), "min": float(values.min()),
        "p1": float(p1), "p5": float(p5), "p50": float(p50),
        "below_0.5": int((values < 0.5).sum()),
        "histogram": hist.round(5).tolist(),
    }


@dataclass(frozen=True, eq=False)
class QualityReport:
    """Gauges of one mesh against one metric.

    Attributes
    ----------
    beta : (m,) float64
        Shape gauge per element (eq. 8).
    gamma : (e,) float64
        Edge gauge per edge (eq. 10), edges in the order of ``edges``.
    lengths : (e,) float64
        Metric edge lengths b_f (eq. 9).
    edges : (e, 2) int64
        Unique edges of the mesh.
    element_edges : (m, 3) int64
        Index into ``edges`` of each element's edges (opposite vertices 2, 0, 1).
    """

    beta: np.ndarray
    gamma: np.ndarray
    lengths: np.ndarray
    edges: np.ndarray
    element_edges: np.ndarray
    label: str = ""
    extra: dict = field(default_factory=dict)

    def summary(self) -> dict:
        inside = (self.lengths >= 1 / SQRT2) & (self.lengths <= SQRT2)
        return {
            "metric": self.label,
            "beta": summary(self.beta),
            "gamma": summary(self.gamma),
            "edges_in_unit_band": float(inside.mean()),
            "edge_length": {"mean": float(self.lengths.mean()), "p50": float(np.median(self.lengths)),
                            "max": float(self.lengths.max())},
        }


def iter_assess(mesh: Mesh, metric: Metric, label: str = "") -> Generator[float, None, QualityReport]:
    """β_e, γ_f and edge lengths of ``mesh`` measured in ``metric`` (eqs 8–10); yields
    heartbeats (seconds) while the lengths are measured, returns the :class:`QualityReport`."""
    edges, ee = mesh.edges_and_index()
    lengths = yield from iter_edge_lengths(mesh, metric, edges)
    beta = shape_gauge(lengths[ee])
    return QualityReport(beta, edge_gauge(lengths), lengths, edges, ee, label)


def assess(mesh: Mesh, metric: Metric, label: str = "") -> QualityReport:
    """β_e, γ_f and edge lengths of ``mesh`` measured in ``metric`` (eqs 8–10)."""
    return _last(iter_assess(mesh, metric, label))
