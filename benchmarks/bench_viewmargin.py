"""Not a test: the view-first remesh's margin (meshviz.core.remesh.VIEW_MARGIN), in the core alone.

    .venv/bin/python benchmarks/bench_viewmargin.py [--margins 0.1,0.2,0.3,0.5] \
        [--cameras hebridean-slope,anton-dohrn,north-channel,irish-sea]

On coarse, after s × 0.8: for each named camera and margin, the seconds of
``iter_view_first`` (in this process), the patch's elements, and inside the camera's box the
element count, mean β and γ (eqs 8–10, the paper's metric) of the view mesh against an
independent cold whole-sea run of the same values, and the seam's β (within two local sizes of
the patch's frozen rim, :func:`meshviz.core.meshing.tiling.seams.seam_gauges`) against the rest
of the patch. Prints the machine, date and commit first, and the yardstick.
"""

import argparse
import dataclasses
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_viewfirst import CAMERAS, in_view, stamp, yardstick  # noqa: E402


def _gamma_in(mesh, q, sel):
    """Mean γ (eq. 10) over the edges whose two ends are vertices of the selected elements."""
    import numpy as np

    on = np.zeros(mesh.n_vertices, bool)
    on[mesh.triangles[sel].ravel()] = True
    e = q.edges
    return float(q.gamma[on[e[:, 0]] & on[e[:, 1]]].mean())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--margins", default="0.1,0.2,0.3,0.5")
    ap.add_argument("--cameras", default=",".join(CAMERAS))
    args = ap.parse_args()
    from meshviz.core import COARSE, default_asset_path, load, prepare
    from meshviz.core.pipeline import iter_run
    from meshviz.core.progress import drain
    from meshviz.core.remesh import iter_view_first
    from meshviz.ui.cameras import bookmark_box

    print(stamp(), flush=True)
    yard0 = yardstick()
    prepared = prepare(load(default_asset_path()), COARSE)
    base = drain(iter_run(prepared, COARSE))
    new = dataclasses.replace(COARSE, metric=dataclasses.replace(COARSE.metric, s=COARSE.metric.s * 0.8))
    cold = drain(iter_run(prepared, new))
    print("| camera | margin | view s | patch elements | in view: elements view/cold | β view/cold | "
          "γ view/cold | seam β − rest |")
    print("|---|---|---|---|---|---|---|---|")
    for cam in args.cameras.split(","):
        box = bookmark_box(cam, prepared)
        b = in_view(cold.mesh, box)
        for margin in map(float, args.margins.split(",")):
            t = time.perf_counter()
            v = drain(iter_view_first(base, new, box, margin=margin))
            dt = time.perf_counter() - t
            a = in_view(v.mesh, box)
            seam = v.seams.get("beta_difference", float("nan")) if v.seams else float("nan")
            print(f"| {cam} | {margin:g} | {dt:.2f} | {v.mesh.n_elements:,} | {int(a.sum())}/{int(b.sum())} | "
                  f"{v.quality.beta[a].mean():.3f}/{cold.quality.beta[b].mean():.3f} | "
                  f"{_gamma_in(v.mesh, v.quality, a):.3f}/{_gamma_in(cold.mesh, cold.quality, b):.3f} | "
                  f"{seam:+.3f} |", flush=True)
    print(f"yardstick {yard0:.3f} / {yardstick():.3f} s (start / end)")


if __name__ == "__main__":
    main()
