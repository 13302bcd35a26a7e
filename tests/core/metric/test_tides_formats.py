"""Tidal readers: hand-valued ellipses in every format, format detection, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from meshviz.core.errors import ParameterError, ReadError
from meshviz.core.metric.tides import detect_format, ellipse, read_currents
from tests import synthetic_tides as syn

# Three blocks of uniform current with hand-known ellipses (m/s, degrees from east):
#   west  (lon < -6): u = 1, v = 1 in phase        → rectilinear at 45°, major √2, minor 0
#   middle (-6..-4.5): u = cos ωt, v = 0.5 sin ωt   → major 1 east-west, minor +0.5 (counter-clockwise)
#   east  (> -4.5):   u = 0.3 cos ωt, v = −0.3 sin ωt → circle 0.3, clockwise (minor −0.3)
HAND = {"west": (np.sqrt(2.0), 0.0, 45.0), "middle": (1.0, 0.5, 0.0), "east": (0.3, -0.3, None)}
LON_AT = {"west": -7.5, "middle": -5.25, "east": -3.75}


def block_current(con, lon, lat):
    s = 1.0 if con == "m2" else 0.25
    u = np.where(lon < -6, 1.0, np.where(lon < -4.5, 1.0, 0.3)) + 0j
    v = np.where(lon < -6, 1.0 + 0j, np.where(lon < -4.5, -0.5j, 0.3j))
    return s * u, s * v


@pytest.fixture(scope="module")
def block_model():
    lon = np.arange(-9.0 + 0.05, -3.0, 0.1)
    lat = np.arange(53.0 + 0.05, 56.0, 0.1)
    LON, LAT = np.meshgrid(lon, lat)
    depth = np.where(LAT > 55.6, -10.0, 40.0 + 20.0 * (LON + 9))  # land in the north
    return syn.SyntheticModel(lon, lat, depth, block_current)


@pytest.fixture(scope="module")
def files(block_model, tmp_path_factory):
    d = tmp_path_factory.mktemp("tides")
    return {
        "tpxo-otis": syn.write_otis(block_model, d / "otis"),
        "tpxo-atlas": syn.write_atlas(block_model, d / "atlas", "tpxo9"),
        "tpxo10-atlas": syn.write_atlas(block_model, d / "atlas10", "tpxo10"),
        "fes": syn.write_fes(block_model, d / "fes"),
        "fes2022": syn.write_fes(block_model, d / "fes22", "fes2022"),
        "ellipse": syn.write_ellipses(block_model, d / "m2_ellipses.nc"),
    }


@pytest.mark.parametrize("kind", ["tpxo-otis", "tpxo-atlas", "tpxo10-atlas", "fes", "fes2022", "ellipse"])
def test_hand_ellipses_in_every_format(files, kind):
    c = read_currents(files[kind], "m2", bbox=(-8.5, -3.5, 53.5, 55.5))
    e = c.ellipses()
    j = np.argmin(np.abs(c.lat - 54.5))
    for block, (major, minor, incl) in HAND.items():
        i = np.argmin(np.abs(c.lon - LON_AT[block]))
        assert e.major[j, i] == pytest.approx(major, abs=2e-6), block
        assert e.minor[j, i] == pytest.approx(minor, abs=2e-6), block
        if incl is not None:
            assert e.inclination[j, i] == pytest.approx(incl, abs=1e-4), block
    assert not c.valid[c.lat > 55.6].any()  # land stays land
    assert c.valid[np.ix_(c.lat < 55.5, (c.lon > -8.5) & (c.lon < -3.5))].all()


def test_constituent_is_chosen_by_name(files):
    for kind in ("tpxo-otis", "tpxo-atlas", "fes", "ellipse"):
        if kind == "ellipse":
            with pytest.raises(ReadError, match="s2"):
                read_currents(files[kind], "s2")
            continue
        c = read_currents(files[kind], "s2", bbox=(-8, -4, 54, 55))
        assert np.nanmax(c.ellipses().major) == pytest.approx(0.25 * np.sqrt(2.0), abs=2e-6)
        with pytest.raises(ReadError):
            read_currents(files[kind], "k1")


def test_detection_names_each_format_and_accepts_folders_or_files(files):
    assert detect_format(files["tpxo-otis"]).name == "tpxo-otis"  # the Model_ control file
    assert detect_format(files["tpxo-otis"].parent).name == "tpxo-otis"  # the DATA folder
    assert detect_format(files["tpxo-otis"].parent.parent).name == "tpxo-otis"  # the model folder
    assert detect_format(files["tpxo-atlas"]).name == "tpxo-atlas"
    assert detect_format(next(files["tpxo-atlas"].glob("u_m2_*.nc"))).name == "tpxo-atlas"
    assert detect_format(files["fes"]).name == "fes"
    assert detect_format(files["fes"] / "northward_velocity" / "m2.nc").name == "fes"
    assert detect_format(files["ellipse"]).name == "ellipse"
    assert detect_format(files["fes"], "fes").name == "fes"
    with pytest.raises(ReadError, match="not a recognised"):
        detect_format(files["fes"], "tpxo")
    with pytest.raises(ParameterError, match="unknown tide format"):
        detect_format(files["fes"], "got")


def test_bad_input_is_one_clear_error(tmp_path, files):
    with pytest.raises(ReadError, match="not found"):
        read_currents(tmp_path / "nope")
    junk = tmp_path / "junk.nc"
    junk.write_bytes(b"CDF\x01garbage")
    with pytest.raises(ReadError):
        read_currents(junk)
    with pytest.raises(ReadError, match="no longitude|no latitude"):
        read_currents(files["fes"], "m2", bbox=(100, 110, 10, 20))


def test_transports_become_velocities_with_the_model_depth(files, block_model):
    """TPXO holds transports: the same current must come back whatever the depth."""
    otis = read_currents(files["tpxo-otis"], "m2", bbox=(-8.5, -3.5, 53.5, 55.5))
    assert "transport" in otis.read_as and "depth" in otis.read_as
    fes = read_currents(files["fes"], "m2", bbox=(-8.5, -3.5, 53.5, 55.5))
    assert fes.read_as.startswith("velocity")
    j = np.argmin(np.abs(otis.lat - 54.0))
    i = np.argmin(np.abs(otis.lon + 7.5))  # depth there is 40 + 20·1.5 = 70 m
    assert otis.u[j, i] == pytest.approx(1.0, abs=1e-6)


def test_foreman_formula_by_hand():
    # a rectilinear current along 120° (north-west), 0.8 m/s, phase 30°
    th, g = np.radians(120.0), np.radians(30.0)
    e = ellipse(0.8 * np.cos(th) * np.exp(-1j * g), 0.8 * np.sin(th) * np.exp(-1j * g))
    got = (float(e.major[()]), float(e.minor[()]), float(e.inclination[()]))
    assert got == pytest.approx((0.8, 0.0, 120.0), abs=1e-9)
    assert float(e.phase[()]) == pytest.approx(30.0, abs=1e-9)


def test_readers_agree_with_pytmd(files, block_model, tmp_path):
    """pyTMD 3.0.9 (the reference reader) reads our synthetic files as the real products."""
    pytest.importorskip("pyTMD")
    import pyTMD.ellipse
    import pyTMD.io

    ctl = files["tpxo-otis"]
    grid, uv = ctl.parent / "grid_synth", ctl.parent / "UV_synth"
    du, _ = pyTMD.io.OTIS.open_otis_transport(uv)
    U, V, *_ = block_model.faces("m2")
    wet = np.abs(U) > 0
    assert np.allclose(np.asarray(du["m2"].values)[wet], U[wet], atol=1e-4)
    g = pyTMD.io.OTIS.open_otis_grid(grid)
    assert np.allclose(g["bathymetry"].values, np.maximum(block_model.depth, 0))
    atlas_u = next(files["tpxo-atlas"].glob("u_m2_*.nc"))
    da = pyTMD.io.ATLAS.open_atlas_dataset(atlas_u, group="u")
    assert np.allclose(np.asarray(da["m2"].values)[wet] * 1e-4, U[wet], atol=1e-4)
    # pyTMD drops FES values whose phase is exactly 0, as the blocks' u is: use the channel case
    _, channel = syn.channel_case()
    fes_dir = syn.write_fes(channel, tmp_path / "fes_channel")
    df = pyTMD.io.FES.open_fes_netcdf(fes_dir / "eastward_velocity" / "m2.nc", group="u")
    ours = read_currents(fes_dir, "m2")
    their = np.asarray(df["m2"].values) * 0.01  # cm/s
    order = np.argsort((df["x"].values + 180) % 360 - 180)
    assert np.allclose(np.nan_to_num(their[:, order]), ours.u, atol=1e-6)
    rng = np.random.default_rng(3)
    zu, zv = rng.normal(size=(2, 50)) + 1j * rng.normal(size=(2, 50))
    mine, ref = ellipse(zu, zv), pyTMD.ellipse.ellipse(zu, zv)
    for a, b in zip((mine.major, mine.minor, mine.inclination, mine.phase), ref):
        assert np.allclose(a, b, atol=1e-9)
