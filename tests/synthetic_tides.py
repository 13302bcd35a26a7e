"""Synthetic tidal models written in every supported layout, for the tests and the calibration of
``tidal_fraction`` (``scripts/tidal_fraction.py``). Not part of the installed package.

The files are written byte for byte as the real products are laid out (see each reader's
docstring): OTIS big-endian Fortran records, TPXO atlas netCDF (int32 transports in cm²/s on the
C-grid faces, (nx, ny) variables, 0–360° longitudes), FES netCDF (Ua/Ug and Va/Vg in cm/s and
degrees, fill values on land) and the CF ellipse file. A model is a regular lon/lat grid of cell
centres, a depth, and a function giving the complex velocity (u, v) in m/s anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from meshviz.core.io.atomic import atomic_path
from meshviz.core.metric.tides.ellipse import ellipse


@dataclass(frozen=True, eq=False)
class SyntheticModel:
    """A tidal model to write.

    Attributes
    ----------
    lon : (nx,) float64
        Cell-centre longitudes, degrees east, regular spacing.
    lat : (ny,) float64
        Cell-centre latitudes, regular spacing.
    depth : (ny, nx) float64
        Model depth, m (≤ 0 = land).
    current : callable
        ``current(constituent, lon, lat) -> (u, v)`` complex velocity amplitudes, m/s.
    constituents : tuple of str
    """

    lon: np.ndarray
    lat: np.ndarray
    depth: np.ndarray
    current: Callable
    constituents: tuple[str, ...] = ("m2", "s2")

    @property
    def dx(self) -> float:
        return float(self.lon[1] - self.lon[0])

    @property
    def dy(self) -> float:
        return float(self.lat[1] - self.lat[0])

    def faces(self, con: str):
        """Transports (m²/s) on the west (U) and south (V) faces, their depths and wet masks."""
        wet = self.depth > 0
        hz = np.where(wet, self.depth, 0.0)
        hu = 0.5 * (hz + np.roll(hz, 1, axis=1))
        hu[:, 0] = hz[:, 0]
        mu = wet & np.roll(wet, 1, axis=1)
        mu[:, 0] = wet[:, 0]
        hv = 0.5 * (hz + np.roll(hz, 1, axis=0))
        hv[0] = hz[0]
        mv = wet & np.roll(wet, 1, axis=0)
        mv[0] = wet[0]
        LON, LAT = np.meshgrid(self.lon, self.lat)
        u, _ = self.current(con, LON - self.dx / 2, LAT)
        _, v = self.current(con, LON, LAT - self.dy / 2)
        return np.where(mu, u * hu, 0), np.where(mv, v * hv, 0), hu * mu, hv * mv, mu, mv

    def centres(self, con: str):
        """(u, v) complex velocities at the cell centres, m/s, 0 on land."""
        LON, LAT = np.meshgrid(self.lon, self.lat)
        u, v = self.current(con, LON, LAT)
        wet = self.depth > 0
        return np.where(wet, u, 0), np.where(wet, v, 0)


def _record(fh, *arrays) -> None:
    """One Fortran sequential record (big-endian length markers around the data)."""
    data = b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)
    marker = np.array([len(data)], ">i4").tobytes()
    fh.write(marker + data + marker)


def write_otis(model: SyntheticModel, directory, name: str = "synth") -> Path:
    """grid_<name>, h_<name>, UV_<name> and the control file Model_<name> in ``directory``
    (an OTPS model folder); returns the control file's path."""
    d = Path(directory)
    (d / "DATA").mkdir(parents=True, exist_ok=True)
    nx, ny = len(model.lon), len(model.lat)
    xlim = np.array([model.lon[0] - model.dx / 2, model.lon[-1] + model.dx / 2], ">f4")
    ylim = np.array([model.lat[0] - model.dy / 2, model.lat[-1] + model.dy / 2], ">f4")
    names = np.array([c.ljust(4)[:4].encode() for c in model.constituents], "S4")
    nc = len(model.constituents)
    with atomic_path(d / "DATA" / f"grid_{name}") as tmp, tmp.open("wb") as fh:
        _record(fh, np.array([nx, ny], ">i4"), ylim, xlim, np.array([12.0], ">f4"), np.array([0], ">i4"))
        _record(fh, np.array([0], ">i4"))  # no open-boundary nodes: one dummy integer
        _record(fh, np.where(model.depth > 0, model.depth, 0).astype(">f4"))
        _record(fh, (model.depth > 0).astype(">i4"))
    header = (np.array([nx, ny, nc], ">i4"), ylim, xlim, names)
    with atomic_path(d / "DATA" / f"h_{name}") as tmp, tmp.open("wb") as fh:
        _record(fh, *header)
        for _ in model.constituents:
            _record(fh, np.zeros((ny, nx, 2), ">f4"))
    with atomic_path(d / "DATA" / f"UV_{name}") as tmp, tmp.open("wb") as fh:
        _record(fh, *header)
        for con in model.constituents:
            U, V, *_ = model.faces(con)
            _record(fh, np.stack([U.real, U.imag, V.real, V.imag], axis=-1).astype(">f4"))
    control = d / "DATA" / f"Model_{name}"
    with atomic_path(control) as tmp:
        tmp.write_text(f"DATA/h_{name}\nDATA/UV_{name}\nDATA/grid_{name}\n")
    return control


