"""Draw GSHHG's coast (assets/gshhg_h_nw_europe.gmt) against ETOPO-5's 0 m coast (the bundled
asset) as docs/screenshots/gshhg_vs_etopo5.png: the whole domain and the Hebrides.

Usage: .venv/bin/python docs/plot_coastlines.py [--output PNG]   (needs matplotlib: meshviz[gui])
"""

from __future__ import annotations

import argparse
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import shapely  # noqa: E402

from meshviz.core.inputs.bathymetry import default_asset_path, load  # noqa: E402
from meshviz.core.inputs.coastline import load_coastline  # noqa: E402
from meshviz.core.io.atomic import atomic_path  # noqa: E402
from meshviz.core.params import COARSE  # noqa: E402
from meshviz.core.pipeline import prepare  # noqa: E402

GSHHG = ROOT / "assets" / "gshhg_h_nw_europe.gmt"
ZOOM = (-8.0, -5.0, 56.0, 58.0)  # W E S N: the Hebrides and the Scottish west coast


def rings(domain):
    return [r.lonlat for r in domain.rings]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--output", type=pathlib.Path,
                   default=ROOT / "docs" / "screenshots" / "gshhg_vs_etopo5.png")
    args = p.parse_args()
    bathy = load(default_asset_path())
    coast = load_coastline(GSHHG, bathy.bbox, bathy)
    etopo = prepare(bathy, COARSE).sea
    gshhg = prepare(bathy, COARSE, coastline=coast).sea
    fig, axes = plt.subplots(1, 2, figsize=(13, 6.2), gridspec_kw={"width_ratios": [1.25, 1]})
    for ax, box, lw in ((axes[0], None, 0.4), (axes[1], ZOOM, 0.9)):
        for land in shapely.get_parts(coast.land):
            x, y = land.exterior.xy
            ax.fill(x, y, color="#d9cbb0", lw=0, zorder=0)
        for i, r in enumerate(rings(etopo)):
            ax.plot(*r.T, color="#1f5fbf", lw=lw, label="ETOPO-5 0 m isobath" if i == 0 else None)
        for i, r in enumerate(rings(gshhg)):
            ax.plot(*r.T, color="#c0392b", lw=lw, label="sea cut by GSHHG land" if i == 0 else None)
        if box:
            ax.set_xlim(box[0], box[1])
            ax.set_ylim(box[2], box[3])
        ax.set_aspect(1 / 0.55)
        ax.set_xlabel("longitude (°E)")
        ax.set_ylabel("latitude (°N)")
    axes[0].add_patch(plt.Rectangle((ZOOM[0], ZOOM[2]), ZOOM[1] - ZOOM[0], ZOOM[3] - ZOOM[2],
                                    fill=False, ec="k", lw=0.8))
    axes[0].set_title(f"sea: ETOPO-5 {etopo.area / 1e12:.3f}·10⁶ km², {len(etopo.islands)} islands;"
                      f"\nwith GSHHG {gshhg.area / 1e12:.3f}·10⁶ km², {len(gshhg.islands)} islands",
                      fontsize=10)
    axes[1].set_title("Hebrides (W 8° E 5° S 56° N 58°); GSHHG land shaded", fontsize=10)
    axes[1].legend(loc="lower right", fontsize=9)
    fig.tight_layout()
    args.output.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(args.output) as tmp:
        fig.savefig(tmp, dpi=110, format=args.output.suffix.lstrip(".") or "png")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
