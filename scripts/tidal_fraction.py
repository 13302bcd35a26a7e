"""Choose the default ``tidal_fraction`` (section 5, Fig. 6) and draw the README's tide figures.

Procedure (reproducible; run ``.venv/bin/python scripts/tidal_fraction.py``):

1. Build the Irish-Sea-shaped synthetic case (:func:`meshviz.core.tides.synthetic.irish_sea_case`)
   and write its tide as a TPXO10 atlas folder, so the real reading path is used end to end.
2. Mesh it with the coarse preset (Table 1) for each tidal_fraction in FRACTIONS.
3. In the North Channel and St George's Channel boxes, measure the median realised element
   anisotropy: √(λmax/λmin) of each element's implied metric (the tensor in which its three
   edges have unit length).
4. The default is the fraction, interpolated between the sweep's values, at which the mean of
   the two channels' medians equals TARGET.

TARGET = 3: Fig. 6 itself is not in our copy of the paper (only its caption: "some anisotropy",
"the channel effect"). We read it as elements visibly elongated along the channels, about as
much as the coarse mesh's shelf-break elements (section 4: r "up to about 10"; our coarse
slope elements have median r ≈ 2–3), and not more.
"""

from __future__ import annotations

import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain
from meshviz.core.quality import implied_metric
from meshviz.core.tides import synthetic as syn

FRACTIONS = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5)
TARGET = 3.0
OUT = Path(__file__).resolve().parents[1] / "docs" / "screenshots"


def realised_anisotropy(mesh) -> np.ndarray:
    im = implied_metric(mesh.points, mesh.triangles)
    lam = np.linalg.eigvalsh(np.stack([im[:, [0, 1]], im[:, [1, 2]]], 1))
    return np.sqrt(lam[:, 1] / lam[:, 0])


def in_box(lon, lat, box):
    return (lon >= box[0]) & (lon <= box[1]) & (lat >= box[2]) & (lat <= box[3])


def channel_medians(result) -> tuple[float, float, int, int]:
    mesh = result.mesh
    c = mesh.points[mesh.triangles].mean(axis=1)
    lon, lat = result.prepared.projector.inverse(c[:, 0], c[:, 1])
    r = realised_anisotropy(mesh)
    nc, sg = in_box(lon, lat, syn.NORTH_CHANNEL), in_box(lon, lat, syn.ST_GEORGES_CHANNEL)
    return float(np.median(r[nc])), float(np.median(r[sg])), int(nc.sum()), int(sg.sum())


def run(bathy, tides: TideParams):
    params = dataclasses.replace(COARSE, tides=tides)
    return drain(iter_run(prepare(bathy, params), params))


def main() -> int:
    bathy, model = syn.irish_sea_case()
    tmp = Path(tempfile.mkdtemp(prefix="meshviz-tides-"))
    atlas = syn.write_atlas(model, tmp / "tpxo10", "tpxo10")
    base = run(bathy, TideParams())
    b_nc, b_sg, _, _ = channel_medians(base)
    print(f"bathymetry only: {base.mesh.n_elements} elements; channel medians NC {b_nc:.2f}, SG {b_sg:.2f}")
    rows = []
    for f in FRACTIONS:
        r = run(bathy, TideParams(path=str(atlas), tidal_fraction=f))
        nc, sg, n_nc, n_sg = channel_medians(r)
        rows.append((f, nc, sg, 0.5 * (nc + sg)))
        print(f"tidal_fraction {f:4.2f}: {r.mesh.n_elements:5d} elements, beta {r.quality.summary()['beta']['mean']:.3f}; "
              f"median r North Channel {nc:.2f} ({n_nc} el.), St George's {sg:.2f} ({n_sg} el.)")
    f_arr, mean = np.array([r[0] for r in rows]), np.array([r[3] for r in rows])
    chosen = float(np.interp(TARGET, mean, f_arr)) if np.all(np.diff(mean) > 0) else float(f_arr[np.argmin(abs(mean - TARGET))])
    print(f"median channel anisotropy {TARGET:g} at tidal_fraction = {chosen:.3f}")
    if "--figures" in sys.argv:
        figures(bathy, atlas, round(chosen * 20) / 20)
    return 0


