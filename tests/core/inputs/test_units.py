"""Units of length (issue 27): every length a file or a parameter file gives is converted, from
one table, whatever its spelling; what is not a length is refused naming the units.

The conversion factors are checked against their definitions (the international foot is
0.3048 m exactly, the US survey foot 1200/3937 m, a fathom 6 ft, a nautical mile 1852 m), not
against the table.
"""

from __future__ import annotations

import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.core.errors import ParameterError, ReadError
from meshviz.core.inputs.bathymetry import load
from meshviz.core.inputs.units import metres_per
from tests.conftest import write_lonlat_grid

LON = np.arange(-8.0, -4.0 + 1e-9, 0.25)
LAT = np.arange(55.0, 58.0 + 1e-9, 0.25)
Z_M = np.where(LON[None, :] < -6, -120.0, 30.0) * np.ones((LAT.size, 1))

DEFINITIONS = {
    "m": 1.0, "metre": 1.0, "meters": 1.0, "METERS": 1.0, "metres above mean sea level": 1.0,
    "km": 1000.0, "kilometres": 1000.0, "cm": 0.01, "centimeters": 0.01, "mm": 0.001,
    "ft": 0.3048, "feet": 0.3048, "foot": 0.3048, "international_foot": 0.3048,
    "US_survey_foot": 1200.0 / 3937.0, "US survey feet": 1200.0 / 3937.0,
    "fathom": 6 * 0.3048, "fathoms": 6 * 0.3048, "nmi": 1852.0, "nautical_mile": 1852.0,
    "nautical miles": 1852.0, "mi": 1760 * 0.9144, "statute miles": 1760 * 0.9144,
}


@pytest.mark.parametrize("units", sorted(DEFINITIONS))
def test_a_grid_in_any_unit_of_length_is_read_in_metres(tmp_path, units):
    factor = DEFINITIONS[units]
    values = Z_M / factor  # the file holds the same relief in its own unit
    path = write_lonlat_grid(tmp_path / "g.nc", LON, LAT, values, units=units, positive="up")
    np.testing.assert_allclose(load(path).elevation, Z_M, rtol=2e-7)  # float32 in the file


@pytest.mark.parametrize("units", ["degC", "K", "nm"])
def test_what_is_not_a_length_is_refused_naming_its_units(tmp_path, units):
    path = write_lonlat_grid(tmp_path / "g.nc", LON, LAT, Z_M, units=units)
    with pytest.raises(ReadError, match=f"'{units}', not a length"):
        load(path, variable="elevation")


def test_nm_is_not_guessed_to_be_a_nautical_mile():
    from meshviz.core.inputs.paramfile import length

    assert metres_per("nm") is None
    with pytest.raises(ParameterError, match="nm is a nanometre in UDUNITS: write nmi"):
        length("3 nm", "h_min")


def test_a_bare_mile_is_not_guessed_to_be_statute_or_nautical(tmp_path):
    from meshviz.core.inputs.paramfile import length

    for text in ("6 mile", "6 miles", "6 Miles"):
        with pytest.raises(ParameterError, match="a mile is nautical at sea and statute on land: write nmi or mi"):
            length(text, "h_min")
    assert metres_per("miles") is None
    path = write_lonlat_grid(tmp_path / "g.nc", LON, LAT, Z_M / 1852.0, units="miles", positive="up")
    with pytest.raises(ReadError, match="'miles', not a length .*write nmi or mi"):
        load(path, variable="elevation")


@pytest.mark.parametrize("text, metres", [
    ("6 km", 6000.0), ("3 nmi", 3 * 1852.0), ("2 nautical miles", 3704.0), ("20000 ft", 6096.0),
    ("10 fathoms", 18.288), ("250 cm", 2.5), ("500 US survey feet", 500 * 1200.0 / 3937.0),
    ("25 metres", 25.0), ("25 meters", 25.0), ("1e3 m", 1000.0),
])
def test_parameter_file_lengths_in_any_unit(tmp_path, text, metres):
    from meshviz.core.inputs.paramfile import load_params

    p = tmp_path / "p.toml"
    p.write_text(f'[metric]\nD_star = "{text}"\n')
    assert load_params(p)[1].metric.D_star == pytest.approx(metres, rel=1e-12)


def test_a_survey_in_feet(tmp_path):
    """A survey on a UTM grid whose eastings, northings and depths are in US survey feet (a State
    Plane habit): read in metres, the same as the one written in metres."""
    from meshviz.core.inputs.survey import load_projected, write_projected

    crs = pyproj.CRS.from_epsg(32630)
    x = 400_000.0 + 200.0 * np.arange(40)
    y = 6_200_000.0 + 200.0 * np.arange(30)
    z = -(20.0 + 0.01 * (x[None, :] - x[0])) * np.ones((y.size, 1))
    metres = write_projected(tmp_path / "m.nc", x, y, z, crs)
    feet = write_projected(tmp_path / "f.nc", x, y, z, crs)
    us_ft = 1200.0 / 3937.0
    with netCDF4.Dataset(feet, "a") as ds:
        for name in ("x", "y"):
            v = ds[name]
            v[:] = v[:] / us_ft
            v.units = "US_survey_foot"
        ds["Band1"][:] = ds["Band1"][:] / us_ft
        ds["Band1"].units = "ftUS"
    a, _, spacing_a = load_projected(metres)
    b, _, spacing_b = load_projected(feet)
    np.testing.assert_allclose(spacing_b, spacing_a, rtol=1e-9)
    np.testing.assert_allclose(b.lon, a.lon, atol=1e-9)
    np.testing.assert_allclose(b.elevation, a.elevation, atol=1e-3, equal_nan=True)
