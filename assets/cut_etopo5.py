"""Cut the paper's domain (20°W–13°E, 43°–63°N) out of ETOPO-5 into ``etopo5_nw_europe.nc``.

Usage (from the repository root)::

    .venv/bin/python assets/cut_etopo5.py [SOURCE] [--output PATH]

``SOURCE`` defaults to ``/usr/share/ferret-vis/data/etopo5.cdf`` (Debian package
``ferret-datasets``). The window is read with :func:`meshviz.core.inputs.bathymetry.load`, written as a
zlib-compressed CF netCDF-4 file with int16 elevation (ETOPO-5 values are whole metres, so this
is lossless), then read back and compared exactly with the source window; the script exits with
status 1 if anything differs. Set ``SOURCE_DATE_EPOCH`` to pin the date written in ``history``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import os
import pathlib
import sys

import netCDF4
import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # run from a checkout without installing meshviz

from meshviz.core.errors import MeshvizError  # noqa: E402
from meshviz.core.inputs.bathymetry import load  # noqa: E402

DEFAULT_SOURCE = pathlib.Path("/usr/share/ferret-vis/data/etopo5.cdf")
DEFAULT_OUTPUT = HERE.parent / "meshviz" / "data" / "etopo5_nw_europe.nc"
#: Legrand et al. (2007): (west, east, south, north) in degrees.
BBOX = (-20.0, 13.0, 43.0, 63.0)
#: Grid size the paper reports for this box, (ny, nx).
EXPECTED_SHAPE = (241, 396)
#: int16 fill for missing nodes (there are none in this window; kept for CF correctness).
FILL = np.int16(-32768)

REFERENCES = (
    "National Geophysical Data Center, 1988: ETOPO-5 Digital Relief of the Surface of the Earth. "
    "Data Announcement 88-MGG-02, NOAA, National Geophysical Data Center, Boulder, Colorado. "
    "Legrand, S., Deleersnijder, E., Delhez, E., Legat, V., 2007: Unstructured, anisotropic mesh "
    "generation for the Northwestern European continental shelf, the continental slope and the "
    "neighbouring ocean. Continental Shelf Research 27, 1344-1356."
)


def _history_date() -> str:
    """UTC timestamp for ``history``; ``SOURCE_DATE_EPOCH`` makes it reproducible."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    when = (dt.datetime.fromtimestamp(int(epoch), dt.timezone.utc) if epoch
            else dt.datetime.now(dt.timezone.utc))
    return when.strftime("%Y-%m-%dT%H:%M:%SZ")


def _as_int16(elevation: np.ndarray) -> np.ndarray:
    """Elevation (ny, nx) float64 metres as int16, refusing anything that would lose data."""
    valid = elevation[~np.isnan(elevation)]
    if not np.array_equal(valid, np.round(valid)):
        raise SystemExit("source elevations are not whole metres; int16 would lose data")
    if valid.min() <= FILL or valid.max() > np.iinfo(np.int16).max:
        raise SystemExit("source elevations do not fit int16")
    return np.where(np.isnan(elevation), FILL, elevation).astype(np.int16)


def write(bathy, output: pathlib.Path, source: pathlib.Path, command: str) -> None:
    """Write ``bathy`` to ``output`` (via a temporary file, so no half-written asset remains)."""
    tmp = output.with_suffix(".nc.tmp")
    with netCDF4.Dataset(tmp, "w", format="NETCDF4") as ds:
        ds.title = "ETOPO-5 relief of the Northwestern European shelf, 20W-13E, 43N-63N"
        ds.Conventions = "CF-1.8"
        ds.source = (f"NOAA NGDC ETOPO-5, variable {bathy.variable} of {source} (Debian "
                     f"package ferret-datasets, from IRI/LDEO worldbath.nc); nodes unchanged")
        ds.history = f"{_history_date()}: {command}"
        ds.license = "public domain (NOAA NGDC ETOPO-5)"
        ds.references = REFERENCES
        ds.comment = ("Longitudes are the source file's own coordinates: their spacing "
                      "(359.92/4319 = 0.0833341 deg) is slightly more than 5 arc-minutes and "
                      "the step across 0E (359.92 -> 360) is 0.08 deg; see assets/README.md.")
        ds.createDimension("lat", bathy.lat.size)
        ds.createDimension("lon", bathy.lon.size)
        lat = ds.createVariable("lat", "f8", ("lat",))
        lat.setncatts({"units": "degrees_north", "standard_name": "latitude",
                       "long_name": "latitude", "axis": "Y"})
        lat[:] = bathy.lat
        lon = ds.createVariable("lon", "f8", ("lon",))
        lon.setncatts({"units": "degrees_east", "standard_name": "longitude",
                       "long_name": "longitude", "axis": "X"})
        lon[:] = bathy.lon
        elev = ds.createVariable("elevation", "i2", ("lat", "lon"), zlib=True, complevel=9,
                                 shuffle=True, fill_value=FILL)
        # "altitude" (height above the geoid ~ mean sea level) is the CF name that matches
        # ETOPO-5, whose relief is relative to sea level, not to the ellipsoid.
        elev.setncatts({"units": "m", "positive": "up", "standard_name": "altitude",
                        "long_name": "relief of the surface of the Earth (sea floor < 0)"})
        elev[:] = _as_int16(bathy.elevation)
    tmp.replace(output)


def verify(output: pathlib.Path, bathy) -> list[str]:
    """Problems found when reading ``output`` back against the source window ``bathy``."""
    back = load(output)
    problems = []
    if back.shape != EXPECTED_SHAPE:
        problems.append(f"shape {back.shape} != paper's {EXPECTED_SHAPE}")
    for name in ("lon", "lat", "elevation"):
        if not np.array_equal(getattr(back, name), getattr(bathy, name), equal_nan=True):
            problems.append(f"{name} differs from the source")
    return problems


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", nargs="?", type=pathlib.Path, default=DEFAULT_SOURCE,
                        help=f"ETOPO-5 netCDF file (default {DEFAULT_SOURCE})")
    parser.add_argument("--output", type=pathlib.Path, default=DEFAULT_OUTPUT,
                        help=f"file to write (default {DEFAULT_OUTPUT})")
    args = parser.parse_args(argv)
    try:
        bathy = load(args.source, BBOX)
    except MeshvizError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    command = "python assets/cut_etopo5.py " + " ".join(sys.argv[1:] if argv is None else argv)
    write(bathy, args.output, args.source, command.strip())
    problems = verify(args.output, bathy)
    for problem in problems:
        print(f"error: {problem}", file=sys.stderr)
    if not problems:
        print(f"wrote {args.output}: {bathy.shape[0]} x {bathy.shape[1]} (lat x lon), "
              f"bbox {bathy.bbox}, elevation {np.nanmin(bathy.elevation):g}.."
              f"{np.nanmax(bathy.elevation):g} m, {args.output.stat().st_size} bytes")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
