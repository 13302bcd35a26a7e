"""“Mesh this view” (meshviz.core.region) on the synthetic sea: the region is meshed in the full
map's CRS and grid spacing, inside its box (vertices checked in lon/lat by pyproj), its cut
sides open; a view off the map is refused; the region's predicted count is a part of the whole."""

from __future__ import annotations

import dataclasses

import numpy as np
import pyproj
import pytest

from meshviz.core.errors import ParameterError
from meshviz.core.mesh import OPEN
from meshviz.core.params import COARSE
from meshviz.core.pipeline import prepare
from meshviz.core.progress import drain
from meshviz.core.region import iter_region_run, region_density, region_params, view_region

PARAMS = dataclasses.replace(COARSE, metric=dataclasses.replace(
    COARSE.metric, h_min=8000.0, h_star=8000.0, h_max=20000.0))
BOX = (-8.0, -6.0, 54.5, 56.0)  # W E S N: open ocean and slope, away from the island


@pytest.fixture(scope="module")
def prepared(synthetic_bathymetry):
    return prepare(synthetic_bathymetry, PARAMS)


def test_the_region_is_meshed_inside_its_box_in_the_maps_crs(prepared):
    r = drain(iter_region_run(prepared, PARAMS, BOX))
    assert r.mesh.crs.equals(prepared.projector.crs)
    lon, lat = pyproj.Transformer.from_crs(r.mesh.crs, 4326, always_xy=True).transform(*r.mesh.points.T)
    tol = 1e-5  # degrees: the boundary's vertices on the box, to the projection's round trip
    assert lon.min() >= BOX[0] - tol and lon.max() <= BOX[1] + tol
    assert lat.min() >= BOX[2] - tol and lat.max() <= BOX[3] + tol
    # every side is a cut through the sea: the whole boundary is open
    assert (r.mesh.boundary_tags == OPEN).all()
    p = region_params(prepared, PARAMS)
    assert p.domain.grid_spacing == prepared.grid.dx and pyproj.CRS(p.domain.crs).equals(prepared.projector.crs)
    r.mesh.validate()


def test_a_view_is_clipped_to_the_map_and_refused_off_it(prepared):
    g = prepared.grid
    inside = (g.x[5], g.x[20], g.y[5], g.y[20])
    w, e, s, n = view_region(prepared, inside)
    bw, be, bs, bn = prepared.bathymetry.bbox
    assert bw <= w < e <= be and bs <= s < n <= bn
    huge = (g.x[0] - 1e6, g.x[-1] + 1e6, g.y[0] - 1e6, g.y[-1] + 1e6)
    assert view_region(prepared, huge) == pytest.approx(prepared.bathymetry.bbox)
    with pytest.raises(ParameterError, match="does not overlap"):
        view_region(prepared, (g.x[-1] + 1e6, g.x[-1] + 2e6, g.y[0], g.y[-1]))


def test_the_regions_prediction_is_a_part_of_the_whole(prepared):
    metric = prepared.metric(PARAMS.metric)
    whole = metric.density(prepared.sea_mask)
    part = region_density(prepared, metric, BOX)
    west = region_density(prepared, metric, (-9.0, -7.0, 54.0, 57.0))
    east = region_density(prepared, metric, (-7.0 + 1e-9, -4.0, 54.0, 57.0))
    assert 0 < part < whole
    # the two halves cover the sea; a lon/lat box's projected bbox reaches beyond it, so they
    # overlap a little
    assert whole <= west + east <= 1.2 * whole
    assert region_density(prepared, metric, prepared.bathymetry.bbox) == pytest.approx(whole, rel=1e-9)
    assert np.isfinite(part)
