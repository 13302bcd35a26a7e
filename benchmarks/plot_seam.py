"""A close-up of a former round-1 cut in a tiled mesh, elements coloured by β (eq. 8).

Usage: python benchmarks/plot_seam.py [--preset fine] [--bbox W E S N] [--tiles K]
       [--workers N] [--size H] --out PNG

Meshes in tiles in this process, picks the round-1 cut edge farthest from the coast, and draws
the final mesh in a window of ``--size`` local element sizes around it, with the round-1 cuts
dashed. After the migration rounds no edge of that cut needs to survive: the picture shows
whether the mesh there looks like the mesh anywhere else.
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import shapely  # noqa: E402

from meshviz.core.inputs.bathymetry import default_asset_path, load  # noqa: E402
from meshviz.core.io.atomic import atomic_path  # noqa: E402
from meshviz.core.meshing.tiling import TilingParams  # noqa: E402
from meshviz.core.params import PRESETS  # noqa: E402
from meshviz.core.pipeline import iter_run, prepare  # noqa: E402
from meshviz.core.progress import drain  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="fine")
    ap.add_argument("--bbox", nargs=4, type=float, default=None)
    ap.add_argument("--tiles", type=int, default=6)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--size", type=float, default=14.0, help="window width in local sizes h")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    params = PRESETS[a.preset]
    bathy = load(default_asset_path(), a.bbox)
    r = drain(iter_run(prepare(bathy, params), params, tiling=TilingParams(tiles=a.tiles, workers=a.workers)))
    mesh, cuts = r.mesh, r.meshed.cuts
    mid = cuts.mean(axis=1)
    poly = r.meshed.boundary.polygon()
    far = shapely.distance(shapely.points(mid), poly.boundary)
    c = mid[int(np.argmax(far))]
    t = r.metric.tensor_at(c[None])[0]
    h = (t[0] * t[2] - t[1] ** 2) ** -0.25
    w = 0.5 * a.size * h
    p = mesh.points
    cen = p[mesh.triangles].mean(axis=1)
    sel = (np.abs(cen[:, 0] - c[0]) < 1.3 * w) & (np.abs(cen[:, 1] - c[1]) < 1.3 * w)
    fig, ax = plt.subplots(figsize=(7, 6.2), dpi=130)
    tp = ax.tripcolor(p[:, 0] / 1e3, p[:, 1] / 1e3, mesh.triangles[sel], facecolors=r.quality.beta[sel],
                      vmin=0.5, vmax=1.0, cmap="viridis", edgecolors="k", linewidth=0.25)
    for seg in cuts[(np.abs(mid[:, 0] - c[0]) < 1.5 * w) & (np.abs(mid[:, 1] - c[1]) < 1.5 * w)]:
        ax.plot(seg[:, 0] / 1e3, seg[:, 1] / 1e3, color="red", lw=0.9, ls=(0, (4, 4)), alpha=0.7)
    ax.set_xlim((c[0] - w) / 1e3, (c[0] + w) / 1e3)
    ax.set_ylim((c[1] - w) / 1e3, (c[1] + w) / 1e3)
    ax.set_aspect("equal")
    ax.set_xlabel(f"x (km, {mesh.crs.name})")
    ax.set_ylabel("y (km)")
    s = r.seams
    ax.set_title(f"{a.preset}, {a.tiles} tiles: former round-1 cut (red, dashed)\n"
                 f"β within 2h of cuts {s['beta_near']:.3f} vs elsewhere {s['beta_far']:.3f}; "
                 f"γ {s['gamma_near']:.3f} vs {s['gamma_far']:.3f}", fontsize=9)
    fig.colorbar(tp, ax=ax, label="β (eq. 8)", shrink=0.8)
    fig.tight_layout()
    with atomic_path(a.out) as tmp:
        fig.savefig(tmp, format=str(a.out).rsplit(".", 1)[-1] if "." in str(a.out) else "png")
    print(f"{a.out}: window {2 * w / 1e3:.1f} km at ({c[0] / 1e3:.0f}, {c[1] / 1e3:.0f}) km, "
          f"{int(sel.sum())} elements; seams {s}")


if __name__ == "__main__":
    main()
