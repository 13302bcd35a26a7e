"""Values a bathymetry file holds that no sea floor has: fill values nobody declared.

A grid's missing nodes should be masked (``_FillValue``, ``missing_value``) and read as NaN.
Files made by hand, by old tools or by a GIS export often write a number instead and say
nothing. :func:`implausible_nodes` finds them by what they are and by their context:

- **magnitude**: file values of 1e20 or more (−1e30, netCDF's default 9.96921e36, −3.4e38),
  whatever the units;
- **range**: elevations no place on Earth has, deeper than 11 000 m (−32767, −99999 in metres)
  or higher than 9 000 m;
- **round sentinels** (:data:`ROUND_FILLS`: −9999, −999, 9999, −32768, ...) held by a connected
  patch of nodes whose value lies more than :data:`ROUND_JUMP` m outside the range of the
  valid nodes around the patch: a −9999 hole in a 100 m deep shelf sea, not a real −999 m node
  on the slope between −500 and −1500 m;
- **spikes**: a node more than :data:`SPIKE_JUMP` m, and more than :data:`SPIKE_SLOPE` times
  the grid spacing, above or below all eight of its neighbours — a slope no sea floor has (on
  a 9 km grid the bound is 18 km, so only fine grids are tested in practice).

The bundled ETOPO-5 cut has 43 nodes at exactly −999 m and 10 at 999 m, all inside the range of
their neighbours, and its largest single-node spike is 633 m on a 9 km grid: none is touched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DEEPEST", "HIGHEST", "FILL_MAGNITUDE", "ROUND_FILLS", "ROUND_JUMP", "SPIKE_JUMP",
           "SPIKE_SLOPE", "Finding", "implausible_nodes"]

#: Elevations no place on Earth has, m, positive up: deeper than 11 000 m (the Challenger Deep
#: is 10 935 m deep) or higher than 9 000 m (Everest, 8 849 m).
DEEPEST, HIGHEST = -11_000.0, 9_000.0
#: File values of this magnitude or more (in the file's own units) are fill values nobody
#: declared (-1e30, 9.96921e36, -3.4e38 ...), whatever the units.
FILL_MAGNITUDE = 1e20
#: Round numbers that tools write for "no data" (in the file's own units).
ROUND_FILLS = (-999.0, -9999.0, -99999.0, -999999.0, -32767.0, -32768.0, 999.0, 9999.0,
               99999.0, 32767.0, 65535.0)
#: How far (m) outside the valid values around it a patch of a round value must lie to be a fill.
ROUND_JUMP = 500.0
#: A single node this far (m) beyond all its neighbours, and more than SPIKE_SLOPE times the
#: grid spacing, is a spike.
SPIKE_JUMP = 3000.0
SPIKE_SLOPE = 2.0


@dataclass(frozen=True)
class Finding:
    """Nodes of one kind of implausible value: ``mask`` (ny, nx) and ``what`` for a message."""

    mask: np.ndarray
    what: str


def implausible_nodes(raw: np.ndarray, elevation: np.ndarray, cell_m: float) -> list[Finding]:
    """The implausible nodes of a grid, by kind (see the module docstring).

    Parameters
    ----------
    raw : (ny, nx) float64
        The file's values, in its own units and sign, NaN where masked.
    elevation : (ny, nx) float64
        The same in metres, positive up.
    cell_m : float
        The grid's node spacing, m (the larger of east–west and north–south), for the spike test.

    Returns
    -------
    list of Finding
        Disjoint masks, in the order above; empty when every node is plausible.
    """
    out = []
    with np.errstate(invalid="ignore"):
        fill = np.abs(raw) >= FILL_MAGNITUDE
        deep = ~fill & (elevation < DEEPEST)
        high = ~fill & (elevation > HIGHEST)
    if fill.any():
        distinct = np.unique(raw[fill])
        shown = ", ".join(f"{v:g}" for v in distinct[:3]) + (", ..." if distinct.size > 3 else "")
        out.append(Finding(fill, f"{int(fill.sum()):,} of magnitude ≥ 1e20 ({shown}: fill values "
                                 "the file does not declare)"))
    if deep.any():
        out.append(Finding(deep, f"{int(deep.sum()):,} deeper than {-DEEPEST:,.0f} m (down to "
                                 f"{-elevation[deep].min():,.0f} m)"))
    if high.any():
        out.append(Finding(high, f"{int(high.sum()):,} higher than {HIGHEST:,.0f} m (up to "
                                 f"{elevation[high].max():,.0f} m)"))
    taken = fill | deep | high
    valid = np.isfinite(elevation) & ~taken
    for value in ROUND_FILLS:
        finding = _round_patches(raw, elevation, valid, value)
        if finding is not None:
            out.append(finding)
            valid &= ~finding.mask
    spikes = _spikes(elevation, valid, max(SPIKE_JUMP, SPIKE_SLOPE * cell_m))
    if spikes is not None:
        out.append(spikes)
    return out


def _round_patches(raw, elevation, valid, value: float) -> Finding | None:
    """The patches of nodes holding exactly ``value`` that lie more than ROUND_JUMP outside the
    valid values around them (or have none around them)."""
    from scipy import ndimage

    at = valid & (raw == value)
    if not at.any():
        return None
    labels, count = ndimage.label(at, structure=np.ones((3, 3), bool))
    # each node next to a patch takes the patch's label (one of them where two patches meet)
    near = ndimage.maximum_filter(labels, size=3, mode="constant", cval=0)
    ring = (near > 0) & (labels == 0) & valid
    index = np.arange(1, count + 1)
    low = np.atleast_1d(ndimage.minimum(elevation, np.where(ring, near, 0), index))
    top = np.atleast_1d(ndimage.maximum(elevation, np.where(ring, near, 0), index))
    level = np.atleast_1d(ndimage.mean(elevation, labels, index))
    has_ring = np.atleast_1d(ndimage.sum(ring, np.where(ring, near, 0), index)) > 0
    bad = ~has_ring | (level < low - ROUND_JUMP) | (level > top + ROUND_JUMP)
    if not bad.any():
        return None
    mask = np.isin(labels, index[bad])
    ringed = bad & has_ring
    around = ""
    if ringed.any():
        lo, hi = low[ringed].min(), top[ringed].max()
        around = (f": far outside the value around them, {lo:,.0f} m" if lo == hi else
                  f": far outside the values around them, {lo:,.0f} to {hi:,.0f} m")
    return Finding(mask, f"{int(mask.sum()):,} at {value:g} (a round fill value the file does "
                         f"not declare{around})")


def _spikes(elevation, valid, jump: float) -> Finding | None:
    """Single nodes more than ``jump`` m above or below all their valid neighbours."""
    from scipy import ndimage

    ring = np.ones((3, 3), bool)
    ring[1, 1] = False
    z = np.where(valid, elevation, np.nan)
    top = ndimage.maximum_filter(np.where(valid, z, -np.inf), footprint=ring, mode="constant",
                                 cval=-np.inf)
    low = ndimage.minimum_filter(np.where(valid, z, np.inf), footprint=ring, mode="constant",
                                 cval=np.inf)
    with np.errstate(invalid="ignore"):
        spike = valid & np.isfinite(top) & ((z > top + jump) | (z < low - jump))
    if not spike.any():
        return None
    beyond = np.maximum(z - top, low - z)[spike]
    return Finding(spike, f"{int(spike.sum()):,} far outside all their neighbours (by "
                          f"{beyond.min():,.0f} m or more, over {jump:,.0f} m: a slope no sea "
                          "floor has at this grid spacing)")