def figures(bathy, atlas, fraction) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection

    OUT.mkdir(parents=True, exist_ok=True)
    cases = []
    b2, m2 = syn.channel_case()
    tmp = Path(tempfile.mkdtemp(prefix="meshviz-tides-"))
    cases.append(("Synthetic channel case (tests): rectilinear south, rotary north, deep west",
                  b2, syn.write_otis(m2, tmp / "otis"), 0.25, "tides_channel_case.png",
                  dataclasses.replace(COARSE.metric, h_min=4000.0, h_star=4000.0, h_max=20000.0)))
    cases.append((f"Irish-Sea-shaped synthetic case, TPXO10 atlas layout, tidal_fraction {fraction:g}",
                  bathy, atlas, fraction, "tides_irish_sea_synthetic.png", COARSE.metric))
    for title, b, path, f, name, mp in cases:
        params = dataclasses.replace(COARSE, metric=mp, tides=TideParams(path=str(path), tidal_fraction=f))
        r = drain(iter_run(prepare(b, params), params))
        mesh, field = r.mesh, r.metric.tides
        fig, ax = plt.subplots(1, 2, figsize=(13, 6.2), constrained_layout=True)
        an = realised_anisotropy(mesh)
        tp = ax[0].tripcolor(mesh.points[:, 0] / 1e3, mesh.points[:, 1] / 1e3, mesh.triangles, facecolors=an,
                             cmap="viridis", vmin=1, vmax=6, edgecolors="0.85", linewidth=0.08)
        fig.colorbar(tp, ax=ax[0], shrink=0.8, label="realised element anisotropy √(λmax/λmin)")
        ax[0].set_title(f"mesh: {mesh.n_elements} elements")
        g = r.prepared.grid
        step = max(1, int(round(25e3 / g.dx)))
        X, Y = np.meshgrid(g.x[::step], g.y[::step])
        sel = (g.depth[::step, ::step] > 0) & field.valid[::step, ::step]
        maj, mnr = field.major[::step, ::step][sel], field.minor[::step, ::step][sel]
        d = field.direction[::step, ::step][sel]
        s = 0.9 * step * g.dx / 1e3 / max(float(np.percentile(maj, 98)), 1e-9)
        ec = EllipseCollection(2 * s * maj, 2 * s * mnr, np.degrees(np.arctan2(d[:, 1], d[:, 0])), units="xy",
                               offsets=np.column_stack([X[sel], Y[sel]]) / 1e3, offset_transform=ax[1].transData,
                               array=maj, cmap="plasma", edgecolors="none")
        ec.set_clim(0, float(field.major.max()))
        ax[1].add_collection(ec)
        fig.colorbar(ec, ax=ax[1], shrink=0.8, label="M2 semi-major axis (m/s)")
        ax[1].contour(g.x / 1e3, g.y / 1e3, g.depth, levels=[0.5, 200.0], colors=["0.3", "tab:blue"], linewidths=0.8)
        ax[1].set_title("M2 current ellipses (scaled), coast and 200 m isobath")
        for a in ax:
            a.set_aspect("equal")
            a.set_xlabel(f"x (km, {g.crs.name})")
            a.set_ylabel("y (km)")
            a.set_xlim(g.x[0] / 1e3, g.x[-1] / 1e3)
            a.set_ylim(g.y[0] / 1e3, g.y[-1] / 1e3)
        fig.suptitle(title)
        fig.savefig(OUT / name, dpi=110)
        plt.close(fig)
        print("wrote", OUT / name)


if __name__ == "__main__":
    sys.exit(main())
