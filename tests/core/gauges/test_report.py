"""report.json (meshviz.core.gauges.report): plain JSON values only, Table 1's comparison by
hand, the open segments summed by hand; and, on a small run written by ``meshviz mesh``, the
report's figures in their keys' units against the files (pyproj's geodesic areas of the
written triangles, the written counts)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import netCDF4
import numpy as np
import pyproj
import pytest

from meshviz.cli import main
from meshviz.core.gauges.report import ReportContext, matching_preset, open_segments, plain, table1_comparison
from meshviz.core.params import COARSE, FINE, TABLE1


def test_plain_values_only():
    out = plain({"a": np.float32(1.5), "b": np.int64(3), "c": np.array([1.0, np.nan]), 4: (np.inf, True),
                 "p": Path("/x/y"), "n": None, "t": np.bool_(False)})
    assert out == {"a": 1.5, "b": 3, "c": [1.0, None], "4": [None, True], "p": "/x/y", "n": None, "t": False}
    json.dumps(out, allow_nan=False)
    assert type(out["b"]) is int and type(out["t"]) is bool


def test_table_1_beside_ours_by_hand():
    counts = {"vertices": 29_000, "elements": 55_000, "edges": 84_000}
    gauges = {"paper": {"beta": {"mean": 0.85}, "gamma": {"mean": 0.86}}}
    t = table1_comparison("coarse", counts, gauges, COARSE)
    paper = TABLE1["coarse"]
    for key, ours in (("vertices", 29_000), ("beta", 0.85), ("gamma", 0.86)):
        assert t["rows"][key]["rel_diff"] == pytest.approx((ours - paper[key]) / paper[key])
    assert t["comparable"] and t["not_comparable_because"] == []
    t = table1_comparison("fine", counts, gauges, COARSE,
                          ReportContext(requested_bbox=(-8.0, -4.0, 55.0, 58.0), coastline="gshhg"))
    assert not t["comparable"] and t["not_comparable_because"] == [
        "parameters differ from the preset", "a sub-region (--bbox) was meshed", "the coastline comes from a file"]
    assert table1_comparison(None, counts, gauges, COARSE) is None
    assert matching_preset(FINE) == "fine" and matching_preset(COARSE) == "coarse"
    import dataclasses

    assert matching_preset(dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, s=0.2))) is None


def test_open_segments_are_summed_per_label_in_string_order():
    rows = [{"kind": "open", "label": 13, "segment": "open-east", "nodes": 5, "length_km": 10.0},
            {"kind": "coast", "label": 1, "segment": "coast", "nodes": 40, "length_km": 100.0},
            {"kind": "open", "label": 11, "segment": "open-west", "nodes": 7, "length_km": 12.5},
            {"kind": "open", "label": 13, "segment": "open-east", "nodes": 3, "length_km": 4.5}]
    assert open_segments(rows) == [
        {"name": "open-east", "label": 13, "strings": 2, "nodes": 8, "length_km": 14.5},
        {"name": "open-west", "label": 11, "strings": 1, "nodes": 7, "length_km": 12.5}]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "out"
    assert main(["mesh", "--bbox", "-8", "-4", "55", "58", "--max-passes", "2", "--quiet",
                 "--format", "nc", "--out", str(out)]) == 0
    return out, json.loads((out / "report.json").read_text(encoding="utf-8"))


def test_the_reports_figures_against_the_written_mesh(small):
    out, r = small
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        lon, lat = ds["mesh_node_lon"][:].astype(float), ds["mesh_node_lat"][:].astype(float)
        tri = ds["mesh_face_nodes"][:].astype(np.int64)
        b = ds["mesh_boundary_nodes"][:]
    c = r["counts"]
    assert (c["vertices"], c["elements"], c["boundary_edges"]) == (len(lon), len(tri), len(b))
    e = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    assert c["edges"] == len(np.unique(e, axis=0))
    # the sea's area in km², against the written triangles' geodesic areas (the coast fitted
    # within the Hausdorff bound: within 1 %)
    geod = pyproj.Geod(ellps="WGS84")
    area = sum(abs(geod.polygon_area_perimeter(lon[t], lat[t])[0]) for t in tri) / 1e6
    assert c["sea_area_km2"] == pytest.approx(area, rel=0.01)
    h_km = r["parameters"]["metric"]["h_min"] / 1e3
    assert c["uniform_grid_h_km"] == h_km and c["uniform_grid_squares"] == round(c["sea_area_km2"] / h_km**2)
    # the report's parameters in metres: the coarse preset's
    assert r["parameters"]["metric"]["h_star"] == COARSE.metric.h_star
    assert r["files"] == {"nc": str(out / "mesh.nc"), "report": str(out / "report.json")}
    json.dumps(r, allow_nan=False)  # strict JSON
    assert all(math.isfinite(v) for v in (c["sea_area_km2"], r["gauges"]["paper"]["beta"]["mean"]))


def test_the_written_sizes_are_the_metrics_eq_3_to_7(small):
    """mesh.nc's h_par is eq. 3 of its own depth, clipped (eq. 6); h_perp lies between h_par / cap
    and h_par (eqs 5, 7 and the cap), and is shorter where the sea floor slopes."""
    out, r = small
    m = r["parameters"]["metric"]
    with netCDF4.Dataset(out / "mesh.nc") as ds:
        depth = ds["mesh_node_depth"][:].astype(float)
        h_par, h_perp = ds["mesh_node_h_par"][:].astype(float), ds["mesh_node_h_perp"][:].astype(float)
    want = np.clip(m["h_star"] * np.sqrt(np.maximum(depth, 0) / m["D_star"]), m["h_min"], m["h_max"])
    np.testing.assert_allclose(h_par, want, rtol=1e-5)  # float32 in the file
    assert (h_perp <= h_par * (1 + 1e-6)).all() and (h_perp >= h_par / m["max_anisotropy"] * (1 - 1e-6)).all()
    assert (h_perp < 0.9 * h_par).sum() > 10
