"""The explorer's ``cfl`` layer (issue 19): Δt_e per element on a log colour map, the limiting
elements outlined, its histogram and dt_max in the histogram dock.

Checked against a computation written here, not through meshviz.core.gauges.cfl: each edge's geodesic
length on the WGS 84 ellipsoid from pyproj.Geod, the vertex depths interpolated bilinearly with
scipy from the prepared grid's depth nodes, Δt_e = shortest edge / √(9.81 × deepest vertex).
"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest
from scipy.interpolate import RegularGridInterpolator

from .conftest import WEST_BRITAIN, make_current, wait_idle, window

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def win(qapp):
    """Δt_e is per element: a quarter of the whole sea's elements check it as well."""
    yield from window(qapp, bbox=WEST_BRITAIN)

#: Pure cyan-ish outline colour, as 8-bit RGB, and how far a pixel may be from it.
CYAN = np.array([0, 230, 255])


def independent_dt(result) -> np.ndarray:
    """(m,) Δt_e, s: shortest geodesic edge / √(9.81 D_max), D the grid's depth bilinearly at
    the vertices (+inf where the deepest vertex is dry)."""
    mesh, grid = result.mesh, result.prepared.grid
    depth = RegularGridInterpolator((grid.y, grid.x), grid.depth)(mesh.points[:, ::-1])
    tri = mesh.triangles
    lon, lat = mesh.lonlat[:, 0], mesh.lonlat[:, 1]
    geod = pyproj.Geod(ellps="WGS84")
    sides = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        _, _, d = geod.inv(lon[tri[:, a]], lat[tri[:, a]], lon[tri[:, b]], lat[tri[:, b]])
        sides.append(d)
    shortest = np.min(sides, axis=0)
    deepest = np.maximum(depth[tri].max(axis=1), 0.0)
    with np.errstate(divide="ignore"):
        return np.where(deepest > 0, shortest / np.sqrt(9.81 * deepest), np.inf)


def test_cfl_layer_values_outline_and_histogram(win, qtbot):
    from meshviz.ui.app import parse_layers
    from meshviz.ui.model.geometry import CFL_BINS

    assert parse_layers("cfl,boundary") == ("cfl", "boundary")  # --layers cfl
    make_current(qtbot, win)
    g = win.shown_geometry()
    want = independent_dt(g.result)
    wet = np.isfinite(want)
    assert wet.mean() > 0.99
    # the layer's values are Δt_e of every element
    assert np.array_equal(np.isfinite(g.dt), wet)
    np.testing.assert_allclose(g.dt[wet], want[wet], rtol=1e-7)
    dt_max = want[wet].min()
    assert g.dt_max == pytest.approx(dt_max, rel=1e-7)
    assert 1.0 < dt_max < 1000.0  # seconds: a shelf-sea mesh's Courant limit
    # and the report's figure for the same mesh (the depths the mesh files are written with)
    from meshviz.core.gauges.cfl import for_run

    assert for_run(g.result)["dt_max_s"] == pytest.approx(dt_max, rel=1e-7)

    win.show_only(["cfl"])
    wait_idle(qtbot, win)
    layer = win.layers["cfl"]
    near = int((want <= 1.2 * dt_max).sum())
    assert near >= 1
    assert layer.outlined == near
    lg = layer.legend()
    assert lg.log and lg.clim[0] <= dt_max < 10 * lg.clim[0]
    assert lg.clim[1] >= np.percentile(want[wet], 99)
    # the outline is drawn: cyan pixels on the map, none without the layer
    img = win.vtk_image().reshape(-1, 3).astype(int)
    cyan = (np.abs(img - CYAN).sum(axis=1) < 60).sum()
    assert cyan >= 4
    win.show_only(["bathymetry"])
    wait_idle(qtbot, win)
    img = win.vtk_image().reshape(-1, 3).astype(int)
    assert (np.abs(img - CYAN).sum(axis=1) < 60).sum() < cyan / 10

    # the histogram dock: density per decade on log-spaced bins, a line at dt_max
    h = win.hist_panel.cfl
    assert h.log and np.allclose(np.diff(np.log10(h.bins)), 0.1)
    edges = np.log10(CFL_BINS)
    counts, _ = np.histogram(np.log10(np.clip(want[wet], CFL_BINS[0], CFL_BINS[-1])), bins=edges)
    np.testing.assert_allclose(h.current, counts / (counts.sum() * np.diff(edges)), rtol=1e-12)
    assert h.marker == pytest.approx(dt_max, rel=1e-7)
    assert f"dt_max {dt_max:.3g} s" in win.hist_panel.stats.text()
    assert f"{near:,} elements within 1.2 × dt_max" in win.hist_panel.stats.text()

    # the element panel gives the picked element's Δt_e: the one that sets dt_max
    e = int(np.argmin(want))
    m = g.result.mesh
    info = win.pick_xy(*m.points[m.triangles[e]].mean(axis=0))
    assert info["element"] == e and info["dt"] == pytest.approx(dt_max, rel=1e-7)
    assert f"Δt_e = {dt_max:.3g} s" in win.info_panel.text()
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
