"""Projection to metres: CRS choice (UTM zone of the domain centre), transformers, Jacobians.

Lengths measured in a projected CRS are not true lengths. A conformal projection such as UTM
stretches every direction at a point by its point scale factor k (0.9996 on the central
meridian of UTM; 17° from it, at 20°W in zone 30, 1.0233 at 43°N, 1.0155 at 53°N and 1.0085 at
63°N, the corners and middle of the bundled grid's west edge) and turns north by the
meridian convergence; a non-conformal one (equidistant cylindrical, LAEA) stretches east–west and
north–south differently. meshviz works in projected coordinates but wants element sizes that are
true on the ellipsoid, so every metric is built in true local east/north metres and carried into
the projection by the full Jacobian J of :meth:`Projector.jacobian` (M_proj = J⁻ᵀ M_true J⁻¹; see
:mod:`meshviz.core.metric.paper`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pyproj

from ..errors import ParameterError

WGS84 = pyproj.CRS.from_epsg(4326)
_A, _F = 6_378_137.0, 1.0 / 298.257223563  # WGS 84 semi-major axis (m) and flattening
_E2 = _F * (2.0 - _F)


def radii_of_curvature(lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Meridional (M) and prime-vertical (N) radii of curvature of WGS 84 at ``lat`` degrees, m.

    A step dφ, dλ (radians) is M dφ metres north and N cos φ dλ metres east.
    """
    s2 = np.sin(np.radians(lat)) ** 2
    w = np.sqrt(1.0 - _E2 * s2)
    return _A * (1.0 - _E2) / w**3, _A / w


