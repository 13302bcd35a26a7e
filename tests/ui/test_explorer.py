"""The explorer's map (graticule, readout, colour bars, exports), mesh-this-view, level of detail,
A/B comparison and the parameter-file and closing findings of the review (issue 11)."""

import json

import numpy as np
import pytest
from qtpy import QtWidgets

from meshviz.core.params import COARSE

from .conftest import WEST_BRITAIN, make_current, ms, wait_idle, wait_mesh, window
from .synthetic import structured_result

pytestmark = pytest.mark.gui


@pytest.fixture(scope="module")
def win(qapp):
    """The map's decorations, exports, A/B and parameter files do not need the whole sea; the
    cameras used here (Hebrides, Irish Sea) lie inside the west of Britain."""
    yield from window(qapp, bbox=WEST_BRITAIN)


@pytest.fixture()
def dialogs(monkeypatch):
    calls = []
    monkeypatch.setattr(QtWidgets.QMessageBox, "critical", lambda *a, **k: calls.append(a))
    return calls


def _dark(img):
    return (img.astype(int).sum(axis=-1) < 200)


def test_graticule_labels_and_colour_bars_outside_the_map(win, qtbot):
    wait_mesh(qtbot, win)
    win.show_only(["bathymetry", "boundary", "graticule", "anisotropy"])
    win.set_camera("hebrides")
    wait_idle(qtbot, win)
    deco = win.decorations()
    texts = {t for _, _, t in deco.labels}
    assert {"8°W", "7°W", "57°N"} <= texts  # the Hebrides between 10°W and 5°W, 55.5°N and 58.5°N
    assert [lg.title for lg in deco.legends] == ["depth D (m)", "anisotropy r = h_par/h_perp"]
    assert deco.scale_km in (20.0, 50.0, 100.0) and deco.scale_px > 0
    img = win.map_image()
    r = win.frame.export_map_rect()
    x0, x1, y0, y1 = int(r.left()), int(r.right()), int(r.top()), int(r.bottom())
    # labels: dark text pixels in the left and bottom margins
    assert _dark(img[y0:y1, : x0 - 6]).sum() > 100
    assert _dark(img[y1 + 5: y1 + 18, x0:x1]).sum() > 100
    # colour bars: saturated pixels right of the map only, none over it
    right = img[y0:y1, x1 + 2:].astype(int)
    assert (right.max(axis=-1) - right.min(axis=-1) > 60).sum() > 500


def test_exports_keep_the_frame_at_every_scale(win, qtbot):
    win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
    win.set_camera("irish-sea")
    wait_idle(qtbot, win)
    r = win.frame.export_map_rect()
    used = win.frame.used_rect()
    counts = {}
    for s in (1, 2, 4):
        img = win.map_image(s)
        assert img.shape[:2] == (used.height() * s, used.width() * s)
        counts[s] = _dark(img[int(r.top()) * s: int(r.bottom()) * s, : int(r.left() - 6) * s]).sum()
    # the lat labels are drawn at every scale, their ink growing with the area (s²)
    assert counts[1] > 50
    assert 2.0 < counts[2] / counts[1] < 8.0 and 8.0 < counts[4] / counts[1] < 32.0
    cap = win.map_image(1, caption=True)
    assert cap.shape[0] > used.height() and cap.shape[1] == used.width()
    text = win.caption_text()
    assert "vertices" in text and "β" in text and "h*=6 km" in text and "layers: bathymetry" in text


def test_cursor_readout_equals_the_core(win, qtbot):
    wait_mesh(qtbot, win)
    lon, lat = -8.0, 57.0  # on the Hebridean shelf
    r = win.readout_at_lonlat(lon, lat)
    x, y = win.prepared.projector.forward(np.array([lon]), np.array([lat]))
    s = win.prepared.metric(win.params.metric).at(np.array([[x[0], y[0]]]))
    assert r["lon"] == pytest.approx(lon) and r["lat"] == pytest.approx(lat)
    assert r["depth"] == pytest.approx(float(s.depth[0])) and r["depth"] > 50
    assert r["h_par"] == pytest.approx(float(s.h_par[0]))
    assert r["h_perp"] == pytest.approx(float(s.h_perp[0]))
    assert r["r"] == pytest.approx(float(s.h_par[0] / s.h_perp[0]))
    e = win.result.mesh  # β of the element containing the point
    tri = e.points[e.triangles[r["element"]]]
    assert win.shown_geometry().locator.locate((x[0], y[0])) == r["element"]
    assert r["beta"] == pytest.approx(float(win.result.quality.beta[r["element"]]))
    assert tri[:, 0].min() <= x[0] <= tri[:, 0].max()
    assert "8.000°W 57.000°N" in win.readout_label.text() and "β" in win.readout_label.text()
    assert win.readout_at_lonlat(-40.0, 57.0) is None  # off the grid