def _lon360(lon):
    return np.asarray(lon, float) % 360.0


def write_atlas(model: SyntheticModel, directory, version: str = "tpxo10") -> Path:
    """A TPXO atlas folder (grid + one u file per constituent, 0–360° longitudes); returns it."""
    import netCDF4

    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    tag = {"tpxo9": ("grid_tpxo9_atlas_30_v5.nc", "tpxo9_atlas_30_v5"),
           "tpxo10": ("grid_tpxo10atlas_v2.nc", "tpxo10_atlas_30_v2")}[version]
    lon_z, lat_z = _lon360(model.lon), model.lat
    coords = {"lon_z": lon_z, "lat_z": lat_z, "lon_u": _lon360(model.lon - model.dx / 2), "lat_u": lat_z,
              "lon_v": lon_z, "lat_v": lat_z - model.dy / 2}

    def axes(ds, names):
        for n in names:
            v = ds.createVariable(n, "f8", ("nx",) if n.startswith("lon") else ("ny",))
            v.units = "degree_east" if n.startswith("lon") else "degree_north"
            v[:] = coords[n]

    _, _, hu, hv, _, _ = model.faces(model.constituents[0])
    with atomic_path(d / tag[0]) as tmp, netCDF4.Dataset(tmp, "w") as ds:
        ds.createDimension("nx", len(lon_z))
        ds.createDimension("ny", len(lat_z))
        axes(ds, coords)
        for n, h in (("hz", np.where(model.depth > 0, model.depth, 0)), ("hu", hu), ("hv", hv)):
            v = ds.createVariable(n, "f4", ("nx", "ny"))
            v.units = "meter"
            v[:] = h.T
    for con in model.constituents:
        U, V, *_ = model.faces(con)
        with atomic_path(d / f"u_{con}_{tag[1]}.nc") as tmp, netCDF4.Dataset(tmp, "w") as ds:
            ds.createDimension("nx", len(lon_z))
            ds.createDimension("ny", len(lat_z))
            ds.createDimension("nct", 4)
            c = ds.createVariable("con", "S1", ("nct",))
            c[:] = np.array(list(con.ljust(4)), "S1")
            axes(ds, ("lon_u", "lat_u", "lon_v", "lat_v"))
            for n, q in (("uRe", U.real), ("uIm", U.imag), ("vRe", V.real), ("vIm", V.imag)):
                v = ds.createVariable(n, "i4", ("nx", "ny"))
                v.units = "centimeter^2/sec"
                v[:] = np.round(q * 1e4).astype(np.int32).T
    return d


