"""Several bathymetries at once: each later source wins where it has data, blended over a band.

The blend
---------
Sources are given in priority order, the first being the base that sets the domain (its grid
and bbox). Each later source i has a raw weight at every point,

    w_i = S((d_i − d0_i) / b_i),   S(t) = 10t³ − 15t⁴ + 6t⁵ on [0, 1] (0 below, 1 above),

where d_i is the true distance (metres, on the ellipsoid) from the point to the seam of source
i — the edge of its finite data inside the domain — measured inward, d0_i is 2 cell diagonals
of source i (inside it, its bilinear interpolation is defined everywhere, so w_i reaches 0
before its data end) and b_i the band width (``--blend``). Sides of a source that reach the
domain's bbox are no seam: beyond the domain there is nothing to blend with. Applied in order,

    E ← w_i E_i + (1 − w_i) E,     i = 1, 2, …   (E starts as the base's elevation E_0),

which gives each source an effective weight W_i = w_i ∏_{j>i} (1 − w_j) (W_0 = ∏ (1 − w_j));
the W_i sum to 1 wherever any source has data. Where E is still missing and source i has data,
source i is taken as it is (there is nothing to blend it with).

S is C² (S' = S'' = 0 at both ends), so D = Σ W_i D_i is continuous with its gradient, and the
gradient with its own derivatives, across the band: ∇D = Σ W_i ∇D_i + Σ D_i ∇W_i. The blend
adds to the gradient at most max|S'| · |D_i − D_below| / b_i = (15/8) |ΔD| / b_i — the
closed-form bound on how steep a seam can look — and nothing outside the band. (The cubic
3t² − 2t³ would leave ∇D with a kink at the band's edges, which a grid samples with an error of
a quarter cell times the kink.) ``--blend 0`` is a hard switch: D jumps at the seam.

Resolution: the base grid and patches
-------------------------------------
The blend is evaluated pointwise — each source's D and ∇D sampled bilinearly from its own grid
(∇D by central differences there, as for a single source, :func:`~meshviz.core.geo.grid.
source_gradient`), the weights and their gradients in closed form — at the nodes of the
projected grid, which then samples it as it samples one source. The whole-domain grid has the
first source's spacing (or ``grid_spacing``), so it does not grow with a fine survey; the
coastline (0 m isobath) is contoured on the *base canvas*, the blended elevation on the first
source's own lon/lat grid. A later source finer than the base (cell more than
:data:`PATCH_RATIO` times smaller) gets a *patch*: a projected grid at its own spacing over its
footprint plus a margin (:class:`NestedGrid`), which :meth:`NestedGrid.sample` uses there, so D
and ∇D keep the survey's detail wherever it wins. Beyond the survey's band base and patch sample
the same field, and the two are blended again over a C² ramp of :data:`RAMP_CELLS` base cells,
so that what remains of their interpolation difference does not show as a step. A patch holds
at most :data:`MAX_PATCH_NODES` nodes; a larger one is sampled more coarsely, with a warning
naming the spacing used.

Limits (docs/bathymetry.md): the coastline follows the base canvas (a fine survey refines D and
∇D, not the coast; give ``--coastline`` for a finer coast); the element prediction and the tile
layout integrate over the base grid; every source is taken as referenced to the same vertical
datum.
"""

from __future__ import annotations

import math
import pathlib
import warnings
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ..errors import BathymetryError, MeshvizWarning, ParameterError
from ..geo.grid import MAX_GRID_NODES, ProjectedGrid, finest_spacing, source_gradient
from ..geo.projection import Projector, box_outline, ecef, format_bbox, radii_of_curvature
from .bathymetry import Bathymetry, load

if TYPE_CHECKING:  # scipy is imported where a blend needs it: one source loads none of it
    from scipy.interpolate import RegularGridInterpolator
    from scipy.spatial import cKDTree

__all__ = ["Source", "Mosaic", "NestedGrid", "load_source", "load_sources", "build_mosaic",
           "smoothstep", "smoothstep_slope", "BLEND_CELLS"]

#: Default band width: this many cells of the coarser of the two grids meeting at a seam.
BLEND_CELLS = 3.0
#: The seam starts this many of the source's own cell diagonals inside its last data (its
#: bilinear samples and central differences there use no missing node).
INSET_DIAGONALS = 2.0
#: A later source gets a patch when its cell is this many times smaller than the base's.
PATCH_RATIO = 1.5
#: Width of the ramp from patch to base at a patch's edge, base cells; the patch reaches
#: beyond the survey's footprint by this plus one cell.
RAMP_CELLS = 3.0
#: Largest projected patch grid, nodes.
MAX_PATCH_NODES = MAX_GRID_NODES // 2