def test_ellipses_follow_a_manual_pan(win, qtbot):
    win.show_only(["bathymetry", "ellipses", "boundary"])
    win.set_camera("hebrides")
    wait_idle(qtbot, win)
    before = win.layers["ellipses"].key
    cam = win.plotter.camera
    fx, fy, fz = cam.GetFocalPoint()
    px, py, pz = cam.GetPosition()
    d = 0.5 * cam.GetParallelScale()
    cam.SetFocalPoint(fx + d, fy, fz)  # a pan, not a bookmark
    cam.SetPosition(px + d, py, pz)
    win.plotter.render()
    qtbot.waitUntil(lambda: not win.view_timer.isActive(), timeout=5_000)
    wait_idle(qtbot, win)
    after = win.layers["ellipses"].key
    assert after[1] != before[1] and after[1] == pytest.approx(win.view_box_km())
    assert win.layers["ellipses"].n_drawn > 100


def test_mesh_this_view(win, qtbot):
    wait_mesh(qtbot, win)
    full = win.full_geometry
    box = (-9.0, -5.0, 55.5, 58.0)
    shown = []
    win.mesh_shown.connect(shown.append)
    try:
        assert win.mesh_view(box) > 0
        wait_mesh(qtbot, win)
        qtbot.waitUntil(lambda: len(shown) == 1, timeout=60_000)
    finally:
        win.mesh_shown.disconnect(shown.append)
    r = win.result
    ll = r.mesh.lonlat
    # open-boundary vertices lie on projected chords of the box's parallels: within ~1 m of them
    tol = 1e-4
    assert ll[:, 0].min() >= box[0] - tol and ll[:, 0].max() <= box[1] + tol
    assert ll[:, 1].min() >= box[2] - tol and ll[:, 1].max() <= box[3] + tol
    assert r.mesh.crs == full.result.mesh.crs  # drawn over the full map
    assert (r.mesh.boundary_tags == 2).sum() > 10  # the cut edges are open boundary
    # the map: the full mesh dimmed without its cells in the box, then the view mesh
    assert win.full_geometry is full and len(win.pieces) == 2
    dim, view = win.pieces
    assert dim.dim and not view.dim and view.geometry.result is r
    c = full.lonlat_centres("triangles")[dim.keep["triangles"]]
    assert not ((c[:, 0] > box[0]) & (c[:, 0] < box[1]) & (c[:, 1] > box[2]) & (c[:, 1] < box[3])).any()
    # hidden layers are not updated; shown again, the mesh layer draws both pieces
    assert not win.layers["mesh"].visible and len(win.layers["mesh"].actors) == 1
    win.set_layer_visible("mesh", True)
    wait_idle(qtbot, win)
    assert len(win.layers["mesh"].actors) == 2
    assert win.layers["mesh"].actors[0].GetProperty().GetOpacity() < 0.5  # the dimmed full mesh
    assert win.hist_panel.geometry_shown is view.geometry
    win.clear_region()
    wait_mesh(qtbot, win)
    assert win.region is None and len(win.pieces) == 1


def test_level_of_detail_raster_when_zoomed_out(win, qtbot):
    from meshviz.ui.model.geometry import Piece, build_geometry
    from meshviz.ui.model.lod import BUDGET

    make_current(qtbot, win)  # a stale mesh's layers are dimmed (tests/ui/test_live.py)
    fake = build_geometry(structured_result(win.prepared, win.params, 2 * 329**2))
    assert len(fake.triangles) > BUDGET["triangles"] and len(fake.edges) > BUDGET["edges"]
    saved = win.pieces
    try:
        win.show_only(["mesh", "beta"])
        win.pieces = (Piece(fake),)
        win.set_camera("full")
        wait_idle(qtbot, win)
        assert win.layers["mesh"].modes() == ["raster"] and win.layers["beta"].modes() == ["raster"]
        img = win.vtk_image()
        # a texture, not a blank: the wireframe's colour (0.15 grey) over most of the map (the
        # 216 k triangles are denser than its pixels), white nowhere but beyond the mesh
        dark = (np.abs(img.reshape(-1, 3).astype(int) - 38) <= 8).all(axis=1).mean()
        assert dark > 0.6, dark
        # zoomed in, the cells in view fit the budget: geometry again
        from meshviz.ui.cameras import zoom_to_box

        g = win.prepared.grid
        cx, cy = 0.5 * (g.x[0] + g.x[-1]), 0.5 * (g.y[0] + g.y[-1])
        zoom_to_box(win.plotter, (cx, cx + 100e3, cy, cy + 100e3))
        win._view_settled()
        wait_idle(qtbot, win)
        assert win.layers["mesh"].modes() == ["geometry"] and win.layers["beta"].modes() == ["geometry"]
        n_drawn = win.layers["beta"].actors[0].GetMapper().GetInput().GetNumberOfCells()
        assert 0 < n_drawn <= BUDGET["triangles"]
    finally:
        win.pieces = saved
        win.set_pieces()
        win.show_only(["bathymetry", "mesh", "boundary", "graticule"])
        win.set_camera("full")
        wait_idle(qtbot, win)


