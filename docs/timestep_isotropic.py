"""Print the time step the coarse mesh allows, beside an isotropic mesh of the same h∥.

Both meshes come from the real pipeline on the bundled ETOPO-5 (preset coarse): the paper's
metric as it is (max_anisotropy = 10), and the same metric with max_anisotropy = 1, which makes
h⊥ = h∥ everywhere (eq. 6's size, isotropic). The figures in docs/timestep.md were printed by

    python docs/timestep_isotropic.py

For each mesh: element count, the largest stable Δt (Courant 1, external mode, see
meshviz.core.gauges.cfl), where it is set, p1 / p5 / median of Δt_e, and on the continental slope
(centroid depth 200–2500 m) of the whole domain and of the Hebridean box: the smallest Δt_e, the
median shortest edge and the median realised h⊥ and r, and how much the shortest edge overstates the distance a wave
crosses the element in (its smallest altitude).
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np

from meshviz.core.gauges import cfl
from meshviz.core.gauges.anisotropy import REGIONS, element_sizes
from meshviz.core.inputs.bathymetry import default_asset_path, load
from meshviz.core.params import COARSE
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain


def altitudes(mesh) -> np.ndarray:
    """(m,) each element's smallest altitude, true metres: 2 · area / longest edge, the area by
    Heron's formula (the stable form) on the geodesic edge lengths."""
    from meshviz.core.mesh import edge_index

    edges, index = edge_index(mesh.triangles, mesh.n_vertices)
    lengths = np.sort(cfl.edge_lengths(mesh.lonlat, edges)[index], axis=1)
    c, b, a = lengths.T  # a ≥ b ≥ c
    area = 0.25 * np.sqrt(np.maximum((a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c)), 0))
    return 2.0 * area / a


def slope_rows(result, steps) -> list[str]:
    mesh = result.mesh
    cxy = mesh.points[mesh.triangles].mean(axis=1)
    depth, _, jac = result.prepared.grid.sample(cxy)
    _, h_perp, r = element_sizes(mesh.points, mesh.triangles, jac)
    lon, lat = result.prepared.projector.inverse(cxy[:, 0], cxy[:, 1])
    slope = (depth >= 200.0) & (depth < 2500.0)
    heb = next(reg for reg in REGIONS if reg.name == "hebridean-slope")
    w, e, s, n = heb.bbox
    alt = altitudes(mesh)
    rows = []
    for name, sel in (("slope (200–2500 m), whole domain", slope),
                      ("slope, hebridean-slope box", slope & (lon >= w) & (lon <= e) & (lat >= s) & (lat <= n))):
        if not sel.any():
            continue
        rows.append(f"  {name}: {int(sel.sum()):,} elements, Δt min {steps.dt[sel].min():.1f} s, "
                    f"p5 {np.percentile(steps.dt[sel], 5):.1f} s; median shortest edge "
                    f"{np.median(steps.shortest_edge[sel]) / 1e3:.2f} km, median h⊥ "
                    f"{np.median(h_perp[sel]) / 1e3:.2f} km, median r {np.median(r[sel]):.2f}; "
                    f"shortest edge / smallest altitude median {np.median(steps.shortest_edge[sel] / alt[sel]):.2f}, "
                    f"p90 {np.percentile(steps.shortest_edge[sel] / alt[sel], 90):.2f}; with the altitude "
                    f"for the edge, Δt min {np.min(alt[sel] / np.sqrt(cfl.G * steps.depth[sel])):.1f} s")
    return rows


def main() -> int:
    bathy = load(default_asset_path())
    prepared = prepare(bathy, COARSE)
    for label, cap in (("anisotropic (preset coarse, max_anisotropy 10)", 10.0),
                       ("isotropic (same h∥, max_anisotropy 1)", 1.0)):
        params = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, max_anisotropy=cap))
        # the projected grid and the sea do not depend on the metric's parameters: one prepare
        result = drain(iter_run(prepared, params))
        mesh = result.mesh
        depth = result.prepared.grid.sample(mesh.points)[0]
        steps = cfl.mesh_time_steps(mesh, depth)
        s = cfl.summary(mesh, steps)
        e = s["element"]
        print(f"{label}: {mesh.n_elements:,} elements, β {result.quality.beta.mean():.3f}")
        print(f"  dt_max {s['dt_max_s']:.1f} s at element {e['index']} ({e['lon']:.2f}°E "
              f"{e['lat']:.2f}°N): shortest edge {e['shortest_edge_m'] / 1e3:.2f} km, "
              f"D {e['depth_m']:.0f} m, h⊥ {e['h_perp_km']:.2f} km, r {e['anisotropy']:.1f}")
        print(f"  p1 {s['p1_s']:.1f} s, p5 {s['p5_s']:.1f} s, median {s['median_s']:.1f} s; "
              f"{100 * s['near_limit_share']:.2f} % of elements within 1.2 × dt_max")
        print("\n".join(slope_rows(result, steps)))
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
