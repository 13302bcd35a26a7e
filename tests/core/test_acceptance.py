"""Table 1's coarse mesh judged from outside: the coast's Hausdorff bound and the slope's
anisotropy measured with code written apart from meshviz (tests/independent.py), on the files
``meshviz mesh --preset coarse`` wrote and on the same run in process.

Acceptance is two-sided: the slope's anisotropy must be neither lost (elements as thin and as
elongated as the metric asks) nor exceeded (no slivers thinner or longer than the metric asks
anywhere in the region), and β may not rise by making slivers.
"""

from __future__ import annotations

import numpy as np
import pyproj
import pytest
from scipy.interpolate import RegularGridInterpolator

from meshviz.core.gauges.anisotropy import REGIONS
from meshviz.core.params import COARSE
from tests.independent import coast_deviation, moved_off_hausdorff, read_ugrid, true_element_sizes

#: The paper (section 4): h⊥ "about 3 km at the shelf break", r "about 10" at most.
R_OVER = 1.2    # region r p99 at most 1.2 × the metric's own r p99
#: No element thinner than 0.8 × the metric's h⊥ min of its region, but for MMG2D's single
#: slivers: over last-bit changes of the metric (benchmarks/spread.py, docs/testing.md) MMG2D's
#: own mesh has up to 2 such elements in a region, the thinnest at 0.49 × (Anton Dohrn, Biscay).
#: The flips and moves may make none (held against the same MMG2D mesh).
H_UNDER = 0.8
H_SLIVERS = 2
H_FLOOR = 0.4


@pytest.fixture(scope="module")
def coarse_file(coarse_job):
    return read_ugrid(coarse_job[0] / "mesh.nc")


def rings_of(domain):
    return [r.xy for r in domain.rings]


def test_coarse_coast_is_within_the_hausdorff_bound(coarse_file, coarse_job, coarse_prepared):
    """Every coast edge of the written mesh spans the isobath within 0.25 × its length, measured
    with shapely against the sea's 0 m rings; the report's figure is that measure. Every coast
    vertex lies on the isobath but those moved off it to mend a sliver (coastshift), and where
    one was, the coast beside it is within the bound by a second measure too: shapely's
    Hausdorff distance between the two coast edges and the isobath they replace."""
    m = coarse_file
    rings = rings_of(coarse_prepared.domain(COARSE.metric))
    dev, off = coast_deviation(m["points"], m["boundary"], m["tags"], rings)
    assert dev.max() <= COARSE.mesher.hausdorff * (1 + 1e-9)
    assert dev.max() > 0.5 * COARSE.mesher.hausdorff  # the bound is worked to, not idle
    report = coarse_job[2]["boundary"]
    fit = report["coast_fit"]
    coast_vertices = len(np.unique(m["boundary"][m["tags"] == 1]))
    assert off == fit["off_isobath"] == fit["shifted"]  # the moving coast is otherwise put back
    assert 0 < off < 0.02 * coast_vertices  # measured: 22 of 3 131 on this machine
    moved = moved_off_hausdorff(m["points"], m["boundary"], m["tags"], rings)
    assert len(moved) == off and moved.max() <= COARSE.mesher.hausdorff * (1 + 1e-9)
    assert report["within_bound"] is True
    assert report["max_deviation"] == pytest.approx(dev.max(), rel=1e-6)


def slope_table(lonlat, triangles, asset, metric, regions=REGIONS, depth=None, centre=None):
    """Per region: (elements' true h⊥ (m), r) on its slope, and the metric's grid values
    (h⊥, r) there; elements by centroid lon/lat (the mean of the vertices' unless ``centre``
    (m, 2) is given) and the bathymetry's depth at it (bilinear in lon/lat, from the asset
    itself, unless ``depth`` (m,) is given)."""
    h_long, h_short = true_element_sizes(lonlat, triangles)
    c = lonlat[triangles].mean(axis=1) if centre is None else centre
    if depth is None:
        depth = -RegularGridInterpolator((asset.lat, asset.lon), asset.elevation)(c[:, ::-1])
    g = metric.grid
    glon, glat = g.lonlat
    on = metric.on_grid
    out = {}
    for reg in regions:
        w, e, s, n = reg.bbox
        lo, hi = reg.depth
        sel = (c[:, 0] >= w) & (c[:, 0] <= e) & (c[:, 1] >= s) & (c[:, 1] <= n) & (depth >= lo) & (depth < hi)
        gs = (glon >= w) & (glon <= e) & (glat >= s) & (glat <= n) & (g.depth >= lo) & (g.depth < hi)
        out[reg.name] = {"h": h_short[sel], "r": h_long[sel] / h_short[sel],
                         "metric_h": on.h_perp[gs], "metric_r": on.anisotropy[gs]}
    return out


#: Regions with enough slope elements on coarse for a p99 and a minimum to mean something
#: (the seamount alone has 16–25: docs/reproducing-table1.md, "The seamount itself is not
#: resolved on coarse").
MEASURED = [r.name for r in REGIONS if r.name != "anton-dohrn-seamount"]


@pytest.fixture(scope="module")
def file_table(coarse_file, asset, coarse_prepared):
    return slope_table(coarse_file["lonlat"], coarse_file["triangles"], asset,
                       coarse_prepared.metric(COARSE.metric))