def test_a_b_keeps_both_results(win, qtbot, tmp_path):
    wait_mesh(qtbot, win)
    a = win.full_geometry
    win.keep_slot("A")
    win.param_panel.set_value("h_min", 9.0)  # km: a coarser mesh
    wait_mesh(qtbot, win)
    qtbot.waitUntil(lambda: win.full_geometry is not a, timeout=60_000)
    wait_mesh(qtbot, win)
    b = win.full_geometry
    win.keep_slot("B")
    assert win.slots == {"A": a, "B": b}
    assert a.result.mesh.n_elements > b.result.mesh.n_elements
    win.show_slot("A")
    wait_idle(qtbot, win)
    assert [p.geometry for p in win.pieces] == [a] and win.result is a.result
    assert np.array_equal(win.hist_panel.beta.current, a.hist_beta)
    assert [lab for lab, _, _ in win.hist_panel.beta.overlays] == ["A", "B"]
    win.show_slot("B")
    assert [p.geometry for p in win.pieces] == [b]
    for k, g in (("A", a), ("B", b)):
        assert win.save_slot_report(k, tmp_path / f"{k}.json")
        rep = json.loads((tmp_path / f"{k}.json").read_text())
        assert rep["counts"]["elements"] == g.result.mesh.n_elements
        assert rep["parameters"]["metric"]["h_min"] == g.result.params.metric.h_min
    win.show_slot("current")
    win.param_panel.set_params(COARSE.metric)
    wait_mesh(qtbot, win)


@pytest.mark.parametrize("text,what", [
    ("metric = 5\n", "must be a table"),
    (b"\x80", "not valid TOML"),
    ('[domain]\ncrs = "EPSG:99999999"\n', "EPSG:99999999"),
    ("[metric]\nh_min = true\n", "h_min"),
])
def test_bad_parameter_files_are_refused(win, qtbot, tmp_path, dialogs, text, what):
    p = tmp_path / "p.toml"
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    before = win.params
    assert win.load_params_file(p) is False
    assert len(dialogs) == 1 and what in dialogs[0][2]
    assert "p.toml" in dialogs[0][2]  # every parameter-file error names the file
    assert win.params == before and win.param_panel.params == before.metric
    assert "loaded" not in win.status_label.text()


def test_values_beyond_the_sliders_are_shown_as_used(win, qtbot, tmp_path):
    p = tmp_path / "wide.toml"
    p.write_text("[metric]\nh_max = 400000.0\nD_star = 0.5\n")
    win.param_panel.auto.setChecked(False)
    try:
        assert win.load_params_file(p)
        assert win.params.metric.h_max == 400000.0 and win.params.metric.D_star == 0.5
        assert win.param_panel.spins["h_max"].value() == pytest.approx(400.0)
        assert win.param_panel.spins["D_star"].value() == pytest.approx(0.5)
        assert win.param_panel.spins["h_max"].text() == "400"
    finally:
        win.param_panel.set_params(COARSE.metric)
        win.param_panel.auto.setChecked(True)
        wait_mesh(qtbot, win)


def test_every_slider_step_changes_the_value():
    from meshviz.ui.widgets.panels import KNOBS, SLIDER_STEPS, from_slider, round_sig

    for k in KNOBS:
        v = [round_sig(from_slider(k, i)) for i in range(SLIDER_STEPS + 1)]
        assert all(b > a for a, b in zip(v, v[1:])), k.field


def test_tiles_appear_as_they_finish(win, qtbot):
    from meshviz.core.meshing.tiling import TilingParams

    wait_mesh(qtbot, win)
    win.set_layer_visible("mesh", True)
    saved = win.runner.tiling
    win.runner.tiling = TilingParams(tiles=3, workers=1)  # serial tiles in killable children
    seen = []
    try:
        win.start_mesh()
        qtbot.waitUntil(lambda: len(win.tile_pieces) >= 1, timeout=60_000)
        seen.append(len(win.tile_pieces))
        wait_idle(qtbot, win)
        if win.runner.busy:  # the wireframe shows the full mesh's pieces and the tiles so far
            assert len(win.layers["mesh"].key[:-2]) == len(win.pieces) + len(win.tile_pieces)
        wait_mesh(qtbot, win)
    finally:
        win.runner.tiling = saved
    assert seen and win.tile_pieces == []  # gone once the merged mesh is shown
    assert win.result.meshed.passes and any(p.get("tiles") for p in win.result.meshed.passes)


