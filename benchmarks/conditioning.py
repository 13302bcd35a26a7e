"""What MMG2D is handed: the paper's metric against the ways of conditioning it, on coarse, stamped.

Usage::

    .venv/bin/python benchmarks/conditioning.py [--only NAME ...] [--json conditioning.json]

MMG2D sees the metric only at the mesh vertices while the gauges integrate it along every edge
(eq. 9), so what the mesher is handed is a real question. Each variant below meshes Table 1's
coarse column as ``meshviz mesh --preset coarse`` does (the pass loop, the coast repair, then
the optimiser, which always works against the paper's metric, as the gauges do) and is measured
**against the paper's metric** (eqs 2–7 with the depth floor and the anisotropy cap):

- the default: h∥ ÷ ``along_factor`` where the metric is anisotropic
  (:func:`meshviz.core.meshing.mmg.handed`, ``--along-factor``);
- ``the metric itself`` (``--along-factor 1``), and each of the following on top of it:
- ``h∥ ÷ 1.06``: a larger ``along_factor``;
- ``hgrad H``: MMG2D's own gradation (``--hgrad H``; off by default);
- ``passes 8``: eight remeshing passes at most instead of four (``--max-passes 8``);
- ``erode K``: both sizes scaled at every grid node by the smallest h⊥ within K × K grid nodes
  over its own (the anisotropy and the direction kept);
- ``look F``: both sizes scaled at each point by the smallest h⊥ at the four points F × h⊥
  across and F × h∥ along the isobath (what a vertex sample misses within an element);
- ``sizes ÷ F``: both sizes divided by F everywhere.

Each variant runs ten times, under last-bit changes of the metric (MMG2D's mesh depends on them:
docs/testing.md), and prints the means (elements against the default's, β, γ with its range,
β < 0.5 / < 0.3, edges in [1/√2, √2]), the range over the slope regions of the realised h⊥ min
and r p99 over the metric's, and how many region-runs fall outside the acceptance bounds of
tests/core/test_acceptance.py on those two figures (its sliver count is not checked here), the
median eq. 9 length of MMG2D's edges where the metric is anisotropic (r > 3 at both ends) and
elsewhere, and the final mesh's γ over each (ranges over the runs),
stamped with the machine, the date and the commit. Wall time on a quiet 2-core machine: about
fifteen minutes (``--ulps 0``: one run each, under two).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.figures import machine  # noqa: E402
from meshviz.core.inputs.bathymetry import default_asset_path, load  # noqa: E402
from meshviz.core.meshing.mesher import iter_mesh  # noqa: E402
from meshviz.core.metric.paper import MetricField, MetricSample  # noqa: E402
from meshviz.core.params import COARSE  # noqa: E402
from meshviz.core.pipeline import Targets, iter_finish, prepare, targets  # noqa: E402
from meshviz.core.progress import drain  # noqa: E402

#: The acceptance bounds (tests/core/test_acceptance.py), per slope region.
H_LOST, R_LOST, R_OVER, H_UNDER = 1.5, 0.6, 1.2, 0.4


@dataclass(frozen=True, eq=False)
class Eroded:
    """``base`` with both sizes scaled at each grid node by f = min h⊥ within ``k`` × ``k`` nodes
    over its own h⊥ (f ≤ 1; the tensor divided by f², so r and the direction are the node's)."""

    base: MetricField
    k: int
    label = "paper, eroded"

    @property
    def grid(self):
        return self.base.grid

    @property
    def size_bounds(self):
        return self.base.size_bounds

    @cached_property
    def _factor(self) -> np.ndarray:
        from scipy.ndimage import minimum_filter

        h = self.base.sizes_on_grid.h_perp
        return np.ascontiguousarray((minimum_filter(h, size=self.k, mode="nearest") / h)[..., None])

    def _scaled(self, s: MetricSample, f: np.ndarray) -> MetricSample:
        return MetricSample(depth=s.depth, lengthscale=s.lengthscale, h_par=s.h_par * f, h_perp=s.h_perp * f,
                            direction=s.direction, tensor=s.tensor / (f * f)[..., None])

    def at(self, xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        return self._scaled(self.base.at(xy), self.grid.sample_field(self._factor, xy)[:, 0])

    def tensor_at(self, xy):
        return np.ascontiguousarray(self.at(xy).tensor, dtype=np.float64)

    def sizes_at(self, xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        s = self.at(xy)
        return s.h_par, s.h_perp, self.grid.sample(xy)[2]

    @cached_property
    def on_grid(self):
        return self._scaled(self.base.on_grid, self._factor[..., 0])

    @property
    def sizes_on_grid(self):
        return self.on_grid

    density_on_grid = MetricField.density_on_grid
    density = MetricField.density


@dataclass(frozen=True, eq=False)
class Looked(Eroded):
    """``base`` with both sizes scaled at each point by f = the smallest h⊥ at the four points
    ``frac`` · h⊥ across and ``frac`` · h∥ along the isobath from it over its own (f ≤ 1): the
    metric within an element of the point, seen at its vertex."""

    k: float = 0.5
    label = "paper, looked ahead"

    def _factor_at(self, xy: np.ndarray, s: MetricSample) -> np.ndarray:
        jac = self.grid.sample(xy)[2]
        k = np.sqrt(np.abs(np.linalg.det(jac)))  # projected metres per true metre
        t = s.direction
        n = np.column_stack([-t[:, 1], t[:, 0]])
        f = np.ones(len(xy))
        for d, h in ((n, s.h_perp), (t, s.h_par)):
            for sign in (-1.0, 1.0):
                y = xy + sign * (self.k * h * k)[:, None] * d
                f = np.minimum(f, self.base.sizes_at(y)[1] / s.h_perp)
        return f

    def at(self, xy):
        xy = np.asarray(xy, float).reshape(-1, 2)
        s = self.base.at(xy)
        return self._scaled(s, self._factor_at(xy, s))

    @cached_property
    def on_grid(self):
        g = self.grid
        X, Y = np.meshgrid(g.x, g.y)
        s = self.at(np.column_stack([X.ravel(), Y.ravel()]))
        sh = g.shape
        return MetricSample(depth=s.depth.reshape(sh), lengthscale=s.lengthscale.reshape(sh),
                            h_par=s.h_par.reshape(sh), h_perp=s.h_perp.reshape(sh),
                            direction=s.direction.reshape(*sh, 2), tensor=s.tensor.reshape(*sh, 3))


@dataclass(frozen=True, eq=False)
class Scaled(Looked):
    """``base`` with both sizes divided by ``k`` everywhere (the tensor × k²)."""

    k: float = 1.0
    label = "paper, scaled"

    def _factor_at(self, xy: np.ndarray, s: MetricSample) -> np.ndarray:
        return np.full(len(xy), 1.0 / self.k)


def variants() -> dict:
    """name -> (params, conditioning or None). Every variant but the default is a change from
    the metric itself (``along_factor`` 1), so that each row shows one thing."""
    m = COARSE.mesher

    def mesher(**kw):
        return dataclasses.replace(COARSE, mesher=dataclasses.replace(m, **kw))

    itself = mesher(along_factor=1.0)
    return {
        f"default (h∥ ÷ {m.along_factor:g})": (COARSE, None),
        "the metric itself": (itself, None),
        "h∥ ÷ 1.06": (mesher(along_factor=1.06), None),
        **{f"hgrad {h:g}": (mesher(along_factor=1.0, hgrad=h), None) for h in (1.5, 2.0, 3.0)},
        "passes 8": (mesher(along_factor=1.0, max_passes=8), None),
        "erode 3": (itself, ("erode", 3)),
        **{f"look {k:g}": (itself, ("look", k)) for k in (0.25, 0.5)},
        **{f"sizes ÷ {k:g}": (itself, ("scale", k)) for k in (1.02, 1.04)},
    }


#: The last-bit change of the metric of the current run (``--ulps``): MMG2D's mesh depends on the
#: last bits of what it is handed (docs/testing.md), so each variant is run under k = 0 … ULPS.
PERTURB = [1.0]


def _perturbed() -> None:
    """Every tensor MMG2D is handed, × PERTURB[0] (the paper's metric and the conditionings)."""
    plain = MetricField.tensor_at
    MetricField.tensor_at = lambda self, xy: plain(self, xy) * PERTURB[0]
    for cls in (Eroded, Looked, Scaled):
        cls.tensor_at = lambda self, xy: np.ascontiguousarray(self.at(xy).tensor * PERTURB[0], dtype=np.float64)


def by_anisotropy(mesh, metric) -> dict:
    """Eq. 9's edge lengths split by where the metric is anisotropic (r > 3 at both ends of the
    edge) and elsewhere: the median length and γ (eq. 10) of each."""
    from meshviz.core.gauges.quality import edge_lengths

    e = mesh.edges()
    b = edge_lengths(mesh, metric, e)
    an = (metric.at(mesh.points).anisotropy[e] > 3).all(axis=1)
    return {f"{name}_{what}": float(f(b[sel]))
            for name, sel in (("anisotropic", an), ("elsewhere", ~an))
            for what, f in (("median", np.median), ("gamma", lambda x: np.mean(1 - np.abs(x - 1))))}


def run_one(prepared, params, cond: tuple | None, k: int) -> dict:
    aims = targets(prepared, params)
    kind = {"erode": Eroded, "look": Looked, "scale": Scaled}
    handed = aims.metric if cond is None else kind[cond[0]](aims.metric, cond[1])
    t0 = time.perf_counter()
    PERTURB[0] = 1.0 + k * 2.0**-52
    try:
        meshed = drain(iter_mesh(aims.domain, handed, params.mesher))
    finally:
        PERTURB[0] = 1.0
    # the optimiser and the gauges work against the paper's metric whatever MMG2D was handed
    res = drain(iter_finish(prepared, params, Targets(aims.metric, aims.metric, aims.predicted, aims.domain),
                            meshed))
    q = res.quality
    s = q.summary()
    regions = {}
    for x in res.anisotropy:
        mm, mt = x["mesh"], x["metric"]
        if mm.get("count", 0) >= 80:
            h, r = mm["h_perp_min_km"] / mt["h_perp_min_km"], mm["r_p99"] / mt["r_p99"]
            regions[x["name"]] = {"h_min_ratio": h, "r_p99_ratio": r,
                                  "ok": h <= H_LOST and r >= R_LOST and r <= R_OVER and h >= H_UNDER}
    return {"elements": res.mesh.n_elements, "beta": s["beta"]["mean"], "gamma": s["gamma"]["mean"],
            "beta_below_0.5": int((q.beta < 0.5).sum()), "beta_below_0.3": int((q.beta < 0.3).sum()),
            "band": s["edges_in_unit_band"], "regions": regions, "seconds": time.perf_counter() - t0,
            "mmg2d": by_anisotropy(meshed.mesh, aims.metric), "final": by_anisotropy(res.mesh, aims.metric)}


def _line(name: str, runs: list[dict], base: float) -> str:
    def mean(key):
        return float(np.mean([r[key] for r in runs]))

    def span(key, fmt):
        v = [r[key] for r in runs]
        return f"{fmt.format(min(v))}–{fmt.format(max(v))}" if len(v) > 1 else ""

    h = [x["h_min_ratio"] for r in runs for x in r["regions"].values()]
    rr = [x["r_p99_ratio"] for r in runs for x in r["regions"].values()]
    off = sum(not x["ok"] for r in runs for x in r["regions"].values())
    def split(which, key):
        v = [r[which][key] for r in runs]
        return f"{min(v):.3f}–{max(v):.3f}"

    return (f"{name:<19} {mean('elements'):>7,.0f} ({mean('elements') / base - 1:+.1%})  β {mean('beta'):.4f}  "
            f"γ {mean('gamma'):.4f} ({span('gamma', '{:.4f}')})  β<0.5 {mean('beta_below_0.5'):5.1f}  "
            f"<0.3 {mean('beta_below_0.3'):4.1f}  band {mean('band'):.1%}  slope h⊥ min ÷ metric "
            f"{min(h):.2f}–{max(h):.2f}, r p99 ÷ metric {min(rr):.2f}–{max(rr):.2f}, "
            f"regions out of bounds {off} of {len(h)}; median eq. 9 length of MMG2D's edges where r > 3 "
            f"{split('mmg2d', 'anisotropic_median')}, elsewhere {split('mmg2d', 'elsewhere_median')}; "
            f"final γ there {split('final', 'anisotropic_gamma')}, elsewhere {split('final', 'elsewhere_gamma')}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="+", metavar="NAME", help="these variants only (names as printed)")
    ap.add_argument("--ulps", type=int, default=9, help="runs of each variant under k = 0 … ULPS last-bit "
                                                         "changes of the metric (default 9: ten runs)")
    ap.add_argument("--json", type=Path, help="write every figure here")
    a = ap.parse_args(argv)
    info = machine()
    print(f"conditioning: {info['date']}, commit {info['commit']}; {info['cpu']}, {info['cores']} cores; "
          f"mmgpy {info['mmgpy']}; load {info['load_average'][0]}; {a.ulps + 1} runs per variant", flush=True)
    prepared = prepare(load(default_asset_path()), COARSE)
    _perturbed()
    out, base = {}, None
    for name, (params, cond) in variants().items():
        if a.only and name not in a.only and base is not None:
            continue
        runs = [run_one(prepared, params, cond, k) for k in range(a.ulps + 1)]
        base = base or float(np.mean([r["elements"] for r in runs]))
        out[name] = runs
        print(_line(name, runs, base), flush=True)
    print(f"(load at the end {os.getloadavg()[0]:.1f})")
    if a.json:
        a.json.write_text(json.dumps(out, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