def ecef(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """Earth-centred Cartesian coordinates S + (3,), m, of points (degrees, shape S) on the
    WGS 84 ellipsoid. Chords between them are true distances to within (d / R)² / 24 (3e-7 at
    20 km)."""
    lam, phi = np.radians(lon), np.radians(lat)
    n = _A / np.sqrt(1.0 - _E2 * np.sin(phi) ** 2)
    return np.stack([n * np.cos(phi) * np.cos(lam), n * np.cos(phi) * np.sin(lam),
                     n * (1.0 - _E2) * np.sin(phi)], axis=-1)


def utm_crs(lon: float, lat: float) -> pyproj.CRS:
    """The WGS 84 / UTM CRS of the zone containing (lon, lat) degrees (EPSG 326zz / 327zz)."""
    lon = (lon + 180.0) % 360.0 - 180.0
    zone = min(int((lon + 180.0) // 6.0) + 1, 60)
    return pyproj.CRS.from_epsg((32600 if lat >= 0 else 32700) + zone)


#: UTM's own latitudes: beyond them the Universal Polar Stereographic takes over (as in the
#: military grid reference system), EPSG:32661 (north) and EPSG:32761 (south).
UTM_NORTH, UTM_SOUTH = 84.0, -80.0
#: Latitude (degrees) poleward of which :meth:`Projector.jacobian` steps along geodesics.
POLAR_JACOBIAN = 89.9
UPS_EPSG = {"north": 32661, "south": 32761}


def polar_extent(bbox, cell=(0.0, 0.0)) -> tuple[bool, str | None]:
    """(whether the box spans all longitudes, the pole it reaches: "north", "south" or None)
    for ``bbox`` (W, E, S, N degrees) of a grid whose nodes are ``cell`` = (dlon, dlat) apart:
    a grid of 0..359.917 at 5′ spans all longitudes, one ending at 89.958°N reaches the pole."""
    w, e, s, n = (float(v) for v in bbox)
    dlon, dlat = (abs(float(v)) for v in cell)
    full = e - w + dlon >= 360.0 - 1e-6
    pole = "north" if n + dlat >= 90.0 - 1e-9 else "south" if s - dlat <= -90.0 + 1e-9 else None
    if n + dlat >= 90.0 - 1e-9 and s - dlat <= -90.0 + 1e-9:
        pole = "both"
    return full, pole


def default_crs(bbox, cell=(0.0, 0.0)) -> pyproj.CRS:
    """The CRS meshviz meshes ``bbox`` (W, E, S, N degrees; grid nodes ``cell`` apart) in when
    none is given.

    UTM of the bbox centre, where UTM is defined: the box within 80°S–84°N and no wider than
    180° of longitude (the transverse Mercator fails 90° from its meridian). Otherwise the
    Universal Polar Stereographic of the pole on the box's side (EPSG:32661 / 32761): a polar
    cap, a box across a pole or beyond UTM's latitudes is one planar domain there, with no
    boundary along 180°. Refused (ParameterError, saying why and what to give): a box reaching
    both poles, a band around the Earth that reaches neither (it has no map without a cut), a
    polar box that crosses the equator.
    """
    w, e, s, n = (float(v) for v in bbox)
    full, pole = polar_extent(bbox, cell)
    where = format_bbox(bbox)
    if pole == "both":
        raise ParameterError(f"the bbox {where} reaches both poles: the whole globe has no "
                             "planar map; give a --bbox of one region (e.g. S 60 N 90 for the "
                             "Arctic)")
    if full and pole is None:
        raise ParameterError(f"the bbox {where} spans all 360° of longitude but reaches no pole: "
                             "a band around the Earth has no planar map without a cut; give a "
                             f"--bbox that reaches the pole (N 90 or S -90) or is narrower than "
                             f"360° (e.g. W {w:g} E {w + 359:g})")
    if pole is None and s >= UTM_SOUTH and n <= UTM_NORTH and e - w <= 180.0:
        return utm_crs(0.5 * (w + e), 0.5 * (s + n))
    side = pole or ("north" if s >= 0.0 else "south" if n <= 0.0 else None)
    if side is None or (side == "north" and s < 0.0) or (side == "south" and n > 0.0):
        raise ParameterError(f"the bbox {where} needs a polar projection (beyond UTM's "
                             f"{UTM_SOUTH:g}..{UTM_NORTH:g}° or wider than 180°) but crosses the "
                             "equator: give a --crs that suits it, or a smaller --bbox")
    return pyproj.CRS.from_epsg(UPS_EPSG[side])


def resolve_crs(spec: str | None, bbox: tuple[float, float, float, float],
                cell=(0.0, 0.0)) -> pyproj.CRS:
    """The CRS named by ``spec`` (any pyproj input), or :func:`default_crs` of the bbox when
    None."""
    if spec is None:
        return default_crs(bbox, cell)
    try:
        crs = pyproj.CRS.from_user_input(spec)
    except pyproj.exceptions.CRSError as exc:
        raise ParameterError(f"unknown CRS {spec!r}: {exc}") from None
    if not crs.is_projected:
        raise ParameterError(f"CRS {spec!r} is not projected (lengths must be in metres)")
    unit = crs.axis_info[0].unit_name if crs.axis_info else "metre"
    if unit not in ("metre", "meter", "m"):
        raise ParameterError(f"CRS {spec!r} has axis unit {unit!r}; meshviz needs metres")
    return crs


@dataclass(frozen=True, eq=False)
class Projector:
    """Forward / inverse transforms between WGS 84 lon/lat (degrees) and ``crs`` (metres).

    Attributes
    ----------
    crs : pyproj.CRS
    lon0 : float or None
        Longitude, degrees, that :meth:`inverse` centres its answers on: they lie in
        [lon0 − 180, lon0 + 180), so a domain across the antimeridian (a bbox of 175..185)
        gets continuous longitudes (175..185) rather than pyproj's −180..180 with a jump of
        360° inside it. None: pyproj's −180..180.
    """

    crs: pyproj.CRS
    lon0: float | None = None

    @classmethod
    def for_bbox(cls, spec: str | None, bbox: tuple[float, float, float, float]) -> "Projector":
        """The projector of a domain: :func:`resolve_crs` of ``spec`` (UTM of the bbox
        centre when None), answering longitudes centred on the bbox (see ``lon0``).

        ``bbox`` is (west, east, south, north) degrees with ``east`` continuous past 180
        (175..185 for a box across the antimeridian), as :class:`~meshviz.core.inputs.bathymetry.
        Bathymetry` gives it.
        """
        return cls(resolve_crs(spec, bbox), 0.5 * (float(bbox[0]) + float(bbox[1])))

    @classmethod
    def for_grid(cls, spec: str | None, grid) -> "Projector":
        """:meth:`for_bbox` of a lon/lat grid (anything with increasing ``lon``, ``lat``
        arrays): its bbox and node spacing say whether it spans all longitudes or reaches a
        pole (:func:`polar_extent`), which decides the default CRS (:func:`default_crs`)."""
        lon, lat = np.asarray(grid.lon, float), np.asarray(grid.lat, float)
        cell = (float(np.median(np.diff(lon))), float(np.median(np.diff(lat))))
        bbox = (float(lon[0]), float(lon[-1]), float(lat[0]), float(lat[-1]))
        return cls(resolve_crs(spec, bbox, cell), 0.5 * (bbox[0] + bbox[1]))

    @cached_property
    def _fwd(self) -> pyproj.Transformer:
        return pyproj.Transformer.from_crs(WGS84, self.crs, always_xy=True)

    @cached_property
    def _inv(self) -> pyproj.Transformer:
        return pyproj.Transformer.from_crs(self.crs, WGS84, always_xy=True)

    @cached_property
    def _proj(self) -> pyproj.Proj:
        return pyproj.Proj(self.crs)

    def forward(self, lon: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """lon, lat (degrees, any shape) -> x, y (metres), same shape."""
        return self._fwd.transform(np.asarray(lon, float), np.asarray(lat, float))

    def inverse(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """x, y (metres) -> lon, lat (degrees); lon within [lon0 − 180, lon0 + 180) when
        ``lon0`` is set."""
        lon, lat = self._inv.transform(np.asarray(x, float), np.asarray(y, float))
        if self.lon0 is not None:
            # Only the longitudes on the far side move, by exactly 360°: the others keep
            # pyproj's bits (the default run's files stay byte for byte the same).
            lon = np.asarray(lon, float)
            lon = np.where(lon < self.lon0 - 180.0, lon + 360.0,
                           np.where(lon >= self.lon0 + 180.0, lon - 360.0, lon))
        return lon, lat

    def jacobian(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """J at lon/lat (degrees, any shape S) → S + (2, 2): projected metres per true metre.

        Columns are the projected images of a true metre east and a true metre north:
        J = [[∂x/∂E, ∂x/∂N], [∂y/∂E, ∂y/∂N]]. For a conformal CRS, J = k R(convergence); det J is
        the areal scale. Computed by central differences of the transformer over ±1e-4° (error
        ~1e-9 relative), so it holds for any CRS pyproj knows.
        """
        lon = np.asarray(lon, float)
        lat = np.asarray(lat, float)
        d = 1e-4
        polar = np.abs(lat) > POLAR_JACOBIAN
        if polar.any():
            # within a few km of a pole lat ± d leaves the sphere and cos φ vanishes: step a
            # true 10 m east and north along geodesics there instead
            out = np.empty(lon.shape + (2, 2))
            out[~polar] = self.jacobian(lon[~polar], lat[~polar])
            out[polar] = self._geodesic_jacobian(lon[polar], lat[polar])
            return out
        xe1, ye1 = self.forward(lon + d, lat)
        xe0, ye0 = self.forward(lon - d, lat)
        xn1, yn1 = self.forward(lon, lat + d)
        xn0, yn0 = self.forward(lon, lat - d)
        m, n = radii_of_curvature(lat)
        de = 2.0 * np.radians(d) * n * np.cos(np.radians(lat))  # true metres east
        dn = 2.0 * np.radians(d) * m  # true metres north
        col_e = np.stack([(xe1 - xe0) / de, (ye1 - ye0) / de], axis=-1)
        col_n = np.stack([(xn1 - xn0) / dn, (yn1 - yn0) / dn], axis=-1)
        return np.stack([col_e, col_n], axis=-1)

    def _geodesic_jacobian(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """J from the projected images of true 10 m steps east and north (geodesics on WGS 84),
        central differences; (n,) → (n, 2, 2)."""
        geod = pyproj.Geod(ellps="WGS84")
        step = 10.0
        cols = []
        for azimuth in (90.0, 0.0):
            a = np.full(lon.shape, azimuth)
            lo1, la1, _ = geod.fwd(lon, lat, a, np.full(lon.shape, step))
            lo0, la0, _ = geod.fwd(lon, lat, a + 180.0, np.full(lon.shape, step))
            x1, y1 = self.forward(lo1, la1)
            x0, y0 = self.forward(lo0, la0)
            cols.append(np.stack([(x1 - x0) / (2 * step), (y1 - y0) / (2 * step)], axis=-1))
        return np.stack(cols, axis=-1)

    def scale_factor(self, lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
        """Point scale factor k ≥ 0 (projected length / true length on the ellipsoid).

        For a conformal CRS (UTM, Mercator, stereographic, Lambert conformal) k is the same in
        every direction; for other projections the square root of the areal scale is returned,
        which is the mean stretch (documented approximation).
        """
        f = self._proj.get_factors(np.asarray(lon, float), np.asarray(lat, float), errcheck=False)
        k = np.asarray(f.meridional_scale, float)
        if not self.is_conformal:
            k = np.sqrt(np.asarray(f.areal_scale, float))
        return k

    @cached_property
    def is_conformal(self) -> bool:
        op = self.crs.coordinate_operation
        method = (op.method_name if op is not None else "").lower()
        return any(w in method for w in ("transverse mercator", "mercator", "stereographic", "lambert conic conformal"))


def format_bbox(bbox, unit: str = "°") -> str:
    """``"W -20° E 13° S 43° N 63°"`` from (west, east, south, north): the one bbox order of
    every message and of ``meshviz info``; 6 significant digits (metres: whole metres)."""
    if bbox is None:
        return "the whole grid"
    w, e, s, n = (float(v) for v in bbox)
    if unit == "°":
        text = [f"{v:.6g}°" for v in (w, e, s, n)]
    else:
        text = [f"{v:.0f} {unit}" for v in (w, e, s, n)]
    return "W {} E {} S {} N {}".format(*text)


def box_outline(box, n: int = 21) -> tuple[np.ndarray, np.ndarray]:
    """The four edges of ``box`` (x0, x1, y0, y1) sampled at ``n`` points each, counter-clockwise
    from (x0, y0): x (4n,), y (4n,)."""
    x0, x1, y0, y1 = box
    t = np.linspace(0.0, 1.0, n)
    return (np.concatenate([x0 + (x1 - x0) * t, np.full(n, x1), x1 - (x1 - x0) * t, np.full(n, x0)]),
            np.concatenate([np.full(n, y0), y0 + (y1 - y0) * t, np.full(n, y1), y1 - (y1 - y0) * t]))


def lonlat_box_to_xy(projector: "Projector", box) -> tuple[float, float, float, float]:
    """Projected bbox (xmin, xmax, ymin, ymax) in metres of a lon/lat box (W, E, S, N degrees;
    its edges sampled)."""
    x, y = projector.forward(*box_outline(box))
    return float(np.min(x)), float(np.max(x)), float(np.min(y)), float(np.max(y))


def xy_box_to_lonlat(projector: "Projector", box_m) -> tuple[float, float, float, float]:
    """(west, east, south, north) degrees covering the projected box (x0, x1, y0, y1) metres
    (its outline sampled); the whole globe when no point of it maps back."""
    lon, lat = projector.inverse(*box_outline(box_m, 17))
    ok = np.isfinite(lon) & np.isfinite(lat)
    if not ok.any():
        return (-180.0, 180.0, -90.0, 90.0)
    return (float(lon[ok].min()), float(lon[ok].max()), float(lat[ok].min()), float(lat[ok].max()))


def geodesic_area(lon: np.ndarray, lat: np.ndarray) -> float:
    """Area of a closed lon/lat ring on the WGS 84 ellipsoid, m² (absolute value)."""
    area, _ = pyproj.Geod(ellps="WGS84").polygon_area_perimeter(lon, lat)
    return abs(float(area))


def degrees_to_metres(dlon: float, dlat: float, lat: float) -> tuple[float, float]:
    """Approximate east / north lengths (m) of a (dlon, dlat) degree step at latitude ``lat``."""
    r = 6_371_008.8
    return (math.radians(dlon) * r * math.cos(math.radians(lat)), math.radians(dlat) * r)
