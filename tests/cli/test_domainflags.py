"""``--domain``, ``--tag-field``, ``--open-tags`` (meshviz.cli.domainflags): parsed and checked
before anything is loaded, and the bathymetry read over the domain's extent widened by one of
its cells (the extent's own nodes stop short of it)."""

from __future__ import annotations

import argparse
from types import SimpleNamespace

import numpy as np
import pytest

from meshviz.cli.domainflags import bathymetry_for, check, dry_nodes, tag_list
from meshviz.core.errors import ParameterError
from meshviz.core.inputs.bathymetry import Bathymetry


def test_tag_lists():
    assert tag_list("100, 101,102") == [100, 101, 102] and tag_list("7.0") == [7]
    for bad in ("0", "-1", "1.5", "x", " , "):
        with pytest.raises(argparse.ArgumentTypeError):
            tag_list(bad)


def _args(**kw):
    return SimpleNamespace(**{"domain": None, "tag_field": None, "open_tags": None, "domain_snap": None, "bbox": None,
                              **kw})


def test_the_companion_flags_are_checked_first(tmp_path):
    for companion in ({"tag_field": "PhysID"}, {"open_tags": [100]}, {"domain_snap": 2.0}):
        with pytest.raises(ParameterError, match="--tag-field, --open-tags and --domain-snap go with --domain FILE"):
            check(_args(**companion), None)
    assert check(_args(), None) is None
    with pytest.raises(ParameterError, match="cannot be combined"):
        check(_args(domain="d.shp"), "coast.shp")
    with pytest.raises(ParameterError, match="--open-tags needs --tag-field"):
        check(_args(domain="d.shp", open_tags=[100]), None)


def test_the_bathymetry_is_read_over_the_domain_and_one_cell_more():
    asked = []
    grid = Bathymetry(np.arange(-10.0, 0.01, 0.25), np.arange(50.0, 60.01, 0.25),
                      -np.ones((41, 41)), "g", "elevation")

    def load(bbox):
        asked.append(bbox)
        w, e, s, n = bbox
        i = (grid.lon >= w) & (grid.lon <= e)
        j = (grid.lat >= s) & (grid.lat <= n)
        return Bathymetry(grid.lon[i], grid.lat[j], grid.elevation[np.ix_(j, i)], "g", "elevation")

    class Domain:
        bbox = (-8.1, -4.9, 52.1, 55.9)
        covered = []

        def check_covered(self, bathy):
            self.covered.append(bathy.bbox)

    dom = Domain()
    bathy = bathymetry_for(dom, _args(), load)
    assert asked[0] == dom.bbox
    w, e, s, n = asked[1]
    assert w == pytest.approx(-8.1 - 0.2525) and e == pytest.approx(-4.9 + 0.2525)
    assert s == pytest.approx(52.1 - 0.2525) and n == pytest.approx(55.9 + 0.2525)
    # the grid read now covers the domain, and that is what was checked
    assert bathy.bbox[0] <= -8.1 and bathy.bbox[1] >= -4.9 and bathy.bbox[2] <= 52.1 and bathy.bbox[3] >= 55.9
    assert dom.covered == [bathy.bbox]
    # with --bbox, that and nothing else
    asked.clear()
    bathymetry_for(dom, _args(bbox=(-9.0, -4.0, 51.0, 57.0)), load)
    assert asked == [(-9.0, -4.0, 51.0, 57.0)]


def test_dry_nodes_are_counted_bilinearly():
    lon, lat = np.array([0.0, 1.0]), np.array([0.0, 1.0])
    b = Bathymetry(lon, lat, np.array([[-10.0, 10.0], [-10.0, 10.0]]), "g", "elevation")
    # the elevation crosses 0 at lon 0.5: west of it sea, from it land
    pts = np.array([[0.25, 0.5], [0.49, 0.1], [0.5, 0.5], [0.9, 0.9], [5.0, 5.0]])
    assert dry_nodes(b, pts) == 3  # 0.5 (exactly 0 m), 0.9, and the point off the grid