@pytest.mark.parametrize("name", MEASURED)
def test_slope_anisotropy_is_kept_and_not_exceeded(file_table, name):
    """Two-sided, per region. Not lost: the elements are as thin as the metric asks at the
    break (h⊥ min within 1.5 × the metric's; the former isotropic default made 3.4 × on the
    Hebridean slope, last-bit changes of the metric up to 1.22 ×) and as elongated (r p99 ≥
    0.6 × the metric's). Not exceeded: no more elongated (r p99 ≤ 1.2 × the metric's) and no
    thinner (h⊥ ≥ 0.8 × the metric's h⊥ min, but for at most 2 of MMG2D's single slivers, none
    below 0.4 ×: see H_UNDER). Measured here (bee4be4): r p99 ≤ 1.08 ×, h⊥ min ≥ 0.81 ×; over
    last-bit changes of the metric (benchmarks/spread.py, the report's measure) ≤ 1.14 × and
    ≥ 0.72 ×."""
    t = file_table[name]
    assert len(t["h"]) >= 80
    h_min, want_h = t["h"].min(), t["metric_h"].min()
    r99, want_r = np.percentile(t["r"], 99), np.percentile(t["metric_r"], 99)
    assert h_min <= 1.5 * want_h, "anisotropy lost: the break is not resolved across"
    assert r99 >= 0.6 * want_r, "anisotropy lost: the elements are not elongated"
    assert r99 <= R_OVER * want_r, "anisotropy exceeded: slivers longer than the metric asks"
    thin = t["h"] < H_UNDER * want_h
    assert thin.sum() <= H_SLIVERS and h_min >= H_FLOOR * want_h, \
        f"anisotropy exceeded: {thin.sum()} slivers thinner than the metric asks, " \
        f"the thinnest {h_min / want_h:.2f} ×"


def test_report_anisotropy_is_what_is_measured_from_outside(coarse_file, coarse_job, coarse_prepared, asset):
    """The report's realised h⊥ min and r p99 per region, and the metric's beside them, are the
    independent measure's when elements are chosen at the same place (the projected centroid)
    and by the same depth (the projected grid's there; the asset's own bilinear depth moves a
    few elements across the band's edges)."""
    metric = coarse_prepared.metric(COARSE.metric)
    m = coarse_file
    cxy = m["points"][m["triangles"]].mean(axis=1)
    grid_depth = coarse_prepared.grid.sample(cxy)[0]
    to_ll = pyproj.Transformer.from_crs(coarse_prepared.grid.crs, 4326, always_xy=True)
    centre = np.column_stack(to_ll.transform(cxy[:, 0], cxy[:, 1]))
    t = slope_table(m["lonlat"], m["triangles"], asset, metric, depth=grid_depth, centre=centre)
    rep = {r["name"]: r for r in coarse_job[2]["anisotropy"]}
    for name in MEASURED:
        mesh, want = rep[name]["mesh"], rep[name]["metric"]
        x = t[name]
        assert mesh["count"] == len(x["h"]), name
        assert mesh["h_perp_min_km"] == pytest.approx(x["h"].min() / 1e3, rel=2e-3), name
        assert mesh["r_p99"] == pytest.approx(np.percentile(x["r"], 99), rel=2e-3), name
        assert want["count"] == len(x["metric_h"]), name
        assert want["h_perp_min_km"] == pytest.approx(x["metric_h"].min() / 1e3, rel=1e-9), name
        assert want["r_p99"] == pytest.approx(np.percentile(x["metric_r"], 99), rel=1e-9), name


def slope_slivers(mesh, metric) -> dict:
    """Slope elements (centroid depth 200–2500 m) beyond the metric at their centroid, by the
    independent measure: more elongated than 1.2 × its r where it is anisotropic (r > 2), longer
    than r = 12 at all, and thinner than 0.6 × its h⊥."""
    h_long, h_short = true_element_sizes(mesh.lonlat, mesh.triangles)
    want = metric.at(mesh.points[mesh.triangles].mean(axis=1))
    slope = (want.depth >= 200) & (want.depth < 2500)
    r = h_long / h_short
    return {"elongated": int((slope & (want.anisotropy > 2) & (r > R_OVER * want.anisotropy)).sum()),
            "r_above_12": int((slope & (r > 12)).sum()),
            "thin": int((slope & (h_short < 0.6 * want.h_perp)).sum())}


def test_flips_and_moves_buy_no_beta_with_slivers(coarse_meshes, asset):
    """The same MMG2D mesh before and after the flips and moves: β rises and poor elements
    fall (what the optimisation is for), while the slope's slivers do not grow in number, and no
    region's anisotropy goes beyond both the metric's and MMG2D's (measured: elongated 205 → 144,
    r > 12: 11 → 2, thin 184 → 135; with the guard off 271, 38 and 176; with the guard at the
    centroid alone 124, 3 and 130, with the corners' largest r for flips and moves too 173, 5 and
    126, but more elongated than MMG2D's on 2 of 10 last-bit changes of the metric)."""
    from meshviz.core.gauges.quality import assess

    cm = coarse_meshes
    before, after = assess(cm.mmg, cm.metric), assess(cm.optimised, cm.metric)
    assert after.beta.mean() > before.beta.mean() + 0.003
    assert (after.beta < 0.5).sum() < 0.7 * (before.beta < 0.5).sum()
    s0, s1 = slope_slivers(cm.mmg, cm.metric), slope_slivers(cm.optimised, cm.metric)
    for kind in s0:
        assert s1[kind] <= s0[kind], (kind, s0, s1)
    t0 = slope_table(cm.mmg.lonlat, cm.mmg.triangles, asset, cm.metric)
    t1 = slope_table(cm.optimised.lonlat, cm.optimised.triangles, asset, cm.metric)
    for name in MEASURED:
        r0, r1 = np.percentile(t0[name]["r"], 99), np.percentile(t1[name]["r"], 99)
        assert r1 <= max(r0, R_OVER * np.percentile(t1[name]["metric_r"], 99)), name
        h0, h1 = t0[name]["h"].min(), t1[name]["h"].min()
        assert h1 >= min(h0, H_UNDER * t1[name]["metric_h"].min()), name
