"""The summary ``meshviz mesh`` prints (meshviz.cli.summary), from a report written by hand:
each figure in its stated unit (shares as per cent, metres as km where the line says km), in
the stated order (east–west × north–south)."""

from __future__ import annotations

import io

import pytest

from meshviz.cli.summary import print_summary, spacing_text


@pytest.mark.parametrize("dx, dy, text", [(200.0, 500.0, "200 × 500 m"), (1999.0, 150.0, "1999 × 150 m"),
                                          (5100.0, 9300.0, "5.1 × 9.3 km"), (9300.0, 1500.0, "9.3 × 1.5 km")])
def test_spacing_is_east_west_by_north_south(dx, dy, text):
    assert spacing_text(dx, dy) == text


def report():
    """The smallest report print_summary reads, with figures whose units show."""
    return {
        "preset": "coarse",
        "counts": {"vertices": 29_421, "elements": 55_548, "edges": 84_994, "boundary_edges": 3_300,
                   "boundary_edges_coast": 3_000, "boundary_edges_open": 300, "islands_kept": 12,
                   "islands_dropped": 3, "water_bodies_dropped": 1, "predicted_elements": 56_000,
                   "uniform_grid_h_km": 6.0, "uniform_grid_squares": 70_000, "sea_area_km2": 2_520_000.4},
        "gauges": {"paper": {"beta": {"mean": 0.8541, "min": 0.0123, "below_0.5": 611},
                             "gamma": {"mean": 0.8536}, "edges_in_unit_band": 0.9512}},
        "table1": {"comparable": False, "not_comparable_because": ["a test"]},
        "input": {"crs": "WGS 84 / UTM zone 30N", "crs_epsg": 32630, "bathymetry": "/x/etopo.nc",
                  "sources": [{"path": "/x/etopo.nc", "spacing_m": [5100.0, 9300.0], "epsg": 4326,
                               "crs": "WGS 84 (lon/lat)", "sea_area_km2": 2_518_000.0},
                              {"path": "/y/survey.nc", "spacing_m": [200.0, 500.0], "epsg": 32629,
                               "crs": "WGS 84 / UTM zone 29N", "sea_area_km2": 2_000.4}]},
        "anisotropy": [{"name": "hebridean-slope", "mesh": {"count": 40, "h_perp_min_km": 2.204, "r_p99": 10.21},
                        "metric": {"count": 90, "h_perp_min_km": 1.9, "r_p99": 10.0}}],
        "hydrostatic": {"share_le_s": 0.9123, "share_le_2s": 0.995, "hc_max": 0.72, "s": 0.3,
                        "rx0_max": 0.65, "rx0_p99": 0.2},
        "cfl": {"dt_max_s": 12.34, "element": {"index": 4321, "lon": -9.5, "lat": 57.25,
                                               "shortest_edge_m": 2345.0, "depth_m": 2400.0,
                                               "anisotropy": 8.7},
                "p1_s": 20.0, "p5_s": 30.0, "near_limit_share": 0.0123, "near_limit_factor": 1.2,
                "at_dt": {"dt_s": 15.0, "over_1_share": 0.0045, "over_1_count": 250, "courant_max": 1.2156,
                          "over_1_regions": {"count": 3, "largest": [{"elements": 200, "lon": -9.5, "lat": 57.2}]}}},
        "boundary": {"max_deviation": 0.249, "hausdorff": 0.25,
                     "coast_fit": {"merged": 26, "slid": 1_141, "shifted": 88, "off_isobath": 88,
                                   "off_isobath_max_m": 1951.2}},
        "passes": [1, 2, 3, 4],
        "timings": {"total": 11.06},
        "files": {"nc": "mesh.nc", "msh": "mesh.msh"},
    }


