"""The explorer opens a coastline file: the sea is cut by its land, and back."""

from pathlib import Path

import pytest

pytestmark = pytest.mark.gui

GSHHG = Path(__file__).resolve().parents[2] / "assets" / "gshhg_h_nw_europe.gmt"


def test_open_coastline_cuts_the_sea(qapp, tmp_path, monkeypatch):
    import os

    if os.environ.get("QT_QPA_PLATFORM") == "offscreen":
        pytest.skip("the VTK view is blank offscreen: run under xvfb-run")
    from meshviz.ui.app import MainWindow, WindowOptions

    win = MainWindow(options=WindowOptions(interactive_errors=False, auto_mesh=False))
    try:
        assert win.wait_loaded()
        etopo_area = win.prepared.sea.area
        assert win.open_coastline(GSHHG, wait=True)
        # GSHHG's land takes 2.3 % of ETOPO-5's sea off (3.175 -> 3.101 million km²)
        assert win.prepared.sea.area == pytest.approx(3.1015e12, rel=2e-3)
        assert win.prepared.sea.area < etopo_area
        assert "rings" in win.status_label.text()
        # A broken file keeps the current sea and says why
        bad = tmp_path / "bad.geojson"
        bad.write_text("not json")
        assert not win.open_coastline(bad, wait=True)
        assert win.coastline_path == str(GSHHG)
        assert win.prepared.sea.area == pytest.approx(3.1015e12, rel=2e-3)
        assert "bad.geojson" in win.errors[-1]
        assert win.open_coastline(None, wait=True)
        assert win.prepared.sea.area == pytest.approx(etopo_area)
        win.open_coastline(GSHHG)  # in the background, as the File menu does
        assert win.wait_idle() and win.prepared.sea.area < etopo_area
    finally:
        win.close()
        qapp.processEvents()