def smoothstep(t: np.ndarray) -> np.ndarray:
    """S(t) = 10t³ − 15t⁴ + 6t⁵ for t clipped to [0, 1]: 0 → 1 with zero first and second
    derivatives at both ends (C²), so a blend keeps D twice and ∇D once differentiable."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * t * (10.0 + t * (6.0 * t - 15.0))


def smoothstep_slope(t: np.ndarray) -> np.ndarray:
    """S'(t) = 30 t² (1 − t)² (0 outside [0, 1]); its largest value is 15/8 at t = ½."""
    t = np.clip(t, 0.0, 1.0)
    return 30.0 * t * t * (1.0 - t) ** 2


# --------------------------------------------------------------------------------------------
# sources


@dataclass(frozen=True, eq=False)
class Source:
    """One bathymetry source in the lon/lat normal form, and what it was.

    Attributes
    ----------
    bathymetry : Bathymetry
        The grid inside the domain (a projected survey resampled onto lon/lat, NaN outside it).
    crs : str
        The file's own CRS: ``"WGS 84 (lon/lat)"`` for geographic grids, else the survey's
        projected CRS name.
    spacing_m : (float, float)
        Node spacing in metres: east–west at the grid's mid latitude and north–south for a
        lon/lat grid; the survey's own dx, dy for a projected one.
    epsg : int or None
        EPSG code of ``crs`` when it has one.
    """

    bathymetry: Bathymetry
    crs: str = "WGS 84 (lon/lat)"
    spacing_m: tuple[float, float] = (math.nan, math.nan)
    epsg: int | None = 4326

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) and v > 0 for v in self.spacing_m):
            object.__setattr__(self, "spacing_m", _lonlat_spacing_m(self.bathymetry))

    @property
    def path(self) -> str:
        return self.bathymetry.source

    @property
    def name(self) -> str:
        return pathlib.Path(self.path).name

    @property
    def spacing_deg(self) -> tuple[float, float]:
        """(dlon, dlat): the mean node spacing of the lon/lat grid, degrees."""
        b = self.bathymetry
        return (float((b.lon[-1] - b.lon[0]) / (b.lon.size - 1)),
                float((b.lat[-1] - b.lat[0]) / (b.lat.size - 1)))

    @property
    def cell_m(self) -> float:
        """The larger of the two spacings, metres: the size of one cell."""
        return float(max(self.spacing_m))

    @property
    def diagonal_m(self) -> float:
        """Diagonal of the lon/lat grid's widest cell (at the latitude nearest the equator), m."""
        b = self.bathymetry
        dlon, dlat = self.spacing_deg
        lat = 0.0 if b.lat[0] <= 0.0 <= b.lat[-1] else float(min(abs(b.lat[0]), abs(b.lat[-1])))
        m, n = radii_of_curvature(np.array([lat]))
        ew = math.radians(dlon) * float(n[0]) * math.cos(math.radians(lat))
        return float(math.hypot(ew, math.radians(dlat) * float(m[0])))


def _lonlat_spacing_m(b: Bathymetry) -> tuple[float, float]:
    dlon = float((b.lon[-1] - b.lon[0]) / (b.lon.size - 1))
    dlat = float((b.lat[-1] - b.lat[0]) / (b.lat.size - 1))
    mid = 0.5 * (b.lat[0] + b.lat[-1])
    m, n = radii_of_curvature(np.array([mid]))
    return (math.radians(dlon) * float(n[0]) * math.cos(math.radians(mid)),
            math.radians(dlat) * float(m[0]))


def load_source(path, bbox=None, *, variable: str | None = None, positive: str | None = None,
                later: bool = False) -> Source:
    """Read one source: a lon/lat grid with :func:`~meshviz.core.inputs.bathymetry.load`, or a grid
    in a projected CRS with :func:`~meshviz.core.inputs.survey.load_projected`.

    ``later`` marks a source after the first: it is read only over ``bbox`` (the domain), and
    the warning that ``bbox`` reaches beyond it is not given (a local survey always covers
    less than the domain).
    """
    from .survey import is_projected, load_projected

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        if is_projected(path):
            b, crs, spacing = load_projected(path, bbox, variable=variable, positive=positive)
            src = Source(b, crs.name, spacing, crs.to_epsg())
        else:
            src = Source(load(path, bbox, variable=variable, positive=positive))
    for w in caught:
        if not (later and "reaches beyond the grid" in str(w.message)):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return src


def _per_source(values, n: int, flag: str) -> list:
    """``--variable`` / ``--positive`` given once apply to every source; else one per source."""
    values = list(values or [])
    if len(values) <= 1:
        return (values or [None]) * n
    if len(values) != n:
        raise ParameterError(f"{flag} is given {len(values)} times for {n} bathymetries: give it "
                             "once (it applies to all) or once per --bathymetry, in their order")
    return values


