"""The explorer's inputs, round 3 (issue 27): a parameter file's CRS checked whether or not the
bathymetry has loaded, and the grid read again in a new one; several --bathymetry with --blend;
the readers' warnings in the status bar and the log.

Small synthetic grids written by the tests, nothing meshed: each window loads in seconds.
"""

from __future__ import annotations

import logging

import numpy as np
import pyproj
import pytest

from tests.conftest import write_lonlat_grid

pytestmark = pytest.mark.gui

LON = np.arange(-8.0, -4.0 + 1e-9, 1 / 12)
LAT = np.arange(55.0, 58.0 + 1e-9, 1 / 12)


def _grid(path, hole=False):
    z = np.where(LON[None, :] < -5.5, -100.0, 30.0) * np.ones((LAT.size, 1))
    if hole:
        z[10:14, 10:15] = -9999.0  # an undeclared fill in the sea
    return write_lonlat_grid(path, LON, LAT, z)


def _window(qapp, bathymetry, **kw):
    from meshviz.ui.app import MainWindow, WindowOptions

    w = MainWindow(None, WindowOptions(bathymetry, None, ["bathymetry"], auto_mesh=False,
                                       interactive_errors=False, **kw))
    w.show()
    return w


def _close(qapp, w):
    w.close()
    qapp.processEvents()


def test_an_unknown_crs_is_refused_while_the_grid_loads(qapp, tmp_path):
    """The window has not read its grid yet (the load's result waits for the event loop): a
    parameter file naming a CRS that does not exist is refused all the same, the parameters
    stay; once loaded, the grid is in the window's own CRS."""
    bad = tmp_path / "bad.toml"
    bad.write_text('[domain]\ncrs = "EPSG:99999"\n')
    w = _window(qapp, str(_grid(tmp_path / "g.nc")))
    try:
        before = w.params
        assert w.prepared is None and w.loading.busy
        assert w.load_params_file(bad) is False
        assert w.params == before and "unknown CRS 'EPSG:99999'" in w.errors[-1]
        assert str(bad) in w.errors[-1]
        assert w.wait_loaded()
        assert w.prepared.projector.crs.to_epsg() == 32630  # UTM of the box, not the file's
    finally:
        _close(qapp, w)


def test_a_new_crs_while_loading_reads_the_grid_again(qapp, tmp_path):
    """A valid CRS given while the grid loads: the grid being read (prepared in the old CRS) is
    read again, and the window meshes in the CRS its parameters name."""
    good = tmp_path / "good.toml"
    good.write_text('[domain]\ncrs = "EPSG:32629"\n')
    w = _window(qapp, str(_grid(tmp_path / "g.nc")))
    try:
        assert w.loading.busy
        assert w.load_params_file(good) is True
        assert w.wait_loaded()
        assert w.params.domain.crs == "EPSG:32629"
        assert w.prepared.projector.crs == pyproj.CRS.from_user_input("EPSG:32629")
        assert w.prepared.grid.crs == w.prepared.projector.crs
    finally:
        _close(qapp, w)


def test_several_bathymetries_and_blend(qapp, tmp_path):
    """meshviz gui --bathymetry A --bathymetry B --blend 5: the window blends them as meshviz
    mesh does (a mosaic of two sources, the band 5 km)."""
    from meshviz.cli import build_parser

    a, b = str(_grid(tmp_path / "a.nc")), str(_grid(tmp_path / "b.nc"))
    args = build_parser().parse_args(["gui", "--bathymetry", a, "--bathymetry", b, "--blend", "5"])
    assert args.bathymetry == [a, b] and args.blend == 5.0
    w = _window(qapp, tuple(args.bathymetry), blend_km=args.blend)
    try:
        assert w.wait_loaded()
        assert w.bathymetry_paths == (a, b) and w.loading.blend == 5000.0
        mosaic = w.prepared.mosaic
        assert mosaic is not None and len(mosaic.sources) == 2
    finally:
        _close(qapp, w)


def test_load_warnings_in_the_status_bar_and_the_log(qapp, tmp_path, caplog):
    path = str(_grid(tmp_path / "holes.nc", hole=True))
    w = _window(qapp, path)
    try:
        with caplog.at_level(logging.WARNING, logger="meshviz.ui"):
            assert w.wait_loaded()
            qapp.processEvents()
        said = [r.getMessage() for r in caplog.records if r.name == "meshviz.ui"]
        assert len(said) == 1 and "20 nodes of 'elevation' hold implausible values" in said[0]
        assert "at -9999 (a round fill value" in said[0]
        assert w.loading.warnings == (said[0],)
        label = w.loading.warning_label  # stays, whatever the status line says next
        assert label.isVisible() and label.text().startswith("⚠ 1 warning: ")
        assert label.toolTip() == said[0] and path in said[0]
    finally:
        _close(qapp, w)