def _lat_lon(ds, lat, lon, name_attr: str) -> None:
    """1-D ``lat`` and ``lon`` dimensions and coordinate variables, degrees; ``name_attr`` is the
    attribute naming them (FES files use long_name, CF files standard_name)."""
    for dim, vals, units in (("lat", lat, "degrees_north"), ("lon", lon, "degrees_east")):
        ds.createDimension(dim, len(vals))
        v = ds.createVariable(dim, "f8", (dim,))
        v.units = units
        setattr(v, name_attr, {"lat": "latitude", "lon": "longitude"}[dim])
        v[:] = vals


def write_fes(model: SyntheticModel, directory, version: str = "fes2014") -> Path:
    """An FES folder with eastward_velocity/ and northward_velocity/ (0–360° longitudes)."""
    import netCDF4

    d = Path(directory)
    fill = np.float32(1.8446744e19)
    order = np.argsort(_lon360(model.lon))
    for con in model.constituents:
        u, v = model.centres(con)
        wet = model.depth > 0
        fname = f"{con}.nc" if version == "fes2014" else f"{con}_{version}.nc"
        for sub, (a, g), q in (("eastward_velocity", ("Ua", "Ug"), u), ("northward_velocity", ("Va", "Vg"), v)):
            (d / sub).mkdir(parents=True, exist_ok=True)
            with atomic_path(d / sub / fname) as tmp, netCDF4.Dataset(tmp, "w") as ds:
                _lat_lon(ds, model.lat, _lon360(model.lon)[order], "long_name")
                amp = ds.createVariable(a, "f4", ("lat", "lon"), fill_value=fill)
                amp.units, amp.long_name = "cm/s", f"Tide amplitude at {con} frequency"
                pha = ds.createVariable(g, "f4", ("lat", "lon"), fill_value=fill)
                pha.units, pha.long_name = "degrees", f"Tide phase at {con} frequency"
                amp[:] = np.ma.masked_where(~wet, 100.0 * np.abs(q))[:, order]
                pha[:] = np.ma.masked_where(~wet, np.degrees(-np.angle(q)))[:, order]
    return d


def write_ellipses(model: SyntheticModel, path, constituent: str = "m2") -> Path:
    """A CF netCDF of ``constituent``'s ellipse parameters at the cell centres (NaN on land)."""
    import netCDF4

    u, v = model.centres(constituent)
    e = ellipse(u, v)
    wet = model.depth > 0
    p = Path(path)
    with atomic_path(p) as tmp, netCDF4.Dataset(tmp, "w") as ds:
        ds.constituent = constituent
        ds.Conventions = "CF-1.8"
        _lat_lon(ds, model.lat, model.lon, "standard_name")
        for name, vals, units in (("semi_major_axis", e.major, "m s-1"), ("semi_minor_axis", e.minor, "m s-1"),
                                  ("inclination", e.inclination, "degree"), ("phase", e.phase, "degree")):
            var = ds.createVariable(name, "f4", ("lat", "lon"), fill_value=np.float32(np.nan))
            var.units = units
            var[:] = np.where(wet, vals, np.nan)
    return p


def smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


#: The test case's regions (degrees): rectilinear south of CHANNEL_LAT, rotary north of
#: ROTARY_LAT, the slope between SLOPE_LON[0] and [1] (deep west of it), the coast at COAST_LON.
CHANNEL_LAT, ROTARY_LAT = 54.2, 54.8
SLOPE_LON, COAST_LON = (-8.2, -7.6), -3.5
#: Sizes (m) the test case is meshed with, over the coarse preset's other metric parameters.
#: MMG2D's element count in a region varies with the rest of the mesh even where the metric is
#: the same: in the deep region, the isotropic seeding pass gave 470 vs 450 elements at
#: h_max = 20 km with and without tides (4 %), 1 768 vs 1 788 at 10 km (1 %). At 10 km the
#: issue's ±2 % on that count can be resolved.
CHANNEL_CASE_SIZES = {"h_min": 4000.0, "h_star": 4000.0, "h_max": 10000.0}


def channel_inclination(lon):
    """Major-axis inclination of the test case's rectilinear flow, degrees counter-clockwise
    from east: 30° at the shelf edge turning to 70° at the coast."""
    return 30.0 + 40.0 * np.clip((lon - SLOPE_LON[1]) / (COAST_LON - SLOPE_LON[1]), 0.0, 1.0)


