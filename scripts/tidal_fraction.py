"""Choose the default ``tidal_fraction`` (section 5, Fig. 6) and draw docs/tides.md's figures.

Procedure (reproducible; run ``.venv/bin/python scripts/tidal_fraction.py``):

1. Build the Irish-Sea-shaped synthetic case (``irish_sea_case`` of ``tests/synthetic_tides.py``)
   and write its tide as a TPXO10 atlas folder, so the real reading path is used end to end.
2. Mesh it with the coarse preset (Table 1) for each tidal_fraction in FRACTIONS.
3. In the North Channel and St George's Channel boxes, measure the median realised element
   anisotropy: r of each element's implied metric (the tensor in which its three edges have unit
   length) taken back to true metres by the projection's Jacobian
   (:func:`meshviz.core.gauges.anisotropy.element_sizes`).
4. The default is the sweep's fraction that brings **each** channel's median closest to TARGET:
   the least (NC − TARGET)² + (SG − TARGET)².

Step 4 was first "the fraction at which the mean of the two medians equals TARGET" (0.256 on the
first core). Once the paper's metric lost its smoothing, the narrow North Channel is r ≈ 4 from
the bathymetry alone, and that mean reached 3 at 0.12, where St George's Channel, which only
the tide makes anisotropic, is at 1.6: the mean was measuring the bathymetry. The per-channel
criterion gives 0.25 on both cores (docs/tides.md, "How the default tidal_fraction was chosen"); the
mean's answer is still printed.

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

from meshviz.core.gauges.anisotropy import element_sizes
from meshviz.core.io.atomic import atomic_path
from meshviz.core.params import COARSE, TideParams
from meshviz.core.pipeline import iter_run, prepare
from meshviz.core.progress import drain

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the test-data writers live in tests/
from tests import synthetic_tides as syn  # noqa: E402

FRACTIONS = (0.1, 0.15, 0.2, 0.225, 0.25, 0.275, 0.3, 0.4, 0.5)
TARGET = 3.0
OUT = Path(__file__).resolve().parents[1] / "docs" / "screenshots"


def realised_anisotropy(result) -> np.ndarray:
    """(m,) each element's realised r = h_par / h_perp, in true metres."""
    mesh = result.mesh
    jac = result.prepared.grid.sample(mesh.points[mesh.triangles].mean(axis=1))[2]
    return element_sizes(mesh.points, mesh.triangles, jac)[2]


def in_box(lon, lat, box):
    return (lon >= box[0]) & (lon <= box[1]) & (lat >= box[2]) & (lat <= box[3])


def channel_medians(result) -> tuple[float, float, int, int]:
    mesh = result.mesh
    c = mesh.points[mesh.triangles].mean(axis=1)
    lon, lat = result.prepared.projector.inverse(c[:, 0], c[:, 1])
    r = realised_anisotropy(result)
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
        print(f"tidal_fraction {f:5.3f}: {r.mesh.n_elements:5d} elements, beta {(r.quality_mesher or r.quality).summary()['beta']['mean']:.3f}; "
              f"median r North Channel {nc:.2f} ({n_nc} el.), St George's {sg:.2f} ({n_sg} el.)")
    f_arr, nc_arr, sg_arr, mean = (np.array(c) for c in zip(*rows))
    err = (nc_arr - TARGET) ** 2 + (sg_arr - TARGET) ** 2
    chosen = float(f_arr[np.argmin(err)])
    print("squared error per fraction: " + ", ".join(f"{f:g}: {e:.3f}" for f, e in zip(f_arr, err)))
    print(f"each channel's median closest to {TARGET:g} at tidal_fraction = {chosen:g}")
    if np.all(np.diff(mean) > 0):
        print(f"(the first criterion, the mean of the medians = {TARGET:g}, gives "
              f"{float(np.interp(TARGET, mean, f_arr)):.3f})")
    if "--figures" in sys.argv:
        figures(bathy, atlas, chosen)
    return 0


def figures(bathy, atlas, fraction) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PolyCollection

    OUT.mkdir(parents=True, exist_ok=True)
    cases = []
    b2, m2 = syn.channel_case()
    tmp = Path(tempfile.mkdtemp(prefix="meshviz-tides-"))
    cases.append(("Synthetic channel case (tests): rectilinear south, rotary north, deep west",
                  b2, syn.write_otis(m2, tmp / "otis"), 0.25, "tides_channel_case.png",
                  dataclasses.replace(COARSE.metric, **syn.CHANNEL_CASE_SIZES)))
    cases.append((f"Irish-Sea-shaped synthetic case, TPXO10 atlas layout, tidal_fraction {fraction:g}",
                  bathy, atlas, fraction, "tides_irish_sea_synthetic.png", COARSE.metric))
    for title, b, path, f, name, mp in cases:
        params = dataclasses.replace(COARSE, metric=mp, tides=TideParams(path=str(path), tidal_fraction=f))
        r = drain(iter_run(prepare(b, params), params))
        mesh, field = r.mesh, r.metric.tides
        fig, ax = plt.subplots(1, 2, figsize=(13, 6.2), constrained_layout=True)
        an = realised_anisotropy(r)
        tp = ax[0].tripcolor(mesh.points[:, 0] / 1e3, mesh.points[:, 1] / 1e3, mesh.triangles, facecolors=an,
                             cmap="viridis", vmin=1, vmax=6, edgecolors="0.85", linewidth=0.08)
        fig.colorbar(tp, ax=ax[0], shrink=0.8, label="realised element anisotropy r (true metres)")
        ax[0].set_title(f"mesh: {mesh.n_elements} elements")
        g = r.prepared.grid
        step = max(1, int(round(25e3 / g.dx)))
        jj, ii = np.meshgrid(np.arange(0, g.shape[0], step), np.arange(0, g.shape[1], step), indexing="ij")
        sel = (g.depth[jj, ii] > 0) & field.valid[jj, ii]
        jj, ii = jj[sel], ii[sel]
        maj = field.major[jj, ii]
        s = 0.9 * step * g.dx / max(float(np.percentile(maj, 98)), 1e-9)  # m drawn per m/s
        off = field.outlines(g.jac, jj, ii, s)  # true east/north ellipses through the Jacobian
        verts = (np.stack([g.x[ii], g.y[jj]], -1)[:, None, :] + off) / 1e3
        ec = PolyCollection(verts, array=maj, cmap="plasma", edgecolors="none")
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
        with atomic_path(OUT / name) as tmp:
            fig.savefig(tmp, dpi=110, format="png")
        plt.close(fig)
        print("wrote", OUT / name)


if __name__ == "__main__":
    sys.exit(main())
