"""Vector files (meshviz.core.inputs.vectorfile) read with pyogrio and checked against pyproj:
a file in another CRS comes back in lon/lat, a region filters features, a field is returned per
feature or refused listing the fields, geometries across the antimeridian are shifted next to
the region."""

from __future__ import annotations

import numpy as np
import pyproj
import pytest
import shapely

from meshviz.core.errors import ReadError
from meshviz.core.inputs.vectorfile import check_vector_path, read_vector

pyogrio = pytest.importorskip("pyogrio")


def _write(path, geoms, crs="EPSG:4326", tags=None, driver="GPKG"):
    geoms = np.asarray(geoms, dtype=object)
    kind = {"Polygon": "Polygon", "LineString": "LineString"}[geoms[0].geom_type]
    fields, data = ([], []) if tags is None else (["tag"], [np.asarray(tags, np.int32)])
    pyogrio.raw.write(str(path), shapely.to_wkb(geoms), field_data=data, fields=fields, crs=crs,
                      driver=driver, geometry_type=kind)
    return path


def test_another_crs_comes_back_in_lonlat(tmp_path):
    lonlat = np.array([(-7.0, 56.0), (-6.5, 56.2), (-6.0, 56.1)])
    to_m = pyproj.Transformer.from_crs(4326, 27700, always_xy=True)  # British National Grid
    xy = np.column_stack(to_m.transform(*lonlat.T))
    data = read_vector(_write(tmp_path / "bng.gpkg", [shapely.LineString(xy)], crs="EPSG:27700"))
    np.testing.assert_allclose(shapely.get_coordinates(data.geoms[0]), lonlat, atol=1e-9)


def test_a_region_keeps_the_features_there_and_fields_come_per_feature(tmp_path):
    near = shapely.box(-7.0, 56.0, -6.0, 57.0)
    far = shapely.box(20.0, 40.0, 21.0, 41.0)
    path = _write(tmp_path / "two.gpkg", [near, far], tags=[100, 1])
    data = read_vector(path, (-8.0, -5.0, 55.0, 58.0), field="tag")
    assert len(data.geoms) == 1 and shapely.equals(data.geoms[0], near)
    assert list(data.values) == [100] and data.fields == ("tag",)
    assert len(read_vector(path).geoms) == 2
    with pytest.raises(ReadError, match=r"no attribute field 'PhysID' \(fields: tag\)"):
        read_vector(path, field="PhysID")


def test_a_feature_across_the_antimeridian_is_shifted_next_to_the_region(tmp_path):
    west_of_it = shapely.box(-179.0, 50.0, -178.0, 51.0)  # 181°–182°E
    path = _write(tmp_path / "am.gpkg", [west_of_it])
    data = read_vector(path, (175.0, 185.0, 48.0, 53.0))
    np.testing.assert_allclose(shapely.bounds(data.geoms[0]), [181.0, 50.0, 182.0, 51.0])


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(ReadError, match="domain file not found"):
        check_vector_path(tmp_path / "none.shp", "domain")
    bad = tmp_path / "bad.geojson"
    bad.write_text("{ not json")
    with pytest.raises(ReadError, match="not a readable vector file"):
        read_vector(bad)
