"""Whether to tile, and how much: :class:`TilingParams` and the tile count."""

from __future__ import annotations

from dataclasses import dataclass

from ...errors import ParameterError
from ...metric.paper import Metric

#: Predicted elements above which a mesh is tiled automatically: above where tiling starts to
#: pay (docs/parallel.md, "When to tile"), so that the explorer's interactive meshes stay off a
#: cluster that would first have to start.
AUTO_THRESHOLD = 400_000

#: Target predicted elements per tile: enough tiles to balance many workers while the round-2
#: bands around the cuts stay a small share of the mesh (docs/performance.md).
TILE_ELEMENTS = 100_000


@dataclass(frozen=True)
class TilingParams:
    """How (and whether) to tile.

    Attributes
    ----------
    tiles : int or None
        Number of round-1 tiles; None = automatic (one tile below ``threshold`` predicted
        elements, else about ``tile_elements`` per tile, at least two per worker).
    workers : int or None
        Worker processes (None = the cores of this machine); 1 runs serially without dask.
    scheduler : str or None
        Address of an existing Dask scheduler, ``tcp://HOST:PORT``.
    threshold : int
        Predicted elements above which tiles are used automatically.
    tile_elements : int
        Target predicted elements per round-1 tile.
    band_layers : int
        Width of the round-2 bands on each side of a round-1 cut, in element layers.
    """

    tiles: int | None = None
    workers: int | None = None
    scheduler: str | None = None
    threshold: int = AUTO_THRESHOLD
    tile_elements: int = TILE_ELEMENTS
    band_layers: int = 4

    def __post_init__(self) -> None:
        if self.tiles is not None and not (isinstance(self.tiles, int) and 1 <= self.tiles <= 4096):
            raise ParameterError(f"tiles must be an integer in 1..4096, got {self.tiles!r}")
        if self.workers is not None and not (isinstance(self.workers, int) and self.workers >= 1):
            raise ParameterError(f"workers must be a positive integer, got {self.workers!r}")
        if self.scheduler is not None and "://" not in self.scheduler:
            raise ParameterError(f"scheduler must be an address such as tcp://HOST:PORT, got {self.scheduler!r}")
        for name in ("threshold", "tile_elements", "band_layers"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise ParameterError(f"{name} must be a positive integer, got {v!r}")


#: The fewest predicted elements a tile may hold: a smaller one is a few triangles across,
#: cutting it costs more than meshing it, and a tile of no area is refused by MMG2D. A larger
#: ``tiles`` is lowered to fit, with a warning.
MIN_TILE_ELEMENTS = 500


def tile_count(metric: Metric, tp: TilingParams, predicted: float | None = None) -> int:
    """K, the number of round-1 tiles for ``metric`` (1 = no tiling).

    ``predicted`` is the element count the tiles share (the density integral over the sea; by
    default over every wet node of the grid). ``tp.tiles`` is honoured up to predicted /
    :data:`MIN_TILE_ELEMENTS` tiles; above that it is lowered, with a
    :class:`~meshviz.core.errors.MeshvizWarning` saying so.
    """
    if predicted is None:
        predicted = metric.density(metric.grid.depth > 0)
    if tp.tiles is not None:
        most = max(1, int(predicted // MIN_TILE_ELEMENTS))
        if tp.tiles > most:
            import warnings

            from ...errors import MeshvizWarning

            warnings.warn(f"{tp.tiles} tiles asked for, but these parameters predict about "
                          f"{predicted:,.0f} elements: using {most} tile{'s' if most > 1 else ''} "
                          f"(at least {MIN_TILE_ELEMENTS:,} predicted elements each)",
                          MeshvizWarning, stacklevel=2)
            return most
        return tp.tiles
    if predicted < tp.threshold:
        return 1
    return max(2, int(round(predicted / tp.tile_elements)))
