"""Write a synthetic local survey for docs/bathymetry.md: a 60 × 60 km grid at 200 m in UTM zone 29N
(EPSG:32629), west of Mull, laid out as ``gdal_translate -of netCDF`` writes a GeoTIFF survey
(x/y in metres, north-up rows, ``Band1`` in metres positive down, a ``transverse_mercator``
grid-mapping variable with the CRS's WKT).

Its depths are the bundled ETOPO-5 resampled bilinearly, plus a 300 m deep of 4 km e-folding
radius at x = 670 km, y = 6 280 km that ETOPO-5 does not have: the detail a survey brings.

    python docs/make_survey.py out/survey.nc
"""

from __future__ import annotations

import sys

import numpy as np
import pyproj
from scipy.interpolate import RegularGridInterpolator

from meshviz.core.inputs.bathymetry import default_asset_path, load
from meshviz.core.inputs.survey import write_projected


def main(path: str) -> int:
    base = load(default_asset_path())
    crs = pyproj.CRS.from_epsg(32629)
    x = np.arange(640_000.0, 700_001.0, 200.0)
    y = np.arange(6_250_000.0, 6_310_001.0, 200.0)
    X, Y = np.meshgrid(x, y)
    lon, lat = pyproj.Transformer.from_crs(crs, 4326, always_xy=True).transform(X, Y)
    elev = RegularGridInterpolator((base.lat, base.lon), base.elevation)(
        np.stack([lat.ravel(), lon.ravel()], -1)).reshape(X.shape)
    elev -= 300.0 * np.exp(-((X - 670_000.0) ** 2 + (Y - 6_280_000.0) ** 2) / 4000.0**2)
    write_projected(path, x, y, elev, crs)
    print(f"{path}: {y.size} × {x.size} nodes at 200 m, EPSG:32629")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1] if len(sys.argv) > 1 else "survey.nc"))