def channel_case_current(con, lon, lat):
    """Complex (u, v), m/s: rectilinear (major 1, minor 0.05) along :func:`channel_inclination`
    in the south and over the deep ocean, rotary (0.5, 0.48) in the north."""
    from meshviz.core.metric.tides.ellipse import from_ellipse

    s = smoothstep((lat - CHANNEL_LAT) / (ROTARY_LAT - CHANNEL_LAT))
    s = np.where(lon < SLOPE_LON[1], 0.0, s)  # the deep ocean is rectilinear too (and ignored)
    major = 1.0 - 0.5 * s
    minor = 0.05 * (1 - s) + 0.48 * s
    scale = 1.0 if con == "m2" else 0.3
    return from_ellipse(scale * major, scale * minor, channel_inclination(lon), 0.0)


def channel_case(step: float = 1 / 15):
    """(Bathymetry, SyntheticModel): a 9° × 3° box at 12–3°W, 53–56°N: 3.8° of deep ocean to
    the west (wide enough to hold several hundred elements of h_max, so that a ±2 % change in
    its element count is above the mesher's own pass-to-pass variation), a 200 m shelf break,
    a coast to the east; the tide of :func:`channel_case_current`."""
    from meshviz.core.inputs.bathymetry import Bathymetry

    lon = np.linspace(-12.0, -3.0, 181)
    lat = np.linspace(53.0, 56.0, 61)
    LON, LAT = np.meshgrid(lon, lat)
    depth = _case_depth(LON)
    bathy = Bathymetry(lon=lon, lat=lat, elevation=np.where(depth > 0, -depth, 20.0),
                       source="synthetic channel case", variable="elevation")
    mlon = np.arange(-12.5 + step / 2, -2.5, step)
    mlat = np.arange(52.5 + step / 2, 56.5, step)
    model = SyntheticModel(mlon, mlat, _case_depth(np.meshgrid(mlon, mlat)[0]), channel_case_current)
    return bathy, model


def _case_depth(lon):
    d = np.interp(lon, [-12.5, SLOPE_LON[0], SLOPE_LON[1], COAST_LON - 1.0, COAST_LON],
                  [2500.0, 2500.0, 120.0, 80.0, 0.0])
    return np.where(lon < COAST_LON, np.maximum(d, 1.0), -1.0)


#: The Irish-Sea-shaped case: the channels' boxes (W, E, S, N degrees), where the default
#: tidal_fraction is calibrated (docs/tides.md).
NORTH_CHANNEL = (-6.15, -5.55, 54.95, 55.35)
ST_GEORGES_CHANNEL = (-6.3, -5.3, 51.85, 52.25)
_IRL = ([52.1, 52.2, 53.0, 54.0, 54.55, 54.9, 55.25], [-7.6, -6.4, -6.05, -6.1, -5.45, -5.75, -6.05])
_GB = ([51.2, 51.65, 51.9, 52.5, 53.2, 53.4, 54.0, 54.6, 54.7, 55.0, 55.3, 55.5, 56.0],
       [-3.0, -4.9, -5.3, -4.3, -4.65, -3.1, -3.3, -4.85, -5.0, -5.1, -5.75, -5.7, -5.9])
_AXIS = ([51.2, 52.0, 53.0, 54.0, 54.7, 55.25, 56.0], [-5.9, -5.8, -5.45, -5.25, -5.5, -5.9, -6.4])


def _irish_land(lon, lat):
    ireland = (lat >= _IRL[0][0]) & (lat <= _IRL[0][-1]) & (lon < np.interp(lat, *_IRL))
    britain = lon > np.interp(lat, *_GB)
    man = np.hypot((lon + 4.55) / 0.2, (lat - 54.22) / 0.14) < 1.0
    return ireland | britain | man