def test_every_line_in_its_unit():
    out = io.StringIO()
    print_summary(report(), out)
    text = out.getvalue()
    lines = {ln.split()[0]: ln for ln in text.splitlines()[1:]}
    assert "preset coarse; not Table 1's run: a test; WGS 84 / UTM zone 30N, EPSG:32630" in text
    assert lines["vertices"].split()[1] == "29,421"
    assert "95.1 % of edges in [1/√2, √2]" in lines["quality"] and "611 elements with β < 0.5" in lines["quality"]
    assert "hebridean-slope 2.2 / 10.2 (1.9 / 10.0)" in lines["slope"]
    assert "HC ≤ s in 91.2 % of elements, ≤ 2s in 99.5 %; worst HC/s 2.40" in lines["eq."]
    t = lines["time"]
    assert "Δt ≤ 12.3 s" in t and "(edge 2.35 km, D 2400 m, r 8.7)" in t and "9.50°W 57.25°N" in t
    assert "1.23 % of elements within 1.2 × Δt" in t
    assert "15 s: 0.45 % of elements (250) have Courant > 1 (max 1.22) in 3 regions" in lines["at"]
    assert "etopo.nc 5.1 × 9.3 km: 2,518,000 km²; survey.nc 200 × 500 m in WGS 84 / UTM zone 29N: 2,000 km²" \
        in lines["sources"]
    assert lines["sea"].split()[2] == "2,520,000"
    assert lines["coastline"].endswith("max deviation 0.249 × h (bound 0.25); 26 coast vertices merged, "
                                       "1,141 slid along the isobath, 88 moved off it within the bound (up to 1951 m)")
    assert lines["files"].endswith("mesh.nc, mesh.msh")


def test_vertices_off_the_isobath_that_no_shift_moved_are_said_apart():
    """Moves back onto the isobath refused (the coast fit's), beside the shifts: the count and
    distance are printed on their own, not folded into the shifts'."""
    r = report()
    r["boundary"]["coast_fit"] = {"merged": 2, "shifted": 3, "off_isobath": 5, "off_isobath_max_m": 812.4}
    out = io.StringIO()
    print_summary(r, out)
    line = next(ln for ln in out.getvalue().splitlines() if ln.split()[:1] == ["coastline"])
    assert line.endswith("2 coast vertices merged, 3 moved off it within the bound; "
                         "5 vertices off the isobath, up to 812 m")


def test_the_patches_meshed_again_are_said_on_the_passes_line():
    r = report()
    r["timings"]["mesh"] = {"optimise": 5.72}
    r["optimised"] = {"flips": 1_200, "moves": 3_000, "length_moves": 400, "collapses": 30, "splits": 12,
                      "rework": {"patches": 3, "kept": 2, "coast_free": 1, "worst_before": [0.0, 0.2916],
                                 "worst_after": [0.5022, 0.3376]}}
    out = io.StringIO()
    print_summary(r, out)
    line = next(ln for ln in out.getvalue().splitlines() if ln.split()[:1] == ["passes"])
    assert line.endswith("then 1,200 flips, 3,400 moves, 30 collapses and 12 splits in the integrated metric, "
                         "3 patches around elements below β 0.3 meshed again (2 kept, the coast moved in 1: "
                         "their worst β 0.00 → 0.34) (5.7 s)")
    r["optimised"]["rework"] = {"patches": 1, "kept": 0, "coast_free": 0, "worst_before": [], "worst_after": []}
    out = io.StringIO()
    print_summary(r, out)
    assert "1 patch around elements below β 0.3 meshed again, none kept (5.7 s)" in out.getvalue()
    # a second round's patch replaced what the first made: the worst left is said, and the refusals
    r["optimised"]["rework"] = {"patches": 4, "kept": 3, "coast_free": 0, "worst_before": [0.0, 0.12, 0.25],
                                "worst_after": [0.25, 0.31, 0.41], "worst_made": 0.31, "refused_anisotropy": 2}
    out = io.StringIO()
    print_summary(r, out)
    assert ("4 patches around elements below β 0.3 meshed again (3 kept, 2 tries refused for the slope's "
            "anisotropy: their worst β 0.00 → 0.31) (5.7 s)") in out.getvalue()