def test_prism_view_section_and_vtu(win, qtbot, tmp_path):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    wait_mesh(qtbot, win)
    win.set_camera("hebrides")
    wait_idle(qtbot, win)
    pw = win.open_prisms()
    qtbot.waitUntil(lambda: pw.data is not None, timeout=30_000)
    p = pw.data["prisms"]
    assert p.levels == 10 and len(p.wedges) == 10 * len(pw.data["triangles"])
    imgs = {}
    for c in ("depth", "thickness", "hc"):
        pw.colour.setCurrentText(c)
        imgs[c] = pw.image()
        assert imgs[c].std() > 15, c  # rendered, not blank
        # colour-bar labels without a trailing point or an exponent ("342.", "2.39e+03")
        bar = next(iter(pw.view3d.scalar_bars.values()))
        lo, hi = bar.GetLookupTable().GetRange()
        for v in (lo, hi):
            text = bar.GetLabelFormat() % v
            assert not text.endswith(".") and "e" not in text, (c, text)
    assert np.abs(imgs["depth"].astype(int) - imgs["hc"].astype(int)).sum() > 0
    # a vertical section across the shelf break west of the Hebrides, drawn by two clicks
    proj = win.prepared.projector
    (x0, x1), (y0, y1) = proj.forward(np.array([-10.0, -7.0]), np.array([57.0, 57.0]))
    win.start_section()
    win.section_click(x0, y0)
    win.section_click(x1, y1)
    qtbot.waitUntil(lambda: pw.section_data is not None, timeout=30_000)
    sec = pw.section_data["section"]
    assert sec.length == pytest.approx(np.hypot(x1 - x0, y1 - y0))
    top = sec.quads[sec.layer == 9]  # the surface layer: one quad per column crossed
    assert len(top) >= 5 and len(sec.quads) == 10 * len(top)
    # a conforming mesh: each column's cut starts where the previous one ended
    assert np.allclose(top[1:, 0, 0], top[:-1, 1, 0], atol=1e-6 * sec.length)
    assert top[-1, 1, 0] - top[0, 0, 0] > 0.5 * sec.length
    assert -sec.quads[..., 1].min() > 1000  # the slope: deeper than 1000 m at its west end
    # export: VTK reads wedges (cell type 13) with the per-prism data
    out = tmp_path / "prisms.vtu"
    assert pw.export_vtu(out)
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(str(out))
    r.Update()
    ug = r.GetOutput()
    assert ug.GetNumberOfCells() == len(p.wedges)
    assert {ug.GetCellType(i) for i in range(0, ug.GetNumberOfCells(), 97)} == {13}
    hc = vtk_to_numpy(ug.GetCellData().GetArray("hc_over_s"))
    assert np.isfinite(hc).all() and hc.max() > 0
    pw.close()


def test_view_region_and_reopening_a_bathymetry(win, qtbot):
    from meshviz.core.inputs.bathymetry import default_asset_path
    from meshviz.core.region import view_region
    from meshviz.ui.cameras import BOOKMARKS, view_box

    win.set_camera("hebrides")
    w, e, s, n = view_region(win.prepared, view_box(win.plotter))
    bw, be, bs, bn = BOOKMARKS["hebrides"]
    assert w <= bw and e >= be and s <= bs and n >= bn  # the visible region covers the bookmark
    old = win.prepared
    win.open_bathymetry(default_asset_path(), bbox=(-10.0, -4.0, 54.0, 59.0))  # in the background
    qtbot.waitUntil(lambda: win.prepared is not old, timeout=ms(30.0))
    wait_mesh(qtbot, win)
    assert win.prepared.bathymetry.bbox[0] >= -10.0 and win.prepared.bathymetry.bbox[1] <= -4.0
    ny, nx = win.prepared.grid.shape
    assert win.layers["bathymetry"].scalars().shape == (ny * nx,)
    assert win.result.prepared is win.prepared
    # no bbox: the window's own region again (the whole file for a window opened without one)
    win.open_bathymetry(default_asset_path(), bbox=None)
    qtbot.waitUntil(lambda: win.prepared.bathymetry.bbox[0] < WEST_BRITAIN[0] + 0.5, timeout=ms(30.0))
    wait_mesh(qtbot, win)
    w, e, s, n = win.prepared.bathymetry.bbox
    assert e <= WEST_BRITAIN[1] + 0.5 and n <= WEST_BRITAIN[3] + 0.5