def load_sources(paths: Sequence, bbox=None, variables=None, positives=None) -> tuple[Source, ...]:
    """Read the sources in priority order: the first sets the domain (``bbox`` cuts it), the
    later ones are read over the first's extent.

    Raises
    ------
    BathymetryError
        A later source does not overlap the first (names both files).
    """
    if not paths:
        raise ParameterError("no bathymetry given")
    variables = _per_source(variables, len(paths), "--variable")
    positives = _per_source(positives, len(paths), "--positive")
    first = load_source(paths[0], bbox, variable=variables[0], positive=positives[0])
    out = [first]
    for path, var, pos in zip(paths[1:], variables[1:], positives[1:]):
        try:
            out.append(load_source(path, first.bathymetry.bbox, variable=var, positive=pos,
                                   later=True))
        except BathymetryError as exc:
            raise BathymetryError(f"{path} has no data inside the domain of {paths[0]} "
                                  f"({format_bbox(first.bathymetry.bbox)}): {exc}") from None
    return tuple(out)


# --------------------------------------------------------------------------------------------
# the blend


@dataclass(frozen=True, eq=False)
class _Layer:
    """One source ready to be sampled: its fields, and where its weight falls to 0."""

    bathymetry: Bathymetry
    clamp: tuple[bool, bool, bool, bool]  # sides (W, E, S, N) that reach the domain's bbox
    tree: cKDTree | None = None  # ECEF points of the seam; None for the base, or no seam
    inset: float = 0.0           # d0, m
    band: float = 0.0            # b, m

    @cached_property
    def interp(self) -> RegularGridInterpolator:
        """(lat, lon) → [elevation, D, ∂D/∂E, ∂D/∂N], NaN outside: the fields of the source as
        the single-source path has them (:func:`source_gradient`: D with missing data as 0 m,
        ∇D by central differences on its own grid, in true metres). Built on first use, so a
        run with one source never loads scipy.interpolate."""
        from scipy.interpolate import RegularGridInterpolator

        b = self.bathymetry
        depth, east, north = source_gradient(b)
        stack = np.stack([b.elevation, depth, east, north], axis=-1)
        return RegularGridInterpolator((b.lat, b.lon), stack, bounds_error=False, fill_value=np.nan)


def _layer(b: Bathymetry, clamp, tree=None, inset=0.0, band=0.0) -> _Layer:
    """Source ``b`` as a layer of the blend (its fields sampled bilinearly, see :class:`_Layer`)."""
    return _Layer(b, tuple(bool(c) for c in clamp), tree, float(inset), float(band))


def _seam_points(b: Bathymetry, clamp, density: int = 4) -> np.ndarray:
    """(p, 2) lon/lat of the edge of ``b``'s finite data inside the domain: midpoints between
    finite nodes and missing 8-neighbours, and the grid's own sides that do not reach the
    domain's bbox (``clamp``: W, E, S, N), ``density`` points per cell."""
    ok = np.isfinite(b.elevation)
    lon, lat = b.lon, b.lat
    ny, nx = ok.shape
    pts = []
    # pairs (j, i) – (j + dj, i + di): east, north, north-east and north-west neighbours
    for dj, di in ((0, 1), (1, 0), (1, 1), (1, -1)):
        lo = max(0, -di)  # first i of the pair's first node
        a = ok[0:ny - dj, lo:nx - max(0, di)]
        c = ok[dj:ny, lo + di:nx - max(0, di) + di]
        jj, ii = np.nonzero(a != c)
        i0 = ii + lo
        pts.append(np.column_stack([0.5 * (lon[i0] + lon[i0 + di]), 0.5 * (lat[jj] + lat[jj + dj])]))
    t = np.linspace(0.0, 1.0, density * max(nx, ny) + 1)
    along_lat = lat[0] + (lat[-1] - lat[0]) * t
    along_lon = lon[0] + (lon[-1] - lon[0]) * t
    sides = ((np.full_like(t, lon[0]), along_lat, ok[:, 0], lat, along_lat),
             (np.full_like(t, lon[-1]), along_lat, ok[:, -1], lat, along_lat),
             (along_lon, np.full_like(t, lat[0]), ok[0, :], lon, along_lon),
             (along_lon, np.full_like(t, lat[-1]), ok[-1, :], lon, along_lon))
    for reaches, (slon, slat, has, axis, along) in zip(clamp, sides):
        if reaches:
            continue
        near = np.clip(np.searchsorted(axis, along), 0, axis.size - 1)
        pts.append(np.column_stack([slon[has[near]], slat[has[near]]]))
    return np.concatenate(pts)


@dataclass(frozen=True, eq=False)
class Blend:
    """The blended field at a set of points (leading shape ``S``).

    Attributes
    ----------
    elevation : S float64
        Σ W_i E_i, metres, positive up; NaN where no source has data.
    depth : S float64
        D = Σ W_i D_i, metres (D_i = max(−E_i, 0), missing data counting as 0 m).
    grad : S + (2,) float64
        ∇D per true metre (east, north): Σ W_i ∇D_i + Σ D_i ∇W_i (the sources' own gradients
        and the weights' closed-form gradients).
    weights : (k,) + S float64
        The effective weight W_i of each source (they sum to 1 where any has data).
    """

    elevation: np.ndarray
    depth: np.ndarray
    grad: np.ndarray
    weights: np.ndarray


