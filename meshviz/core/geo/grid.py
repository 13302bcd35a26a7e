"""Depth, its gradient and the projection's Jacobian on a regular projected grid.

The gradient scheme
-------------------
∇D is needed in true metres (eqs 5, 7). It is differenced **on the source lon/lat grid**, where
the data are: second-order central differences in λ and φ (one-sided second-order at the grid's
edges, so a slope crossing the open boundary keeps its value there), converted to true east and
north metres with the ellipsoid's radii of curvature (∂D/∂E = ∂D/∂λ / (N cos φ),
∂D/∂N = ∂D/∂φ / M). D is max(−elevation, 0) (land and missing data count as 0 m).

D and ∇D are then interpolated bilinearly, in lon/lat, onto the nodes of a regular grid of the
target CRS, which serves as a fast sampling cache: any point is sampled bilinearly from it. Nodes
beyond the data (the projected grid covers the bbox's projected extent) take the nearest edge
value. The projection's Jacobian J (projected metres per true metre, :meth:`Projector.jacobian`)
is stored per node too, so that the metric can be built in true east/north metres and carried
into the projection exactly, for any CRS, conformal or not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..errors import BathymetryError, ParameterError
from .polar import closed, is_polar
from .projection import Projector, degrees_to_metres, format_bbox, polar_extent, radii_of_curvature

if TYPE_CHECKING:  # geo sits below inputs: the bathymetry is only a type here
    from ..inputs.bathymetry import Bathymetry

#: Largest projected grid we build (nodes); about 100 MB of float64 fields.
MAX_GRID_NODES = 6_000_000
#: Within this many node spacings of a pole the Jacobian is evaluated at every node (elsewhere
#: at every 8th and interpolated): the interpolation error of a rotation by 1/r over 8 nodes is
#: below 1e-4 beyond it.
POLAR_SAMPLES = 300


def bilinear(axes: tuple[np.ndarray, np.ndarray], values: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of ``values`` (ny, nx[, c]) given on the ascending axes
    ``axes = (y (ny,), x (nx,))`` at points ``pts`` (n, 2) as (y, x) → (n[, c]).

    The points must lie inside the axes' range (callers clip). A NaN at any of a cell's four
    corners makes the result NaN there (as scipy's RegularGridInterpolator does); this numpy
    version keeps scipy.interpolate's slow import out of every run (docs/performance.md).
    """
    y, x = axes
    py, px = pts[:, 0], pts[:, 1]
    j = np.clip(np.searchsorted(y, py, side="right") - 1, 0, len(y) - 2)
    i = np.clip(np.searchsorted(x, px, side="right") - 1, 0, len(x) - 2)
    ty = (py - y[j]) / (y[j + 1] - y[j])
    tx = (px - x[i]) / (x[i + 1] - x[i])
    if values.ndim == 3:
        ty, tx = ty[:, None], tx[:, None]
    v00, v01 = values[j, i], values[j, i + 1]
    v10, v11 = values[j + 1, i], values[j + 1, i + 1]
    return (v00 * (1 - tx) + v01 * tx) * (1 - ty) + (v10 * (1 - tx) + v11 * tx) * ty


def _subsampled(fn, lon: np.ndarray, lat: np.ndarray, step: int = 8) -> np.ndarray:
    """``fn(lon, lat)`` → S + (c,) on every ``step``-th node of the (ny, nx) arrays, interpolated
    bilinearly to all nodes, at 1/step² the cost. For fields that vary on the scale of the
    projection (the Jacobian: for UTM by 1e-4 over 100 km); its error: docs/performance.md."""
    ny, nx = lon.shape
    jj = np.unique(np.r_[np.arange(0, ny, step), ny - 1])
    ii = np.unique(np.r_[np.arange(0, nx, step), nx - 1])
    coarse = fn(lon[np.ix_(jj, ii)], lat[np.ix_(jj, ii)]).reshape(len(jj), len(ii), -1)
    J, I = np.meshgrid(np.arange(ny, dtype=float), np.arange(nx, dtype=float), indexing="ij")
    pts = np.stack([J.ravel(), I.ravel()], axis=-1)
    return bilinear((jj.astype(float), ii.astype(float)), coarse, pts).reshape(ny, nx, -1)


def source_gradient(bathy: Bathymetry) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """D (ny, nx) m and ∇D per true metre, east and north components (ny, nx) each, on the
    source grid (see the module docstring)."""
    elev = bathy.elevation
    depth = np.where(np.isfinite(elev), np.maximum(-elev, 0.0), 0.0)
    lam = np.radians(bathy.lon)
    phi = np.radians(bathy.lat)
    order = 2 if min(depth.shape) >= 3 else 1
    d_dphi, d_dlam = np.gradient(depth, phi, lam, edge_order=order)
    m, n = radii_of_curvature(bathy.lat)
    east = d_dlam / (n * np.cos(phi))[:, None]
    north = d_dphi / m[:, None]
    return depth, east, north


