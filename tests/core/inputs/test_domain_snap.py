"""A GIS's domain file as it comes (issue 27): line ends that nearly meet are joined within
--domain-snap (one warning listing where), wider gaps refused naming them, crossings named as
crossings; a domain whose ring is all open is one closed open string in every format.

The files are written by the tests; the gaps are made by hand (their widths known), and the
written meshes are read back by ``meshviz info`` and, for fort.14, by the node numbers in the
file itself.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import shapely

from meshviz.cli import main
from meshviz.core.errors import MeshvizWarning, ReadError
from tests.conftest import write_lonlat_grid

pyogrio = pytest.importorskip("pyogrio")

W, E, S, N = -7.5, -5.5, 56.0, 57.5
KM_PER_DEG = 111.32


def _write(path, geoms, tags):
    geoms = np.asarray(geoms, dtype=object)
    kind = "Polygon" if isinstance(geoms[0], shapely.Polygon) else "LineString"
    pyogrio.raw.write(str(path), shapely.to_wkb(geoms), field_data=[np.asarray(tags, np.int32)],
                      fields=["PhysID"], crs="EPSG:4326", driver="GPKG", geometry_type=kind)
    return path


def _box_lines(gap_deg: float = 0.0):
    """The box as four lines, coast (1) south and east, open (100) north and west; the north
    line stops ``gap_deg``° of longitude short of the east line, the west line starts
    ``gap_deg``° of latitude above the north-west corner."""
    return [shapely.LineString([(W, S), (E, S)]), shapely.LineString([(E, S), (E, N)]),
            shapely.LineString([(E - gap_deg, N), (W, N)]),
            shapely.LineString([(W, N + gap_deg), (W, S)])], [1, 1, 100, 100]


def _load(path, **kw):
    from meshviz.core.inputs.domainfile import load_domain

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshvizWarning)
        d = load_domain(path, tag_field="PhysID", open_tags=[100], **kw)
    return d, [str(w.message) for w in caught if issubclass(w.category, MeshvizWarning)]


def test_ends_within_the_snap_are_joined_with_one_warning(tmp_path):
    """Two gaps of 0.003° (190 m east-west at 57.5°N, 334 m north-south): joined within 1 km;
    the loop is the box, its tags as drawn; the warning lists both places and widths."""
    lines, tags = _box_lines(0.003)
    d, said = _load(_write(tmp_path / "d.gpkg", lines, tags), snap_km=1.0)
    ew = 0.003 * KM_PER_DEG * math.cos(math.radians(N))
    ns = 0.003 * KM_PER_DEG
    assert sorted(km for _, km in d.joins) == pytest.approx(sorted([ew, ns]), rel=1e-3)
    assert len(said) == 1 and "2 gap(s) between line ends joined (within --domain-snap 1 km)" in said[0]
    for km in (ew, ns):
        assert f"{km:.3g} km at" in said[0]
    ring = shapely.Polygon(d.exterior)
    assert ring.is_valid and ring.area == pytest.approx((E - W) * (N - S), rel=1e-3)
    assert set(d.exterior_tags.tolist()) == {1, 100}


def test_the_default_snap_is_one_grid_cell(tmp_path):
    from meshviz.core.inputs.domainfile import default_snap_km

    lines, tags = _box_lines(0.003)
    cell = (1 / 12, 1 / 12)
    d, said = _load(_write(tmp_path / "d.gpkg", lines, tags), cell=cell)
    assert len(d.joins) == 2
    assert default_snap_km(cell, 56.75) == pytest.approx(KM_PER_DEG / 12, rel=1e-9)  # N-S is larger


def test_wider_gaps_are_refused_naming_them(tmp_path):
    lines, tags = _box_lines(0.1)  # 6.0 km and 11.1 km
    path = _write(tmp_path / "d.gpkg", lines, tags)
    with pytest.raises(ReadError, match=r"2 gap\(s\) wider than --domain-snap 1 km: 5\.98 km "
                                        r"between -5\.50000°E 57\.50000°N and -5\.60000°E 57\.50000°N; "
                                        r"11\.1 km between .*; give a wider --domain-snap or fix"):
        _load(path, snap_km=1.0)
    d, _ = _load(path, snap_km=12.0)  # the flag that fixes it
    assert len(d.joins) == 2
    with pytest.raises(ReadError, match="wider than --domain-snap 0 km"):
        _load(_write(tmp_path / "e.gpkg", *_box_lines(0.003)))  # no snap, no bathymetry: exact


def test_crossings_are_named_as_crossings(tmp_path):
    """Lines that cross, and a polygon that crosses itself: the crossing point, not a line end
    or an outer loop."""
    a, b, c, d = (W, S), (E, S), (E, N), (W, N)
    bowtie = [shapely.LineString([a, b, d]), shapely.LineString([d, c, a])]
    with pytest.raises(ReadError, match=r"the domain's lines cross at -6\.50000°E 56\.75000°N: a "
                                        r"boundary cannot cross itself"):
        _load(_write(tmp_path / "l.gpkg", bowtie, [1, 1]))
    with pytest.raises(ReadError, match=r"the polygon of feature 1 crosses itself at -6\.50000°E "
                                        r"56\.75000°N"):
        _load(_write(tmp_path / "p.gpkg", [shapely.Polygon([a, b, d, c])], [1]))


def test_crossing_coastline_lines_are_named_as_a_crossing(tmp_path):
    from meshviz.core.inputs.bathymetry import Bathymetry
    from meshviz.core.inputs.coastline import land_from_lines

    lon, lat = np.arange(-8.0, -4.0 + 1e-9, 1 / 12), np.arange(55.0, 58.0 + 1e-9, 1 / 12)
    bathy = Bathymetry(lon, lat, -np.ones((lat.size, lon.size)), "g", "elevation")
    x = [shapely.LineString([(-7.5, 56.0), (-6.5, 57.0)]), shapely.LineString([(-7.5, 57.0), (-6.5, 56.0)])]
    with pytest.raises(ReadError, match=r"coastline lines cross or overlap at -7\.0000°E 56\.5000°N"):
        land_from_lines(x, (-8.0, -4.0, 55.0, 58.0), bathy, "c.geojson")


def _grid(path):
    lon = np.arange(-8.0, -5.0 + 1e-9, 1 / 12)
    lat = np.arange(55.5, 58.0 + 1e-9, 1 / 12)
    return write_lonlat_grid(path, lon, lat, -80.0 * np.ones((lat.size, lon.size)))


def test_an_all_open_ring_is_one_closed_open_string_in_every_format(tmp_path, capsys):
    """A one-polygon domain, all of it open sea: fort.14 and hgrid.gr3 repeat the first node
    of their one open string, mesh.2dm closes it, and meshviz info counts every boundary edge
    in it, in every format, the same as mesh.nc's boundary."""
    grid = _grid(tmp_path / "g.nc")
    dom = _write(tmp_path / "d.gpkg", [shapely.box(W, S, E, N)], [100])
    out = tmp_path / "o"
    assert main(["mesh", "--bathymetry", str(grid), "--domain", str(dom), "--tag-field", "PhysID",
                 "--open-tags", "100", "--h-min", "10", "--h-max", "40", "--h-star", "10", "--quiet",
                 "--format", "nc,fort14,gr3,2dm", "--out", str(out)]) == 0
    capsys.readouterr()
    lines = (out / "fort.14").read_text().splitlines()
    ne, np_ = (int(v) for v in lines[1].split()[:2])
    rest = lines[2 + np_ + ne:]
    assert int(rest[0].split()[0]) == 1  # one open boundary
    count = int(rest[2].split()[0])
    ids = [int(v.split()[0]) for v in rest[3:3 + count]]
    assert ids[0] == ids[-1] and len(set(ids)) == count - 1  # closed: the first node again
    assert int(rest[3 + count].split()[0]) == 0  # no land boundary
    boundary = None
    for name in ("mesh.nc", "fort.14", "hgrid.gr3", "hgrid.ll", "mesh.2dm"):
        assert main(["info", "--json", str(out / name)]) == 0
        import json

        info = json.loads(capsys.readouterr().out)
        boundary = boundary or info["n_boundary_edges"]
        assert info["n_boundary_edges"] == boundary == count - 1, name
        assert info["tag_counts"].get("open") == boundary and not info["tag_counts"].get("coast"), name