def _east_north(lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit east and north vectors (n, 3) in Earth-centred coordinates at points (n,)."""
    lam, phi = np.radians(lon), np.radians(lat)
    east = np.stack([-np.sin(lam), np.cos(lam), np.zeros_like(lam)], axis=-1)
    north = np.stack([-np.sin(phi) * np.cos(lam), -np.sin(phi) * np.sin(lam), np.cos(phi)], axis=-1)
    return east, north


@dataclass(frozen=True, eq=False)
class Mosaic:
    """Sources in priority order, blended (see the module docstring).

    Attributes
    ----------
    sources : tuple of Source
        The first is the base: it sets the domain.
    blend : tuple of float
        Band width b_i per source, metres (0 for the base, which has no seam).
    """

    sources: tuple[Source, ...]
    blend: tuple[float, ...]
    _layers: tuple = field(default=(), repr=False)

    @property
    def bbox(self) -> tuple[float, float, float, float]:
        """The domain: the base's (west, east, south, north), degrees."""
        return self.sources[0].bathymetry.bbox

    def _sample(self, i: int, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """(n, 4) [E, D, ∂D/∂E, ∂D/∂N] of source ``i`` at points (n,); NaN outside it (it is
        clamped onto its sides that reach the domain's bbox, which nodes of the domain may
        overstep by up to one of its cells)."""
        layer, b = self._layers[i], self.sources[i].bathymetry
        w, e, s, n = b.bbox
        cw, ce, cs, cn = layer.clamp
        lon = np.clip(lon, w if cw else -np.inf, e if ce else np.inf)
        lat = np.clip(lat, s if cs else -np.inf, n if cn else np.inf)
        return layer.interp(np.stack([lat, lon], axis=-1))

    def _weight(self, i: int, lon: np.ndarray, lat: np.ndarray, ok: np.ndarray):
        """Raw weight w_i (n,) and its gradient (n, 2) per true metre (east, north) at points
        where source ``i`` has data (``ok``); 0 elsewhere."""
        layer = self._layers[i]
        n = lon.size
        w = np.zeros(n)
        grad = np.zeros((n, 2))
        idx = np.flatnonzero(ok)
        if idx.size == 0:
            return w, grad
        if layer.tree is None:
            w[idx] = 1.0
            return w, grad
        p = ecef(lon[idx], lat[idx])
        reach = layer.inset + layer.band
        d, near = layer.tree.query(p, distance_upper_bound=reach * 1.0001 + 1.0)
        if layer.band <= 0:
            w[idx] = (d >= layer.inset).astype(float)
            return w, grad
        t = (d - layer.inset) / layer.band
        w[idx] = smoothstep(t)
        band = np.flatnonzero((t > 0) & (t < 1))
        if band.size:
            # ∇d: the unit vector from the nearest seam point, in local east / north
            u = p[band] - layer.tree.data[near[band]]
            u /= np.linalg.norm(u, axis=1)[:, None]
            east, north = _east_north(lon[idx[band]], lat[idx[band]])
            slope = smoothstep_slope(t[band]) / layer.band
            grad[idx[band], 0] = slope * np.einsum("ij,ij->i", u, east)
            grad[idx[band], 1] = slope * np.einsum("ij,ij->i", u, north)
        return w, grad

    def blended(self, lon: np.ndarray, lat: np.ndarray, base: np.ndarray | None = None) -> Blend:
        """The blend at points ``lon`` / ``lat`` (degrees, any shape S).

        ``base`` (S), optional: the base's elevation at the points when they are its own nodes
        (interpolating there would spread a missing node over its neighbours).
        """
        lon, lat = np.asarray(lon, float), np.asarray(lat, float)
        shape = lon.shape
        lon, lat = lon.ravel(), lat.ravel()
        v = self._sample(0, lon, lat)
        elev = v[:, 0].copy() if base is None else np.asarray(base, float).ravel().copy()
        depth, grad = v[:, 1].copy(), v[:, 2:4].copy()
        have = np.isfinite(elev)
        weights = np.zeros((len(self.sources), lon.size))
        weights[0] = have
        for i in range(1, len(self.sources)):
            vi = self._sample(i, lon, lat)
            ok = np.isfinite(vi[:, 0])
            w, gw = self._weight(i, lon, lat, ok)
            alone = ok & ~have  # nothing below to blend with: the source as it is
            w[alone] = 1.0
            gw[alone] = 0.0
            sel = np.flatnonzero(w > 0)
            if sel.size:
                ws = w[sel, None]
                e0, d0, g0 = (np.nan_to_num(a[sel]) for a in (elev, depth, grad))
                ei, di, gi = vi[sel, 0], vi[sel, 1], vi[sel, 2:4]
                # D = w D_i + (1 − w) D_below, so ∇D = w ∇D_i + (1 − w) ∇D_below + (D_i − D_below) ∇w
                grad[sel] = ws * gi + (1.0 - ws) * g0 + (di - d0)[:, None] * gw[sel]
                depth[sel] = ws[:, 0] * di + (1.0 - ws[:, 0]) * d0
                elev[sel] = ws[:, 0] * ei + (1.0 - ws[:, 0]) * e0
                weights[:i, sel] *= 1.0 - ws[:, 0]
                weights[i, sel] = ws[:, 0]
            have |= ok
        return Blend(elev.reshape(shape), depth.reshape(shape), grad.reshape(shape + (2,)),
                     weights.reshape((len(self.sources),) + shape))

    def elevation(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """Blended elevation at points, metres, positive up (NaN where no source has data)."""
        return self.blended(lon, lat).elevation

    def weights(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """(k,) + S effective weights W_i of the sources at points (they sum to 1 with data)."""
        return self.blended(lon, lat).weights

    def _fields(self, lon: np.ndarray, lat: np.ndarray):
        """:meth:`ProjectedGrid.from_fields`'s ``fields``: elevation, D, ∂D/∂E, ∂D/∂N."""
        b = self.blended(lon, lat)
        return b.elevation, b.depth, b.grad[..., 0], b.grad[..., 1]

    @cached_property
    def base(self) -> Bathymetry:
        """The base canvas: the blended elevation on the first source's own grid (the whole
        domain), from which the coastline is contoured."""
        b = self.sources[0].bathymetry
        if len(self.sources) == 1:
            return b
        LON, LAT = np.meshgrid(b.lon, b.lat)
        names = " + ".join(s.path for s in self.sources)
        return Bathymetry(b.lon, b.lat, self.blended(LON, LAT, b.elevation).elevation, names,
                          b.variable)

    # ---------------------------------------------------------------------------------------
    # patches: finer grids where a finer source wins

    def patch_sources(self) -> list[int]:
        """Indices of the later sources fine enough to get a patch."""
        cell0 = self.sources[0].cell_m
        return [i for i, s in enumerate(self.sources) if i > 0 and s.cell_m * PATCH_RATIO < cell0]

    def _patch(self, i: int, projector: Projector) -> "Patch":
        """Source ``i``'s patch: a projected grid at its spacing over its footprint, the ramp
        and one base cell beyond."""
        src = self.sources[i]
        b = src.bathymetry
        base = self.sources[0]
        ok = np.isfinite(b.elevation)
        rows, cols = np.flatnonzero(ok.any(axis=1)), np.flatnonzero(ok.any(axis=0))
        foot = (b.lon[cols[0]], b.lon[cols[-1]], b.lat[rows[0]], b.lat[rows[-1]])
        ox, oy = projector.forward(*box_outline(foot, 64))
        k = float(np.median(projector.scale_factor(*box_outline(foot, 64))))
        ramp = RAMP_CELLS * base.cell_m * k
        pad = ramp + base.cell_m * k
        detail = (float(ox.min()), float(ox.max()), float(oy.min()), float(oy.max()))
        rect = (detail[0] - pad, detail[1] + pad, detail[2] - pad, detail[3] + pad)
        # the lon/lat box holding the rectangle's preimage, cut to the domain
        clon, clat = projector.inverse(*box_outline(rect, 64))
        w, e, s, n = self.bbox
        box = (max(float(clon.min()), w), min(float(clon.max()), e),
               max(float(clat.min()), s), min(float(clat.max()), n))
        # as for a single source: the finest spacing of its grid, so no detail is lost
        spacing = finest_spacing(b)
        nodes = ((rect[1] - rect[0]) / spacing + 2) * ((rect[3] - rect[2]) / spacing + 2)
        if nodes > MAX_PATCH_NODES:
            coarser = spacing * math.sqrt(nodes / MAX_PATCH_NODES)
            warnings.warn(f"{src.path}: its patch would need {nodes:,.0f} nodes (more than "
                          f"{MAX_PATCH_NODES:,}); sampled every {coarser:.0f} m instead of its "
                          f"own {spacing:.0f} m", MeshvizWarning, stacklevel=3)
            spacing = coarser
        grid = ProjectedGrid.from_fields(self._fields, box, projector, spacing * k,
                                         f"{src.path} (patch)")
        return Patch(i, grid, rect, ramp, detail)

    def projected_grid(self, projector: Projector, spacing: float | None = None) -> ProjectedGrid:
        """The grid over the domain (``spacing`` m, default the base's finest, as for a single
        source) with a patch for every finer source: a :class:`NestedGrid` when there are
        patches. Its node fields are the blend itself (:meth:`blended`)."""
        if len(self.sources) == 1:
            return ProjectedGrid.from_bathymetry(self.base, projector, spacing)
        grid = ProjectedGrid.from_fields(self._fields, self.bbox, projector,
                                         finest_spacing(self.base) if spacing is None else spacing,
                                         self.base.source)
        patches = tuple(self._patch(i, projector) for i in self.patch_sources())
        if not patches:
            return grid
        return NestedGrid(**{f: getattr(grid, f) for f in _GRID_FIELDS}, patches=patches)

    # ---------------------------------------------------------------------------------------
    # what each source supplied

    def supplied(self, grid: ProjectedGrid, sea) -> list[dict]:
        """Per source (:func:`describe_source`), the sea area it supplied, ∫ W_i dA over
        ``sea`` (a Domain) in km², and the lon/lat box of the sea where it has most weight.

        The integral runs over the nodes of ``grid`` (true cell areas), each patch's nodes
        replacing the base's inside the patch, so a fine survey is measured on its own spacing;
        the base is given the rest of ``sea.area``.
        """
        k = len(self.sources)
        area = np.zeros(k)
        boxes = [[np.inf, -np.inf, np.inf, -np.inf] for _ in range(k)]
        layers = [(grid, None)] + [(p.grid, p) for p in getattr(grid, "patches", ())]
        later = [p for _, p in layers[1:]]
        for g, patch in layers:
            X, Y = np.meshgrid(g.x, g.y)
            keep = np.ones(X.shape, bool) if patch is None else patch.ramp_weight(X, Y) >= 0.5
            for q in later[later.index(patch) + 1:] if patch is not None else later:
                keep &= q.ramp_weight(X, Y) < 0.5
            idx = np.flatnonzero(keep)
            if idx.size == 0:
                continue
            frac = _sea_fraction(sea, X.ravel()[idx], Y.ravel()[idx], g.dx)
            idx, frac = idx[frac > 0], frac[frac > 0]
            lon, lat = (a.ravel()[idx] for a in g.lonlat)
            W = self.weights(lon, lat)
            cell = frac * g.dx * g.dy / g.scale.ravel()[idx] ** 2
            area += W @ cell
            best = np.argmax(W, axis=0)
            for i in range(k):
                sel = best == i
                if sel.any():
                    b = boxes[i]
                    b[0], b[1] = min(b[0], lon[sel].min()), max(b[1], lon[sel].max())
                    b[2], b[3] = min(b[2], lat[sel].min()), max(b[3], lat[sel].max())
        # the later sources measured on their own grids, the base the rest: the areas sum to the sea's
        area[0] = max(sea.area - area[1:].sum(), 0.0)
        share = area / sea.area
        w, e, s, n = self.bbox
        return [describe_source(src, i, self.blend[i], area[i] / 1e6, share[i],
                                [max(b[0], w), min(b[1], e), max(b[2], s), min(b[3], n)]
                                if math.isfinite(b[0]) else None)
                for i, (src, b) in enumerate(zip(self.sources, boxes))]


def _sea_fraction(sea, x: np.ndarray, y: np.ndarray, h: float, sub: int = 8) -> np.ndarray:
    """(n,) share of each grid cell (side ``h``, centred on the node x, y) inside ``sea``: 1 or
    0 away from its boundary, and ``sub`` × ``sub`` samples of the cell where the boundary may
    cross it (a node's own 0/1 there would misplace the area by up to h/2 along the coast)."""
    import shapely

    xy = np.column_stack([x, y])
    frac = sea.contains(xy).astype(float)
    boundary = sea.polygon.boundary
    shapely.prepare(boundary)
    near = np.flatnonzero(shapely.dwithin(boundary, shapely.points(xy), 0.75 * h))
    if near.size:
        o = ((np.arange(sub) + 0.5) / sub - 0.5) * h
        ox, oy = (a.ravel() for a in np.meshgrid(o, o))
        pts = (xy[near][:, None, :] + np.stack([ox, oy], axis=-1)[None]).reshape(-1, 2)
        frac[near] = sea.contains(pts).reshape(near.size, -1).mean(axis=1)
    return frac


def describe_source(src: Source, index: int, blend: float, area_km2: float, share: float,
                    region) -> dict:
    """One entry of report.json's ``input.sources`` (plain values)."""
    dlon, dlat = src.spacing_deg
    return {
        "index": index + 1,
        "path": src.path,
        "variable": src.bathymetry.variable,
        "crs": src.crs,
        "epsg": src.epsg,
        "shape": list(src.bathymetry.shape),
        "bbox": list(src.bathymetry.bbox),
        "spacing_deg": [dlon, dlat],
        "spacing_m": [float(v) for v in src.spacing_m],
        "blend_km": float(blend) / 1e3,
        "sea_area_km2": float(area_km2),
        "sea_share": float(share),
        "region": None if region is None else [float(v) for v in region],
    }


_GRID_FIELDS = ("x", "y", "elevation", "depth", "grad", "jac", "projector", "turned")


@dataclass(frozen=True, eq=False)
class Patch:
    """A finer projected grid over one source's footprint.

    Attributes
    ----------
    source : int
        Index of the source it was made for.
    grid : ProjectedGrid
        D, ∇D, J of the blend at the source's spacing.
    rect : (x0, x1, y0, y1)
        Projected metres: where the patch is used; it fades to the base over ``ramp`` inside.
    ramp : float
        Projected metres.
    detail : (x0, x1, y0, y1), optional
        The source's footprint (projected extent of its data): where the field varies on the
        patch's spacing (outside it, inside ``rect``, the patch holds the lower sources only).
    """

    source: int
    grid: ProjectedGrid
    rect: tuple[float, float, float, float]
    ramp: float
    detail: tuple[float, float, float, float] | None = None

    def ramp_weight(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """λ (S): 1 inside the rectangle less the ramp, 0 outside it, C² between."""
        x0, x1, y0, y1 = self.rect
        r = self.ramp
        return (smoothstep((x - x0) / r) * smoothstep((x1 - x) / r)
                * smoothstep((y - y0) / r) * smoothstep((y1 - y) / r))

    def inside(self, xy: np.ndarray, rect=None) -> np.ndarray:
        """Indices of the points (n, 2) strictly inside ``rect`` (default: the rectangle, where
        λ > 0)."""
        x0, x1, y0, y1 = self.rect if rect is None else rect
        x, y = xy[:, 0], xy[:, 1]
        return np.flatnonzero((x > x0) & (x < x1) & (y > y0) & (y < y1))

    def cropped(self, bbox) -> "Patch | None":
        """The patch over projected ``bbox`` (x0, x1, y0, y1) plus 3 nodes, None if apart."""
        x0, x1, y0, y1 = bbox
        if x1 < self.rect[0] or x0 > self.rect[1] or y1 < self.rect[2] or y0 > self.rect[3]:
            return None
        return replace(self, grid=self.grid.window(bbox))


@dataclass(frozen=True, eq=False)
class NestedGrid(ProjectedGrid):
    """A :class:`ProjectedGrid` over the whole domain with finer patches where finer sources
    win. The node arrays (``depth``, ``grad``, ...) are the base grid's; :meth:`sample` takes
    D, ∇D and J from the patches inside them, blended into the base over each patch's ramp.

    Attributes
    ----------
    patches : tuple of Patch
        In source order (a later source's patch is applied last).
    """

    patches: tuple = ()

    def sample(self, xy: np.ndarray):
        xy = np.asarray(xy, float).reshape(-1, 2)
        v = self.sample_field(self._stack, xy)
        for p in self.patches:
            inside = p.inside(xy)
            if inside.size:
                q = xy[inside]
                lw = p.ramp_weight(q[:, 0], q[:, 1])[:, None]
                fine = p.grid.sample_field(p.grid._stack, q)
                v[inside] = lw * fine + (1.0 - lw) * v[inside]
        return v[:, 0], v[:, 1:3], v[:, 3:7].reshape(-1, 2, 2)

    def spacing(self, xy: np.ndarray) -> np.ndarray:
        """(n,) node spacing at points, m: a patch's over its source's footprint, where the
        field varies on that spacing, else the base's (the ramp around it is the base's field)."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        out = np.full(len(xy), min(self.dx, self.dy))
        for p in self.patches:
            h = min(p.grid.dx, p.grid.dy)
            x0, x1, y0, y1 = p.detail or p.rect
            inside = p.inside(xy, (x0 - h, x1 + h, y0 - h, y1 + h))
            out[inside] = np.minimum(out[inside], h)
        return out

    def window(self, bbox, margin: int = 3) -> ProjectedGrid:
        sub = super().window(bbox, margin)
        patches = tuple(q for q in (p.cropped(bbox) for p in self.patches) if q is not None)
        if not patches:
            return sub
        return NestedGrid(**{f: getattr(sub, f) for f in _GRID_FIELDS}, patches=patches)


# --------------------------------------------------------------------------------------------
# building


def default_blend(sources: Sequence[Source], i: int) -> float:
    """b_i: :data:`BLEND_CELLS` cells of the coarser of source i and the sources below it, m."""
    return BLEND_CELLS * max(s.cell_m for s in sources[:i + 1])


def build_mosaic(sources: Sequence[Source | Bathymetry], blend: float | None = None) -> Mosaic:
    """Blend ``sources`` (priority order; the first sets the domain).

    Parameters
    ----------
    sources : sequence of Source or Bathymetry
        Lon/lat grids in the normal form (:func:`load_sources` reads them).
    blend : float, optional
        Band width b for every seam, metres, ≥ 0 (0: a hard switch). Default: per seam,
        :data:`BLEND_CELLS` cells of the coarser grid (:func:`default_blend`).

    Raises
    ------
    ParameterError
        No source, or a negative or non-finite ``blend``.
    BathymetryError
        A later source holds no data inside the domain.
    """
    srcs = tuple(s if isinstance(s, Source) else Source(s) for s in sources)
    if not srcs:
        raise ParameterError("no bathymetry given")
    if blend is not None and not (math.isfinite(blend) and blend >= 0):
        raise ParameterError(f"--blend must be a distance ≥ 0 km, got {blend / 1e3:g}")
    w, e, s, n = srcs[0].bathymetry.bbox
    bands, layers = [0.0], [_layer(srcs[0].bathymetry, (True, True, True, True))]
    for i, src in enumerate(srcs[1:], start=1):
        b = src.bathymetry
        if not np.isfinite(b.elevation).any():
            raise BathymetryError(f"{src.path}: no data inside the domain {format_bbox((w, e, s, n))}")
        band = default_blend(srcs, i) if blend is None else float(blend)
        dlon, dlat = src.spacing_deg
        tol = 1.01
        clamp = (b.lon[0] - w <= dlon * tol, e - b.lon[-1] <= dlon * tol,
                 b.lat[0] - s <= dlat * tol, n - b.lat[-1] <= dlat * tol)
        pts = _seam_points(b, clamp)
        from scipy.spatial import cKDTree

        tree = cKDTree(ecef(pts[:, 0], pts[:, 1])) if len(pts) else None
        inset = INSET_DIAGONALS * src.diagonal_m
        layers.append(_layer(b, clamp, tree, inset, band))
        bands.append(band)
        _warn_if_never_wins(src, b, clamp, inset + band)
    return Mosaic(srcs, tuple(bands), tuple(layers))


def _warn_if_never_wins(src: Source, b: Bathymetry, clamp, reach: float) -> None:
    """A source narrower than twice its inset and band has no point of full weight."""
    ew, ns = (b.lon[-1] - b.lon[0]) * src.spacing_m[0] / src.spacing_deg[0], \
        (b.lat[-1] - b.lat[0]) * src.spacing_m[1] / src.spacing_deg[1]
    need_ew = reach * (2 - clamp[0] - clamp[1])
    need_ns = reach * (2 - clamp[2] - clamp[3])
    if ew <= need_ew or ns <= need_ns:
        warnings.warn(f"{src.path}: {ew / 1e3:.1f} × {ns / 1e3:.1f} km, too small to win "
                      f"anywhere outright over a blend band of {reach / 1e3:.1f} km on each "
                      "side; give a narrower --blend KM", MeshvizWarning, stacklevel=3)


def as_mosaic(sources) -> Mosaic:
    """``sources`` as a Mosaic: a Mosaic itself, or a sequence of Source / Bathymetry."""
    if isinstance(sources, Mosaic):
        return sources
    if isinstance(sources, (Bathymetry, Source)):
        sources = [sources]
    return build_mosaic(list(sources))


def vertex_sources(mosaic: Mosaic, lonlat: np.ndarray) -> tuple[np.ndarray, list[dict]]:
    """Which source each vertex's depth came from, and per source its vertices' extent.

    Parameters
    ----------
    mosaic : Mosaic
    lonlat : (n, 2) float64
        Vertex longitude / latitude, degrees.

    Returns
    -------
    ((n,) int8, list of dict)
        The 1-based index of the source with the most weight at each vertex; and per source
        ``index``, ``name``, ``crs``, ``spacing_m``, ``vertices`` (how many it supplies) and
        ``region`` (W, E, S, N degrees of those vertices, None if it supplies none).
    """
    W = mosaic.weights(lonlat[:, 0], lonlat[:, 1])
    best = np.argmax(W, axis=0)
    table = []
    for i, src in enumerate(mosaic.sources):
        sel = best == i
        region = None
        if sel.any():
            region = [float(lonlat[sel, 0].min()), float(lonlat[sel, 0].max()),
                      float(lonlat[sel, 1].min()), float(lonlat[sel, 1].max())]
        table.append({"index": i + 1, "name": src.name, "crs": src.crs,
                      "spacing_m": [float(v) for v in src.spacing_m],
                      "blend_km": mosaic.blend[i] / 1e3, "vertices": int(sel.sum()),
                      "region": region})
    return (best + 1).astype(np.int8), table


def sources_table(result) -> list[dict]:
    """report.json's ``input.sources`` for a finished run: every source, its resolution and the
    sea area it supplied (:meth:`Mosaic.supplied` over the meshed sea; the one source of a
    single-source run supplied all of it)."""
    prepared, domain = result.prepared, result.domain
    mosaic = prepared.mosaic
    if mosaic is None or len(mosaic.sources) == 1:
        src = mosaic.sources[0] if mosaic is not None else Source(prepared.bathymetry)
        return [describe_source(src, 0, 0.0, domain.area / 1e6, 1.0, list(src.bathymetry.bbox))]
    return mosaic.supplied(prepared.grid, domain)