@dataclass(frozen=True, eq=False)
class ProjectedGrid:
    """Depth, its gradient and the projection's Jacobian on a regular grid of the projected CRS.

    Attributes
    ----------
    x : (nx,) float64
        Node abscissae, metres of ``projector.crs``, regular spacing ``dx``.
    y : (ny,) float64
        Node ordinates, metres, regular spacing ``dy``.
    elevation : (ny, nx) float64
        Bilinearly resampled elevation, metres, positive up; NaN where the source had no data.
    depth : (ny, nx) float64
        D = max(−elevation, 0), metres (0 on land and where data is missing).
    grad : (ny, nx, 2) float64
        ∇D per **true** metre (dimensionless slope), components along true **east and north**;
        on a grid that comes near a pole, along a true frame turned to the projected axes
        (:func:`_plane_frame`), in which ``jac`` is given too.
    jac : (ny, nx, 2, 2) float64
        Jacobian J of the projection: projected metres per true metre, columns east and north
        (:meth:`Projector.jacobian`), or the turned frame's.
    projector : Projector
    """

    x: np.ndarray
    y: np.ndarray
    elevation: np.ndarray
    depth: np.ndarray
    grad: np.ndarray
    jac: np.ndarray
    projector: Projector
    #: ``grad`` and ``jac`` are in the turned frame (a grid near a pole, :func:`_plane_frame`).
    turned: bool = False

    @property
    def crs(self):
        return self.projector.crs

    @property
    def dx(self) -> float:
        return float(self.x[1] - self.x[0])

    @property
    def dy(self) -> float:
        return float(self.y[1] - self.y[0])

    @property
    def shape(self) -> tuple[int, int]:
        return self.depth.shape

    @cached_property
    def scale(self) -> np.ndarray:
        """(ny, nx) √|det J|: the projection's mean linear scale (k for a conformal CRS); true
        area = projected area / scale²."""
        j = self.jac
        return np.sqrt(np.abs(j[..., 0, 0] * j[..., 1, 1] - j[..., 0, 1] * j[..., 1, 0]))

    @cached_property
    def lonlat(self) -> tuple[np.ndarray, np.ndarray]:
        """Node longitude and latitude, degrees, (ny, nx) each."""
        X, Y = np.meshgrid(self.x, self.y)
        return self.projector.inverse(X, Y)

    @cached_property
    def _stack(self) -> np.ndarray:
        # One contiguous (ny, nx, 7) array so point sampling gathers all fields in one pass.
        return np.ascontiguousarray(np.concatenate(
            [self.depth[..., None], self.grad, self.jac.reshape(self.shape + (4,))], axis=-1))

    def sample(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bilinear D (n,) m, ∇D (n, 2) per true metre (east, north) and J (n, 2, 2) at points
        ``xy`` (n, 2), projected metres. Points outside the grid take the nearest edge node's."""
        v = self.sample_field(self._stack, xy)
        return v[:, 0], v[:, 1:3], v[:, 3:7].reshape(-1, 2, 2)

    def sample_field(self, field: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Bilinear sample of any (ny, nx, c) node field at points (n, 2) → (n, c).

        Points outside the grid take the value of the nearest edge node.
        """
        xy = np.asarray(xy, float).reshape(-1, 2)
        ny, nx = field.shape[:2]
        fx = np.clip((xy[:, 0] - self.x[0]) / self.dx, 0.0, nx - 1.000001)
        fy = np.clip((xy[:, 1] - self.y[0]) / self.dy, 0.0, ny - 1.000001)
        i = fx.astype(np.int64)
        j = fy.astype(np.int64)
        tx = (fx - i)[:, None]
        ty = (fy - j)[:, None]
        flat = field.reshape(ny * nx, -1)
        k = j * nx + i
        # np.take on a 2-D (nodes, c) array is several times faster than 3-D fancy indexing;
        # in-place arithmetic keeps the temporaries to four (n, c) arrays.
        top, v00 = np.take(flat, k + 1, axis=0), np.take(flat, k, axis=0)
        top -= v00
        top *= tx
        top += v00
        bottom, v10 = np.take(flat, k + nx + 1, axis=0), np.take(flat, k + nx, axis=0)
        bottom -= v10
        bottom *= tx
        bottom += v10
        bottom -= top
        bottom *= ty
        bottom += top
        return bottom

    def spacing(self, xy: np.ndarray) -> float | np.ndarray:
        """The node spacing that samples points ``xy`` (n, 2), m: min(dx, dy) everywhere here
        (a :class:`~meshviz.core.inputs.mosaic.NestedGrid` is finer inside its patches)."""
        return min(self.dx, self.dy)

    def window(self, bbox: tuple[float, float, float, float], margin: int = 3) -> "ProjectedGrid":
        """The nodes covering ``bbox`` (x0, x1, y0, y1 projected metres) plus ``margin`` nodes,
        as a grid of copies (samples inside ``bbox`` equal this grid's); the whole grid when
        ``bbox`` holds fewer than 2 × 2 nodes."""
        x0, x1, y0, y1 = bbox
        i0 = max(int(np.floor((x0 - self.x[0]) / self.dx)) - margin, 0)
        i1 = min(int(np.ceil((x1 - self.x[0]) / self.dx)) + margin + 1, len(self.x))
        j0 = max(int(np.floor((y0 - self.y[0]) / self.dy)) - margin, 0)
        j1 = min(int(np.ceil((y1 - self.y[0]) / self.dy)) + margin + 1, len(self.y))
        if i1 - i0 < 2 or j1 - j0 < 2:
            i0, i1, j0, j1 = 0, len(self.x), 0, len(self.y)
        cut = (slice(j0, j1), slice(i0, i1))
        return ProjectedGrid(x=self.x[i0:i1].copy(), y=self.y[j0:j1].copy(),
                             elevation=self.elevation[cut].copy(), depth=self.depth[cut].copy(),
                             grad=self.grad[cut].copy(), jac=self.jac[cut].copy(),
                             projector=self.projector, turned=self.turned)

    @classmethod
    def from_bathymetry(
        cls, bathy: Bathymetry, projector: Projector, spacing: float | None = None
    ) -> "ProjectedGrid":
        """Resample ``bathy`` onto a regular grid covering its bbox in ``projector.crs``.

        ``spacing`` (m) defaults to the finest source spacing over the bbox (the east–west
        spacing at the latitude farthest from the equator), so no source detail is lost.
        """
        if is_polar(bathy):  # across the seam and up to the pole, not clipped short of them
            bathy = closed(bathy)
        depth_src, east, north = source_gradient(bathy)
        axes = (bathy.lat, bathy.lon)

        def fields(lon: np.ndarray, lat: np.ndarray):
            pts = np.stack([lat.ravel(), lon.ravel()], axis=-1)
            elev = bilinear(axes, bathy.elevation, pts).reshape(lon.shape)
            stack = np.stack([depth_src, east, north], axis=-1)
            d, ge, gn = np.moveaxis(bilinear(axes, stack, pts).reshape(lon.shape + (3,)), -1, 0)
            return elev, d, ge, gn

        return cls.from_fields(fields, bathy.bbox, projector,
                               finest_spacing(bathy) if spacing is None else spacing, bathy.source)

    @classmethod
    def from_fields(cls, fields, bbox, projector: Projector, spacing: float,
                    source: str = "the bathymetry") -> "ProjectedGrid":
        """A regular grid of ``spacing`` m covering lon/lat ``bbox`` (W, E, S, N degrees) in
        ``projector.crs``, its fields given by ``fields(lon, lat)`` → (elevation m, D m, ∂D/∂E,
        ∂D/∂N per true metre), each of the shape of the (ny, nx) node lon/lat it is handed
        (clipped to ``bbox``). :meth:`from_bathymetry` hands the bilinear resampling of one
        grid; :mod:`meshviz.core.inputs.mosaic` hands a blend of several."""
        w, e, s, n = bbox
        check_grid_size(bbox, projector, spacing, source)
        nx, ny, (x0, _, y0, _) = grid_shape(bbox, projector, spacing)
        x = x0 + spacing * np.arange(nx)
        y = y0 + spacing * np.arange(ny)
        X, Y = np.meshgrid(x, y)
        lon, lat = projector.inverse(X, Y)
        # pyproj answers in [-180, 180); bring longitudes next to the grid's (which may run
        # continuously across the antimeridian, e.g. 170..190).
        c = 0.5 * (w + e)
        lon = c + ((lon - c + 180.0) % 360.0 - 180.0)
        jac = _subsampled(lambda lo, la: projector.jacobian(lo, la), lon, lat).reshape(ny, nx, 2, 2)
        # Near a pole the east/north frame turns by 1/r per metre: interpolated from every 8th
        # node it would average rotations into near-zero matrices. Evaluate it at each node there.
        near_pole = np.abs(lat) > 90.0 - POLAR_SAMPLES * spacing / 111_000.0
        if near_pole.any():
            jac[near_pole] = projector.jacobian(lon[near_pole], lat[near_pole])
        # Beyond the data, the nearest edge value (the gradient was differenced one-sided there).
        lon = np.clip(lon, w, e)
        lat = np.clip(lat, s, n)
        elev, d, ge, gn = fields(lon, lat)
        if not np.isfinite(elev).any():
            raise BathymetryError(f"{source}: no finite elevation inside the bbox")
        grad = np.stack([ge, gn], axis=-1)
        turned = bool(near_pole.any())
        if turned:
            grad, jac = _plane_frame(grad, jac)
        return cls(x=x, y=y, elevation=elev, depth=d, grad=grad, jac=jac, projector=projector,
                   turned=turned)


def _plane_frame(grad: np.ndarray, jac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """∇D and J in a true frame turned at each node to the projected axes: ``R ∇D`` and
    ``J Rᵀ``, R the rotation of J's polar decomposition (J = R S; for a conformal CRS the
    meridian convergence). The metric J⁻ᵀ M J⁻¹ is the same in either frame; but around a pole
    true east and north turn through 360°, and fields in them cannot be interpolated between
    nodes, while these vary smoothly (J Rᵀ is symmetric, k I for a conformal CRS)."""
    u, _, vt = np.linalg.svd(jac)
    rot = u @ vt
    flip = np.linalg.det(rot) < 0  # a reflection (x east, y south): keep J's handedness in S
    rot[flip] = (u[flip] * np.array([1.0, -1.0])) @ vt[flip]
    turned = np.einsum("...ij,...j->...i", rot, grad)
    return turned, jac @ np.swapaxes(rot, -1, -2)


def finest_spacing(bathy: Bathymetry) -> float:
    """The finest node spacing of a lon/lat grid over its bbox, metres: the east–west spacing at
    the latitude farthest from the equator, or the north–south one if smaller. A grid reaching a
    pole is taken at its equatorward edge: its meridians converge there, so ever finer
    east–west steps near the pole are no resolution of the data."""
    dlon = float(np.median(np.diff(bathy.lon)))
    dlat = float(np.median(np.diff(bathy.lat)))
    far = max(abs(bathy.lat[0]), abs(bathy.lat[-1]))
    if polar_extent((bathy.lon[0], bathy.lon[-1], bathy.lat[0], bathy.lat[-1]), (dlon, dlat))[1]:
        far = min(abs(bathy.lat[0]), abs(bathy.lat[-1]))
    sx, sy = degrees_to_metres(dlon, dlat, min(far, 85.0))
    return min(sx, sy)


def grid_shape(bbox, projector: Projector, spacing: float) -> tuple[int, int, tuple]:
    """(nx, ny, projected extent (x0, x1, y0, y1)) of the grid of ``spacing`` m covering the
    lon/lat ``bbox`` in ``projector``'s CRS (its outline densified). ParameterError when the
    bbox cannot be projected."""
    w, e, s, n = bbox
    t = np.linspace(0.0, 1.0, 201)
    blon = np.concatenate([w + (e - w) * t, np.full_like(t, e), e - (e - w) * t, np.full_like(t, w)])
    blat = np.concatenate([np.full_like(t, s), s + (n - s) * t, np.full_like(t, n), n - (n - s) * t])
    bx, by = projector.forward(blon, blat)
    if not (np.all(np.isfinite(bx)) and np.all(np.isfinite(by))):
        raise ParameterError(f"the bbox {format_bbox(bbox)} cannot be projected to "
                             f"{projector.crs.name}: give a --crs that covers it")
    nx = int(math.ceil((bx.max() - bx.min()) / spacing)) + 1
    ny = int(math.ceil((by.max() - by.min()) / spacing)) + 1
    return nx, ny, (float(bx.min()), float(bx.max()), float(by.min()), float(by.max()))


def check_grid_size(bbox, projector: Projector, spacing: float, source: str = "") -> None:
    """ParameterError, naming ``--grid-spacing``, when the projected grid of ``spacing`` m over
    ``bbox`` would hold more than :data:`MAX_GRID_NODES` nodes (found from the bbox alone, before
    any data is read)."""
    nx, ny, _ = grid_shape(bbox, projector, spacing)
    if nx * ny <= MAX_GRID_NODES:
        return
    need = spacing * math.sqrt(nx * ny / MAX_GRID_NODES) * 1.01
    raise ParameterError(
        f"{source + ': ' if source else ''}the projected grid of {nx:,} × {ny:,} nodes at "
        f"{spacing / 1e3:.3g} km spacing is too large (at most {MAX_GRID_NODES:,} nodes): give "
        f"--grid-spacing {need / 1e3:.2g} (km) or more (by default the spacing is the "
        "bathymetry's finest; grid_spacing in a parameter file, in metres), or a smaller --bbox")
