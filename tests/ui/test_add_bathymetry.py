"""File → Add bathymetry (issue 19): a local survey blended over the bundled grid, later wins.

The survey is written here: a plane of depths in UTM zone 31N (EPSG:32631) over the central
North Sea, 200 × 200 km at 1 km, all sea. Inside it, away from the blend band (3 cells of the
coarser grid: ≈ 28 km, plus two of the survey's cell diagonals), the depth the window reads
under a point is the plane's, computed here from the point's UTM coordinates; outside it, the
depth is what the window read there before the survey was added. A file that is not a
bathymetry, or a survey outside the domain, gives one dialog and changes nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyproj
import pytest
from qtpy import QtWidgets

from .conftest import wait_mesh

pytestmark = pytest.mark.gui

UTM31 = pyproj.CRS.from_epsg(32631)
X0, Y0 = 400_000.0, 6_100_000.0  # the survey's south-west corner, m
SIZE = 200_000.0
#: Points inside the survey, ≥ 50 km from its edges (UTM 31N metres).
INSIDE = [(500_000.0, 6_200_000.0), (450_000.0, 6_150_000.0), (550_000.0, 6_250_000.0),
          (450_000.0, 6_250_000.0)]
#: Points far outside it (lon, lat): northern North Sea, Irish Sea, Bay of Biscay, Norwegian Sea.
OUTSIDE = [(0.5, 58.5), (-5.0, 53.8), (-6.0, 46.0), (2.0, 62.0)]


def plane_depth(x, y):
    """The survey's depth, m: 50 m at its south-west corner, 20 m deeper east, 10 m north."""
    return 50.0 + 1e-4 * (np.asarray(x) - X0) + 5e-5 * (np.asarray(y) - Y0)


def write_plane_survey(path: Path) -> Path:
    from meshviz.core.inputs.survey import write_projected

    x = np.arange(X0, X0 + SIZE + 1.0, 1000.0)
    y = np.arange(Y0, Y0 + SIZE + 1.0, 1000.0)
    X, Y = np.meshgrid(x, y)
    return write_projected(path, x, y, -plane_depth(X, Y), UTM31)


def _to_lonlat(x, y):
    return pyproj.Transformer.from_crs(UTM31, 4326, always_xy=True).transform(x, y)


def _depths(win, lonlat):
    out = []
    for lon, lat in lonlat:
        r = win.readout_at_lonlat(lon, lat)
        assert r is not None and r["depth"] is not None
        out.append(r["depth"])
    return np.array(out)


def _metric_of_shown(win):
    m = win.metric_field
    return m is not None and m.grid is win.prepared.grid and not win.tasks.busy("metric")


def test_added_survey_wins_inside_and_keeps_the_grid_outside(win, qtbot, tmp_path):
    inside_ll = [_to_lonlat(x, y) for x, y in INSIDE]
    qtbot.waitUntil(lambda: _metric_of_shown(win), timeout=60_000)
    before_in, before_out = _depths(win, inside_ll), _depths(win, OUTSIDE)
    want = plane_depth(*np.array(INSIDE).T)
    assert np.abs(before_in - want).max() > 5.0  # the survey differs from ETOPO-5 there
    base = win.bathymetry_paths
    assert len(base) == 1 and win.windowTitle() == f"meshviz — {Path(base[0]).name}"

    survey = write_plane_survey(tmp_path / "survey.nc")
    old = win.prepared
    win.add_bathymetry(survey)  # in the background, with its progress bar
    assert win.loading.busy and win.loading.progress.isVisible()
    qtbot.waitUntil(lambda: win.prepared is not old, timeout=120_000)
    assert not win.loading.progress.isVisible()
    assert win.bathymetry_paths == (base[0], str(survey))
    names = f"{Path(base[0]).name} + survey.nc"
    assert win.windowTitle() == f"meshviz — {names}"
    assert win.status_label.text().startswith(names)
    assert [s.name for s in win.prepared.mosaic.sources] == [Path(base[0]).name, "survey.nc"]

    qtbot.waitUntil(lambda: _metric_of_shown(win), timeout=60_000)
    np.testing.assert_allclose(_depths(win, inside_ll), want, atol=0.05)
    np.testing.assert_allclose(_depths(win, OUTSIDE), before_out, rtol=1e-9, atol=1e-6)

    # the mesh made on it takes the survey's depths at its vertices inside the survey
    qtbot.waitUntil(lambda: win.result is not None and win.result.prepared is win.prepared,
                    timeout=180_000)
    wait_mesh(qtbot, win)
    from meshviz.core.gauges.cfl import vertex_depths

    r = win.result
    px, py = pyproj.Transformer.from_crs(4326, UTM31, always_xy=True).transform(
        r.mesh.lonlat[:, 0], r.mesh.lonlat[:, 1])
    core = (px > X0 + 40e3) & (px < X0 + SIZE - 40e3) & (py > Y0 + 40e3) & (py < Y0 + SIZE - 40e3)
    assert core.sum() > 10
    np.testing.assert_allclose(vertex_depths(r)[core], plane_depth(px[core], py[core]), atol=0.05)


def test_bad_added_file_gives_one_dialog_and_changes_nothing(win, qtbot, tmp_path, monkeypatch):
    from meshviz.core.inputs.survey import write_projected

    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical",
                        lambda *a, **k: calls.append(a) or QtWidgets.QMessageBox.Ok)
    qtbot.waitUntil(lambda: not win.loading.busy, timeout=60_000)
    wait_mesh(qtbot, win, timeout=180_000)  # nothing left to land while the files fail
    bad = tmp_path / "bad.nc"
    bad.write_text("this is not netCDF\n")
    far = tmp_path / "far.nc"  # a survey in UTM zone 1N at the equator: far from the domain
    x = np.arange(0.0, 5001.0, 500.0)
    write_projected(far, x, x, -np.ones((x.size, x.size)), pyproj.CRS.from_epsg(32601))
    for path, says in ((bad, "bad.nc"), (far, "far.nc has no data inside the domain")):
        calls.clear()
        state = (win.prepared, win.bathymetry_paths, win.windowTitle(), win.result)
        win.add_bathymetry(path)
        qtbot.waitUntil(lambda: len(calls) == 1 and not win.loading.busy, timeout=60_000)
        qtbot.wait(200)
        assert len(calls) == 1
        assert calls[0][1] == "Cannot add bathymetry" and says in calls[0][2]
        assert "Cannot add bathymetry" in win.status_label.text()
        assert (win.prepared, win.bathymetry_paths, win.windowTitle(), win.result) == state
        assert not win.loading.progress.isVisible()
