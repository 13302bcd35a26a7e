"""What every tidal reader returns (meshviz.core.metric.tides.currents): the unit table by hand
(transports to m²/s, velocities to m/s), C-grid faces brought to cell centres by hand, the
longitude window across a 0–360° seam."""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.errors import ReadError
from meshviz.core.metric.tides.currents import (
    TidalCurrents,
    centre,
    faces_to_centres,
    lon_window,
    runs,
    unit_factor,
)


@pytest.mark.parametrize("units, factor, kind", [
    ("m^2/s", 1.0, "transport"), ("cm^2/s", 1e-4, "transport"), ("cm2/s", 1e-4, "transport"),
    ("CM2 S-1", 1e-4, "transport"), ("m/s", 1.0, "velocity"), ("cm/s", 1e-2, "velocity"),
    (" cm s-1 ", 1e-2, "velocity"), ("centimeter/sec", 1e-2, "velocity")])
def test_units(units, factor, kind):
    assert unit_factor(units, "f") == (factor, kind)


def test_every_unit_in_the_table_is_what_its_name_says():
    from meshviz.core.metric.tides.currents import UNITS

    for name, (factor, kind) in UNITS.items():
        square = "2" in name
        assert kind == ("transport" if square else "velocity"), name
        cm = name.lower().startswith(("cm", "centi"))
        assert factor == ((1e-4 if square else 1e-2) if cm else 1.0), name


def test_unknown_units_are_refused_listing_the_known_ones():
    with pytest.raises(ReadError, match=r"f: unknown current units 'knots' \(expected one of .*cm/s"):
        unit_factor("knots", "f")
    assert unit_factor(None, "f", default="cm/s") == (1e-2, "velocity")


def test_faces_to_centres_by_hand():
    # a row of three cells; west faces of each (the last cell's east face lies beyond)
    q = np.array([[1.0, 3.0, 5.0]])
    ok = np.array([[True, True, True]])
    c, valid = faces_to_centres(q, ok, axis=1)
    np.testing.assert_allclose(c, [[2.0, 4.0, 5.0]])  # the mean of west and east; the last alone
    assert valid.all()
    ok = np.array([[True, False, True]])
    c, valid = faces_to_centres(q, ok, axis=1)
    np.testing.assert_allclose(c, [[1.0, 5.0, 5.0]])  # a dry face: the other face alone
    v, ok2 = centre(np.array([1.0]), np.array([False]), np.array([2.0]), np.array([False]))
    assert v.tolist() == [0.0] and ok2.tolist() == [False]
    c, valid = faces_to_centres(np.array([[1.0], [3.0]]), np.array([[True], [True]]), axis=0)
    np.testing.assert_allclose(c, [[2.0], [3.0]])


def test_a_window_across_the_seam_of_a_global_grid():
    lon = np.arange(0.0, 360.0, 1.0)
    idx, cont = lon_window(lon, (-20.0, 13.0, 40.0, 60.0), margin=0.5)
    assert cont[0] == -20.0 and cont[-1] == 13.0 and np.all(np.diff(cont) == 1.0)
    assert [(s.start, s.stop) for s in runs(idx)] == [(340, 360), (0, 14)]
    with pytest.raises(ReadError, match="no longitude within"):
        lon_window(np.arange(100.0, 110.0), (-20.0, 13.0, 40.0, 60.0))


def test_currents_check_their_shapes_and_validity():
    lon, lat = np.array([0.0, 1.0]), np.array([50.0, 51.0, 52.0])
    u = np.ones((3, 2), complex)
    with pytest.raises(ReadError, match="u has shape"):
        TidalCurrents(lon, lat, u.T, u, np.ones((3, 2), bool), "m2", "x", "src", "velocity")
    with pytest.raises(ReadError, match="no valid M2 current"):
        TidalCurrents(lon, lat, u, u, np.zeros((3, 2), bool), "m2", "x", "src", "velocity")
    c = TidalCurrents(lon, lat, u, 1j * u, np.array([[True, False]] * 3), "m2", "x", "src", "velocity")
    e = c.ellipses()
    assert np.isnan(e.major[:, 1]).all() and e.major[:, 0] == pytest.approx(1.0)
    assert (c.covariance()[:, 1] == 0).all()
