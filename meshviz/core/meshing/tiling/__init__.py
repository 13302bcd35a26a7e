"""Tiled meshing: ParMmg's scheme of frozen, then migrated, interfaces, in 2-D.

Round 1 — frozen cuts.
    1. The sea is split into K tiles of equal predicted work by recursive coordinate bisection
       of the density integral (4/√3)∫dA/(h_par h_perp) on the metric's grid (section 4's
       prediction): each cut is a straight line at the weighted quantile, moved within ±0.5 % of
       the work to where the cut crosses the fewest predicted edges (large, isotropic elements).
    2. Each cut is clipped to the discrete sea boundary and discretised **once** to the metric
       (unit metric length, T-junctions kept as nodes); its ends are snapped to the nearest
       boundary vertex, or split into the boundary edge where snapping would leave the sea. Both
       neighbours receive the same nodes. The faces of boundary + cuts are the tiles' polygons.
    3. Every tile is meshed by the one pass loop (:func:`meshviz.core.meshing.passes.iter_passes`, after
       the seeding pass), its COAST / OPEN / INTERFACE edges required, as independent tasks on an
       executor (:mod:`meshviz.core.executor`): serially in killable children, or on Dask.
    4. The tiles are merged by their shared boundary nodes (exact coordinates: MMG2D keeps the
       vertices of required edges bit for bit).
Round 2 — migration.
    The elements within ``band_layers`` element layers of a round-1 cut form bands whose
    interiors contain the cuts; the bands are split into pieces of equal element count and
    remeshed (pass loop only), so every round-1 cut edge is free once.
Round 3 — crossings.
    Where a round-2 piece boundary crosses a round-1 cut, one round-1 cut vertex stays fixed in
    round 2. A small disc of elements around each such vertex is remeshed, so no vertex of a
    round-1 cut (other than its ends on the coast, which are coast vertices) was never free.

A task carries its tile's boundary (or sub-mesh) and only the bathymetry sub-grid it needs
(``metric.restricted(bbox)``), and returns plain arrays. Results are merged in tile order, so
they depend neither on the order in which tasks finish nor on the number of workers.

Modules: :mod:`.plan` (whether and how much to tile), :mod:`.tiles` (round 1's tiles: the
partition of the density integral, the cuts discretised once), :mod:`.work` (what a worker
runs), :mod:`.run` (the rounds and the merge), :mod:`.seams` (the gauges near the cuts).
The sub-meshes and their merge are :mod:`meshviz.core.meshing.submesh`, the bisection
:mod:`meshviz.core.meshing.partition`. The names below load their modules on first use, so importing
:class:`TilingParams` costs nothing.
"""

from importlib import import_module

_EXPORTS = {
    "TilingParams": "plan", "tile_count": "plan", "AUTO_THRESHOLD": "plan",
    "TILE_ELEMENTS": "plan", "Layout": "tiles", "layout": "tiles", "mesh_tile": "work",
    "remesh_region": "work", "TiledResult": "run", "iter_tiled": "run", "iter_tiled_mesh": "run",
    "round1_tasks": "run", "seam_gauges": "seams",
}
_ELSEWHERE = {"bisect": "meshviz.core.meshing.partition", "merge": "meshviz.core.meshing.submesh"}

__all__ = sorted([*_EXPORTS, *_ELSEWHERE])


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    if name in _ELSEWHERE:
        return getattr(import_module(_ELSEWHERE[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