def _irish_depth(lon, lat, step):
    from scipy.ndimage import distance_transform_edt

    land = _irish_land(lon, lat)
    km = step * 111.2 * np.array([1.0, np.cos(np.radians(54.0))])
    dist = distance_transform_edt(~land, sampling=km)  # km to the nearest land
    base = np.interp(lat, [51.2, 52.0, 53.0, 54.0, 55.2, 56.0], [110, 115, 90, 70, 150, 120])
    base = np.where(lon > -4.9, base * 0.5, base)  # the shallow eastern Irish Sea
    return np.where(land, -10.0, np.maximum(base * np.minimum(1.0, dist / 15.0), 2.0))


def irish_sea_current(con, lon, lat):
    """An M2-like current shaped like the Irish Sea's: rectilinear along the channels (ratio
    ≈ 16, up to 1.6 m/s in the North Channel), weaker and rounder in the basin, near-rotary
    around an amphidrome-like spot west of the Isle of Man."""
    from meshviz.core.metric.tides.ellipse import from_ellipse

    axis_lon = np.interp(lat, *_AXIS)
    dlon = np.gradient(np.array(_AXIS[1])) / np.gradient(np.array(_AXIS[0]))
    slope = np.interp(lat, _AXIS[0], dlon)  # d(lon)/d(lat) of the channel axis
    incl = np.degrees(np.arctan2(1.0, slope * np.cos(np.radians(lat))))
    incl = incl + 25.0 * np.tanh((lon - axis_lon) / 0.8) * np.exp(-((lat - 53.5) / 0.7) ** 2)
    major = np.interp(lat, [51.2, 52.0, 52.6, 53.5, 54.0, 54.6, 55.2, 56.0], [0.6, 1.2, 0.8, 0.4, 0.5, 1.0, 1.6, 0.6])
    ell = np.interp(lat, [51.2, 51.8, 52.4, 53.0, 54.2, 54.8, 56.0], [0.15, 0.06, 0.06, 0.25, 0.25, 0.06, 0.1])
    rot = np.exp(-(np.hypot((lon + 5.9) * 0.6, lat - 53.6) / 0.5) ** 2)
    minor = major * (ell + (0.85 - ell) * rot)
    scale = 1.0 if con == "m2" else 0.33
    return from_ellipse(scale * major, scale * minor, incl, 0.0)


def irish_sea_case(step: float = 1 / 30):
    """(Bathymetry, SyntheticModel) shaped like the Irish Sea, 7.5–2.5°W, 51.2–56°N, at
    ``step`` degrees: Ireland, Britain and the Isle of Man as land, a North Channel ≈ 20 km and a
    St George's Channel ≈ 75 km wide, 70–150 m deep, shoaling over 15 km at the coasts."""
    from meshviz.core.inputs.bathymetry import Bathymetry

    lon = np.arange(-7.5, -2.5 + step / 2, step)
    lat = np.arange(51.2, 56.0 + step / 2, step)
    LON, LAT = np.meshgrid(lon, lat)
    depth = _irish_depth(LON, LAT, step)
    bathy = Bathymetry(lon=lon, lat=lat, elevation=np.where(depth > 0, -depth, 20.0),
                       source="synthetic Irish Sea", variable="elevation")
    mlon, mlat = lon[:-1] + step / 2, lat[:-1] + step / 2
    M, L = np.meshgrid(mlon, mlat)
    model = SyntheticModel(mlon, mlat, _irish_depth(M, L, step), irish_sea_current)
    return bathy, model


def write_bathymetry(bathy, path) -> Path:
    """A CF netCDF elevation grid (lat, lon, elevation in m, positive up) of ``bathy``."""
    import netCDF4

    p = Path(path)
    with atomic_path(p) as tmp, netCDF4.Dataset(tmp, "w") as ds:
        ds.createDimension("lat", len(bathy.lat))
        ds.createDimension("lon", len(bathy.lon))
        for name, vals, units in (("lat", bathy.lat, "degrees_north"), ("lon", bathy.lon, "degrees_east")):
            v = ds.createVariable(name, "f8", (name,))
            v.units = units
            v[:] = vals
        z = ds.createVariable("elevation", "f4", ("lat", "lon"))
        z.units = "m"
        z[:] = bathy.elevation
    return p
