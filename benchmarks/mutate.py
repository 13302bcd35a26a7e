"""Mutation testing: would the tests catch a realistic one-line bug?

Each mutant below is one small bug of the kind a person makes (a transposed inverse, a dropped
square root, ``|`` for ``&``, a forgotten ``.lower()``), written as a unique snippet of the
source and its replacement. The script copies the repository once into a scratch directory
(never touching the working tree), applies one mutant at a time, runs tests against it and puts
the file back:

- **killed**: a test failed (pytest exit 1) or the run timed out;
- **survived**: every test passed — the tests would not have caught that bug;
- **stale**: the snippet no longer occurs exactly once in its file, nor in exactly one other file
  of the package (where it is used, and ``--list`` says "moved to"): fix the table; a stale
  mutant is not counted either way;
- **error**: pytest could not run (collection error, exit 2–5): not counted either way.

Which tests a mutant meets (``--against``):

- ``listed``: the test files listed with it (quick; what its author expected to catch it);
- ``all``: every test of tests/core and tests/cli, the listed files first (``pytest -x``, so a
  mutant killed there stops at once; a survivor costs one whole run of the two folders);
- ``listed+all`` (the default): the listed files, then, for a survivor only, ``all``.

The mutants come in sets (``--set``): ``author`` (written by the author of the tests, who knew
them), ``review`` (the kinds of bug a reviewer found that every test passed), ``sweep`` (written
the way a reviewer writes them, across the modules, and their survivors killed by new tests).
The kill rate is killed / (killed + survived), printed per set and per module (the file's path
under ``meshviz/``), with the machine, the date and the commit.

It is a benchmark, not a test. Run it under ``nice``; a set takes 5–30 minutes on 2 cores.

Usage::

    .venv/bin/python benchmarks/mutate.py --list                        # the table (stale ones say so)
    nice -n 10 .venv/bin/python benchmarks/mutate.py --set review       # one set
    nice -n 10 .venv/bin/python benchmarks/mutate.py --module core/inputs/survey --against all
    .venv/bin/python benchmarks/mutate.py --only metric-jinvT tags-or --json out.json
    .venv/bin/python benchmarks/mutate.py --set sweep --markdown        # the per-module table for docs

To add a mutant, append ``Mutant(id, file, original, mutated, what it breaks, test files)`` to
the table (a set's tuple, or a new one added to :data:`MUTANTS`); keep ``original`` short but
unique in its file, and check it with ``--list``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: What ``--against all`` runs, after the mutant's own test files.
WIDE = ("tests/core", "tests/cli")
SETS = ("author", "review", "sweep")


@dataclass(frozen=True)
class Mutant:
    """One bug: in ``file``, the unique ``original`` snippet becomes ``mutated``."""

    id: str
    file: str
    original: str
    mutated: str
    breaks: str
    tests: tuple[str, ...]
    group: str = "author"

    def __post_init__(self) -> None:
        if not (isinstance(self.tests, tuple) and all(isinstance(x, str) for x in self.tests)):
            raise SystemExit(f"mutate.py: {self.id}: tests must be a tuple of paths, got {self.tests!r}")
        if self.group not in SETS:
            raise SystemExit(f"mutate.py: {self.id}: group must be one of {SETS}, got {self.group!r}")

    @property
    def module(self) -> str:
        """The module it mutates, as its path under ``meshviz/`` without ``.py``."""
        return self.file.removeprefix("meshviz/").removesuffix(".py")


def t(name: str) -> str:
    """The test file ``name`` wherever it lives under tests/ but tests/ui (the tree mirrors the code's);
    ``tests/?/name`` when there is none, which ``--list`` reports and a run skips."""
    found = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "tests").rglob(name)
                   if "ui" not in p.relative_to(ROOT).parts)  # the explorer's tests are not run here
    if len(found) > 1:
        raise SystemExit(f"mutate.py: {name} matches {found} under tests/")
    return found[0] if found else f"tests/?/{name}"


FIRST = "author"
METRIC = (t("test_metric.py"), t("test_metric_projection.py"))
GAUGES = (t("test_quality.py"), t("test_anisotropy.py"), t("test_hydrostatic.py"))
DOMAIN = (t("test_domain_tags.py"), t("test_boundary.py"))
COAST = (t("test_boundary.py"), t("test_mesher.py"), t("test_acceptance.py"))
GUARD = (t("test_optimise.py"), t("test_acceptance.py"))
TILING = (t("test_tiling.py"),)
IO = (t("test_model_formats.py"), t("test_ugrid_client.py"), t("test_io.py"), t("test_nodestrings.py"))
INPUT = (t("test_bathymetry.py"), t("test_params.py"), "tests/cli/test_cmd_inputs.py")
REPORT = (t("test_acceptance.py"), t("test_reproduction.py"))
SEARCH = (t("test_search.py"),)
SLIDE = (t("test_coastslide.py"), t("test_coastrepair.py"))
SHIFT = (t("test_coastshift.py"), t("test_coastrepair.py"))
REWORK = (t("test_rework.py"),)

#: Written by the author of the tests.
AUTHOR: tuple[Mutant, ...] = (
    # ---- the metric, the tags, the coast bound, the guard, round 3, indices, CF sign --------------
    Mutant("metric-jinvT", "meshviz/core/metric/paper.py",
           "a11, a12, a21, a22 = j22 / det, -j12 / det, -j21 / det, j11 / det",
           "a11, a12, a21, a22 = j22 / det, -j21 / det, -j12 / det, j11 / det",
           "J⁻ᵀ for J⁻¹: the tensor turns by twice the meridian convergence", METRIC, FIRST),
    Mutant("density-scale", "meshviz/core/metric/paper.py",
           "cell = self.grid.dx * self.grid.dy / self.grid.scale**2",
           "cell = self.grid.dx * self.grid.dy / self.grid.scale",
           "scale for scale²: predicted elements +31 % in EPSG:4087", METRIC, FIRST),
    Mutant("tags-or", "meshviz/core/geo/sea.py",
           "tags[on & on[nxt]] = OPEN", "tags[on | on[nxt]] = OPEN",
           "coast segments leaving the bbox edge tagged open", DOMAIN, FIRST),
    Mutant("chord-sqrt", "meshviz/core/meshing/isobath.py",
           '    ln = np.hypot(ab[..., 0], ab[..., 1])\n',
           '    ln = ab[..., 0] ** 2 + ab[..., 1] ** 2\n',
           "chord ratio without sqrt: the coast bound is never enforced and reads 0", COAST, FIRST),
    Mutant("guard-off", "meshviz/core/meshing/guards.py",
           "    r_old, h_old = old\n",
           "    r_old, h_old = old\n    return np.ones(len(r), bool)\n",
           "the optimiser's anisotropy guard always true: β bought with slivers", GUARD, FIRST),
    Mutant("round3-freed", "meshviz/core/meshing/tiling/run.py",
           '        freed[boundary_ids] = False\n',
           '',
           "piece-boundary vertices counted as freed: round 3 never runs", TILING, FIRST),
    Mutant("ugrid-boundary-start", "meshviz/core/io/ugrid.py",
           '("boundary_nodes", p.edges, "boundary"',
           '("boundary_nodes", p.edges + 1, "boundary"',
           "start_index = 1 on the 0-based boundary array", IO, FIRST),
    Mutant("fort14-closed-island", "meshviz/core/io/fort14.py",
           "IBTYPE_ISLAND if s.island else IBTYPE_MAINLAND",
           "IBTYPE_ISLAND if s.closed else IBTYPE_MAINLAND",
           "a closed basin's mainland written as an island (IBTYPE 21)", IO, FIRST),
    Mutant("positive-case", "meshviz/core/inputs/ncfind.py",
           'said = attr(var, "positive").lower()',
           'said = attr(var, "positive")',
           'positive = "Down" read as up, the contradiction check silent', (*INPUT, t("test_ncfind.py")), FIRST),
    # ---- metric (eqs 2–7, the safeguards, the projection) -------------------------------------
    Mutant("eq6-sqrt", "meshviz/core/metric/paper.py",
           "p.h_star * np.sqrt(np.maximum(depth, 0.0) / p.D_star)",
           "p.h_star * (np.maximum(depth, 0.0) / p.D_star)",
           "eq. 3 without its square root", METRIC),
    Mutant("cap-dropped", "meshviz/core/metric/paper.py",
           "h_perp = np.maximum(np.minimum(h_par, p.s * lengthscale), h_par / p.max_anisotropy)",
           "h_perp = np.minimum(h_par, p.s * lengthscale)",
           "the anisotropy cap forgotten", METRIC),
    Mutant("eq2-offdiag-sign", "meshviz/core/metric/tensors.py",
           'vx * vy * (a - b), vy * vy * a + vx * vx * b',
           'vx * vy * (b - a), vy * vy * a + vx * vx * b',
           "eq. 2's off-diagonal with the wrong sign: ellipses mirrored", (*METRIC, t("test_tensors.py"))),
    Mutant("grad-east-cos", "meshviz/core/geo/grid.py",
           "east = d_dlam / (n * np.cos(phi))[:, None]", "east = d_dlam / n[:, None]",
           "∂D/∂E without cos φ: east slopes halved at 60°N", METRIC),
    Mutant("jacobian-radius", "meshviz/core/geo/projection.py",
           "dn = 2.0 * np.radians(d) * m  # true metres north",
           "dn = 2.0 * np.radians(d) * n  # true metres north",
           "the north step measured with the prime-vertical radius (0.1 % at 63°N)", METRIC),
    Mutant("quadrature-weights", "meshviz/core/metric/paper.py",
           "w = np.tile(GL_W, k) / k", "w = np.tile(GL_W, k)",
           "composite Gauss weights not divided by the piece count", METRIC + GAUGES),
    Mutant("utm-zone", "meshviz/core/geo/projection.py",
           "zone = min(int((lon + 180.0) // 6.0) + 1, 60)", "zone = min(int((lon + 180.0) // 6.0), 60)",
           "UTM zone off by one", (t("test_projection.py"),) + METRIC),
    # ---- gauges (quality, anisotropy, hydrostatic) -------------------------------------------
    Mutant("beta-min-edge", "meshviz/core/gauges/quality.py",
           "/ (per * b.max(axis=1))", "/ (per * b.min(axis=1))",
           "eq. 8 normalised by the shortest edge", GAUGES),
    Mutant("band-width", "meshviz/core/gauges/quality.py",
           "inside = (self.lengths >= 1 / SQRT2) & (self.lengths <= SQRT2)",
           "inside = (self.lengths >= 0.5) & (self.lengths <= 2.0)",
           "the unit band [1/√2, √2] widened to [½, 2]", GAUGES + (t("test_acceptance.py"),)),
    Mutant("summary-median", "meshviz/core/gauges/quality.py",
           "p1, p5, p50 = np.percentile(values, [1, 5, 50])",
           "p1, p5, p50 = np.percentile(values, [1, 5, 95])",
           "the reported median is the 95th percentile", GAUGES),
    Mutant("implied-factor2", "meshviz/core/gauges/anisotropy.py",
           "m12 = r1x * r1y + r2x * r2y - 0.5 * (r1x * r2y + r2x * r1y)",
           "m12 = r1x * r1y + r2x * r2y - (r1x * r2y + r2x * r1y)",
           "implied metric's cross term without its factor ½ (the closed form's G off-diagonal)", GAUGES),
    Mutant("region-r-p90", "meshviz/core/gauges/anisotropy.py",
           '"r_p99": float(np.percentile(r, 99)),', '"r_p99": float(np.percentile(r, 90)),',
           "the region table's r p99 is the p90", GAUGES + REPORT),
    Mutant("region-depth-or", "meshviz/core/gauges/anisotropy.py",
           "(cs.depth >= lo) & (cs.depth < hi)", "(cs.depth >= lo) | (cs.depth < hi)",
           "the slope's depth band lets every element in", GAUGES + REPORT),
    Mutant("hc-over-max", "meshviz/core/gauges/hydrostatic.py",
           "return (d.max(axis=1) - d.min(axis=1)) / d.mean(axis=1)",
           "return (d.max(axis=1) - d.min(axis=1)) / d.max(axis=1)",
           "eq. 4's HC divided by the deepest node, not the mean", GAUGES),
    Mutant("hc-unfloored", "meshviz/core/gauges/hydrostatic.py",
           "d = floored(depth, depth_min)", "d = depth",
           "HC measured without eq. 5's depth floor", GAUGES),
    Mutant("rx0-mean", "meshviz/core/gauges/hydrostatic.py",
           "np.abs(d[:, a] - d[:, b]) / (d[:, a] + d[:, b])",
           "np.abs(d[:, a] - d[:, b]) / (0.5 * (d[:, a] + d[:, b]))",
           "rx0 over the mean depth instead of the sum (doubled)", GAUGES),
    Mutant("hc-2s", "meshviz/core/gauges/hydrostatic.py",
           '"share_le_2s": float((h <= 2 * s).mean()),', '"share_le_2s": float((h <= s).mean()),',
           "the HC ≤ 2s share computed against s", GAUGES),
    # ---- the coast bound (boundary, coastfit) -------------------------------------------------
    Mutant("boundary-dev-ln2", "meshviz/core/meshing/isobath.py",
           'return np.hypot(*(ap - t[..., None] * ab).T) / np.maximum(ln, 1e-300)',
           'return np.hypot(*(ap - t[..., None] * ab).T) / np.maximum(ln * ln, 1e-300)',
           "first discretisation's deviation over length² (never splits)", COAST),
    Mutant("boundary-2h", "meshviz/core/meshing/boundary.py",
           "bad = np.flatnonzero(worst > hausdorff)", "bad = np.flatnonzero(worst > 2 * hausdorff)",
           "first discretisation refined only beyond twice the bound", COAST),
    Mutant("merge-ignores-bound", "meshviz/core/meshing/boundary.py",
           "ok = (worst[k] <= hausdorff) & (new_len[k] <= LONG)", "ok = new_len[k] <= LONG",
           "short coast edges merged across the Hausdorff bound", COAST),
    Mutant("close-coast-2h", "meshviz/core/meshing/coastfit.py",
           "for k in np.flatnonzero(on)[dev > bound.hausdorff]:",
           "for k in np.flatnonzero(on)[dev > 2 * bound.hausdorff]:",
           "the moving coast repaired only beyond twice the bound", COAST + (t("test_coastfit.py"),)),
    Mutant("snap-forgotten", "meshviz/core/meshing/coastfit.py",
           "    out[movable] = q\n", "",
           "coast vertices never put back on the isobath", COAST),
    # ---- the optimiser's guards --------------------------------------------------------------
    Mutant("guard-slack-precedence", "meshviz/core/meshing/guards.py",
           "(r <= np.maximum(R_SLACK * want_r, r_old))", "(r <= R_SLACK * np.maximum(want_r, r_old))",
           "the slack applied to the old r too: r may grow 20 % a step", GUARD),
    Mutant("guard-h-dropped", "meshviz/core/meshing/guards.py",
           "& (h >= np.minimum(H_SLACK * want_h, h_old))", "",
           "the h⊥ half of the guard forgotten", GUARD),
    Mutant("move-boundary", "meshviz/core/meshing/workmesh.py",
           "return np.flatnonzero((worst < below) & ~self.boundary & touched), worst",
           "return np.flatnonzero((worst < below) & touched), worst",
           "boundary vertices moved, collapsed and searched off the coast", (*GUARD, *SEARCH)),
    Mutant("flip-loses-beta", "meshviz/core/meshing/optimise.py",
           "good = gain > MIN_GAIN", "good = gain > -MIN_GAIN",
           "flips that lower the worst β accepted", GUARD),
    Mutant("moved-lonlat", "meshviz/core/meshing/optimise.py",
           "lonlat[moved] = np.column_stack([lon, lat])", "lonlat[moved] = np.column_stack([lat, lon])",
           "moved vertices' lon/lat swapped", GUARD),
    # ---- tiling -------------------------------------------------------------------------------
    Mutant("bisect-half", "meshviz/core/meshing/partition.py",
           "f = k1 / k\n", "f = 0.5\n",
           "odd tile counts split in halves: unequal work", TILING),
    Mutant("cut-floor", "meshviz/core/meshing/tiling/tiles.py",
           "n = max(1, int(round(cum[-1])))", "n = max(1, int(cum[-1]))",
           "cut edges floored, not rounded, to unit metric length", TILING),
    Mutant("still-inverted", "meshviz/core/meshing/tiling/run.py",
           'still = state.todo[~freed[state.todo]]',
           'still = state.todo[freed[state.todo]]',
           "round 3 works on the freed vertices, not the kept ones", TILING),
    # ---- writers ------------------------------------------------------------------------------
    Mutant("gr3-closed-island", "meshviz/core/io/gr3.py",
           "ISLAND if s.island else LAND", "ISLAND if s.closed else LAND",
           "a closed basin's mainland flagged as an island in hgrid.gr3", IO),
    Mutant("ugrid-face-start", "meshviz/core/io/ugrid.py",
           '("face_nodes", p.triangles, "face"',
           '("face_nodes", p.triangles + 1, "face"',
           "start_index = 1 on the 0-based face array", IO),
    Mutant("ugrid-flag-order", "meshviz/core/io/ugrid.py",
           '"flag_values": np.array([INTERIOR, COAST, OPEN], dtype=np.int8),',
           '"flag_values": np.array([INTERIOR, OPEN, COAST], dtype=np.int8),',
           "UGRID tag values and meanings paired the wrong way round", IO),
    Mutant("2dm-first-negative", "meshviz/core/io/sms2dm.py",
           "ids[-1] = -ids[-1]", "ids[0] = -ids[0]",
           "the 2DM node string's first id negated, not its last", IO),
    Mutant("2dm-z-depth", "meshviz/core/io/sms2dm.py",
           "p.points[:, 1], -depth + 0.0])", "p.points[:, 1], depth + 0.0])",
           "2DM z written as depth (positive down) instead of bed elevation", IO),
    Mutant("fort14-not-closed", "meshviz/core/io/fort14.py",
           'lands = [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes,',
           'lands = [(s.nodes,', "islands not closed by repeating their first node", IO),
    Mutant("strings-orientation", "meshviz/core/geo/nodestrings.py",
           "return np.where(forward[:, None], edges, edges[:, ::-1])",
           "return np.where(backward[:, None], edges, edges[:, ::-1])",
           "boundary strings walked with the water on the right", IO),
    # ---- input checks -------------------------------------------------------------------------
    Mutant("km-ignored", "meshviz/core/inputs/bathymetry.py",
           'scale = metres_per(attr(w.var, "units")) or 1.0',
           'scale = 1.0',
           "a grid in km read as metres", INPUT),
    Mutant("contradiction-silent", "meshviz/core/inputs/ncfind.py",
           'if own is not None and positive != own:',
           'if own is None and positive != own:',
           "--positive contradicting the file accepted", (*INPUT, t("test_ncfind.py"))),
    Mutant("bool-accepted", "meshviz/core/params.py",
           "ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)",
           "ok = isinstance(value, (int, float)) and math.isfinite(value)",
           "h_min = true accepted as 1 m", INPUT),
    Mutant("hausdorff-unchecked", "meshviz/core/params.py",
           '        _positive("hausdorff", self.hausdorff)\n', "",
           "a negative Hausdorff bound accepted", INPUT),
    Mutant("toml-km", "meshviz/core/inputs/units.py",
           '**dict.fromkeys(("km", "kilometre", "kilometres", "kilometer", "kilometers"), 1e3),',
           '**dict.fromkeys(("km", "kilometre", "kilometres", "kilometer", "kilometers"), 1e2),',
           '"6 km" in a parameter file read as 600 m', (*INPUT, t("test_paramfile.py"))),
    # ---- the coast slides --------------------------------------------------------------------
    Mutant("slide-off", "meshviz/core/meshing/coastslide.py",
           "pick = apart(s, tri, first, cnt, np.flatnonzero(~np.isnan(best_f)), best - base)",
           "pick = apart(s, tri, first, cnt, np.flatnonzero(np.isnan(best_f) & False), best - base)",
           "no coast vertex ever slid", SLIDE),
    Mutant("slide-unbounded", "meshviz/core/meshing/coastslide.py",
           "fine &= within_bound(isobath, P[t[ci]], c2, hausdorff) & within_bound(isobath, c2, P[o[ci]], hausdorff)",
           "fine &= True",
           "slides and shifts past the Hausdorff bound (best_places, which they share)",
           (*SLIDE, *SHIFT, t("test_acceptance.py"))),
    Mutant("slide-off-isobath", "meshviz/core/meshing/coastslide.py",
           "P[cand[pick]] = isobath.point_at(ring[pick], start[pick] + best_f[pick] * span[pick])",
           "P[cand[pick]] = isobath.point_at(ring[pick], start[pick] + best_f[pick] * span[pick]) + 1e-3 * np.abs(P[cand[pick]]).max()",
           "a slid vertex left just off the isobath", (*SLIDE, t("test_acceptance.py"))),
    Mutant("slide-unguarded", "meshviz/core/meshing/coastslide.py",
           "fine[j] &= star_keeps_anisotropy(c2[j], ci[j], fan.first, fan.cnt, P[fan.u], P[fan.w], fan.old, M)",
           "fine[j] &= True",
           "slides and shifts past the anisotropy guard (best_places)", (*SLIDE, *SHIFT)),
    Mutant("slide-not-refined", "meshviz/core/meshing/coastslide.py",
           "LEVELS = 2", "LEVELS = 1",
           "only the first, coarse level of places", SLIDE),
    # ---- the coast shifts off the isobath, and the bound that measures them -------------------
    Mutant("shift-off", "meshviz/core/meshing/coastshift.py",
           "pick = apart(s, tri, first, cnt, np.flatnonzero(~np.isnan(best_at[:, 0])), best - base)",
           "pick = apart(s, tri, first, cnt, np.flatnonzero(np.isnan(best_at[:, 0]) & False), best - base)",
           "no coast vertex ever moved off the isobath", (*SHIFT, t("test_acceptance.py"))),
    Mutant("shift-off-arc", "meshviz/core/meshing/coastshift.py",
           "return _on_arc(isobath, c2, ring[ci], start[ci], span[ci])",
           "return np.ones(len(ci), bool)",
           "places nearest another part of the ring taken", SHIFT),
    Mutant("shift-arc-any", "meshviz/core/meshing/coastshift.py",
           "return (r == ring) & (ahead <= np.abs(span))", "return r == ring",
           "any place on the ring counted on the arc", SHIFT),
    Mutant("shift-no-gain", "meshviz/core/meshing/coastshift.py",
           "best = base + MIN_GAIN", "best = base + 1e-9",
           "shifts for any gain, however small", SHIFT),
    Mutant("shift-not-refined", "meshviz/core/meshing/coastshift.py",
           "if level == 0:", "if level == 5:",
           "only the first, coarse level of places", SHIFT),
    Mutant("bound-ends-ignored", "meshviz/core/meshing/isobath.py",
           "out[same] = np.maximum(dev, np.maximum(dist[same], dist[k + same]) / length)",
           "out[same] = dev",
           "a coast vertex's own distance from the isobath not counted", (*SHIFT, t("test_acceptance.py"))),
    Mutant("bound-any-ring", "meshviz/core/meshing/isobath.py",
           "same = np.flatnonzero(ring[:k] == ring[k:])", "same = np.arange(k)",
           "chords between two rings measured on one", (*SHIFT, t("test_isobath.py"))),
    # ---- the patches around the poor elements, meshed again ----------------------------------
    Mutant("rework-no-gain", "meshviz/core/meshing/rework.py",
           "if best is None or best.worst < before + MIN_GAIN:", "if best is None:",
           "a patch kept whatever its worst β", REWORK),
    Mutant("rework-thin-patch", "meshviz/core/meshing/rework.py",
           "np.unique(mesh.triangles[seeds]), layers))", "np.unique(mesh.triangles[seeds]), layers - 1))",
           "one layer fewer around a poor element than said", REWORK),
    Mutant("rework-worse-try", "meshviz/core/meshing/rework.py",
           "(best is None or tried.worst > best.worst)", "(best is None or tried.worst < best.worst)",
           "the worse of the coast-free and coast-held tries kept", (*REWORK, t("test_tail_and_timestep.py"))),
    Mutant("rework-shifts-uncounted", "meshviz/core/meshing/rework.py",
           'info["shifted_new"] += int(best.fit.get("shifted", 0))', "pass",
           "a patch's own coast shifts left out of the report's count", (*REWORK, t("test_acceptance.py"))),
    Mutant("rework-counts-unsaid", "meshviz/core/meshing/rework.py",
           'info["vertices_added"] = mesh.n_vertices - start.n_vertices', 'info["vertices_added"] = 0',
           "the patches' net vertex change left out of the report", (*REWORK, t("test_cmd_mesh.py"))),
    Mutant("rework-one-round", "meshviz/core/meshing/rework.py",
           "for layers in (LAYERS, LAYERS_AGAIN):", "for layers in (LAYERS,):",
           "no larger patch where the first round kept none", REWORK),
    Mutant("rework-unguarded", "meshviz/core/meshing/rework.py",
           "if tried is not None and not tried.keeps:", "if False:",
           "a patch kept however it thins or stretches the slope", REWORK),
    Mutant("rework-guard-best-old", "meshviz/core/meshing/rework.py",
           "(np.full(k, r.max()), np.full(k, h.min()))", "(np.full(k, r.max()), np.full(k, h.max()))",
           "a patch judged against the thickest element it replaces, not the thinnest", REWORK),
    # ---- the searched moves for the tail ------------------------------------------------------
    Mutant("search-off", "meshviz/core/meshing/search.py",
           "good = np.flatnonzero(best_score > worst[cand] + gain_min)",
           "good = np.flatnonzero(best_score > worst[cand] + 1e9)",
           "no searched move ever made", SEARCH),
    Mutant("search-unguarded", "meshviz/core/meshing/search.py",
           "passed = star_keeps_anisotropy(at[kk, vv], vv, first, cnt, Pu, Pw, old, M)",
           "passed = np.ones(len(kk), bool)",
           "searched moves past the anisotropy guard", SEARCH),
    Mutant("search-not-narrowed", "meshviz/core/meshing/search.py",
           "centre, half = best_pos.copy(), half / 3.0", "centre, half = best_pos.copy(), half",
           "the grid never narrowed around the best", SEARCH),
    Mutant("search-any-triangle", "meshviz/core/meshing/search.py",
           "b = np.where(pos, b, -1.0)", "b = np.where(pos | True, b, -1.0)",
           "positions that invert a triangle taken", SEARCH),
    Mutant("search-flag-ignored", "meshviz/core/meshing/optimise.py",
           "    if search:\n        # the tail's collapses",
           "    if True:\n        # the tail's collapses",
           "search=False does not leave the searched moves out", (t("test_optimise.py"),)),
    # ---- the tail collapses --------------------------------------------------------------------
    Mutant("tail-off", "meshviz/core/meshing/refine.py",
           "    return _collapse(s, v, u, gain_of)", "    return 0 * len(v)",
           "no tail collapse ever made", (t("test_refine.py"), t("test_optimise.py"))),
    Mutant("tail-long-unbounded", "meshviz/core/meshing/refine.py",
           "np.where(c.longest <= TAIL_LONG,", "np.where(c.longest <= np.inf,",
           "tail collapses make edges of any length", (t("test_refine.py"),)),
    Mutant("tail-boundary", "meshviz/core/meshing/refine.py",
           "inner = ~s.boundary[v]", "inner = np.ones(len(v), bool)",
           "tail collapses move boundary vertices", (t("test_refine.py"), t("test_optimise.py"))),
    Mutant("tail-longest-of-kept", "meshviz/core/meshing/refine.py",
           "np.where(need & new_edge, l_tu, 0.0)", "np.where(need & ~new_edge, l_tu, 0.0)",
           "the bound read on the kept edges, not the new ones", (t("test_refine.py"),)),
    # ---- what MMG2D is handed (along_factor) -------------------------------------------------
    Mutant("along-ignored", "meshviz/core/meshing/passes.py",
           "tensor = handed(metric.tensor_at(mesh.points), p.along_factor)",
           "tensor = metric.tensor_at(mesh.points)",
           "the pass loop hands MMG2D the metric itself whatever along_factor says", (t("test_mmg.py"),)),
    Mutant("along-both-sizes", "meshviz/core/meshing/mmg.py",
           "np.maximum(h_long / along_factor, h_short), h_short)",
           "np.maximum(h_long / along_factor, h_short), h_short / along_factor)",
           "h⊥ divided too (the elements thinner than the metric asks)", (t("test_mmg.py"),)),
    Mutant("along-no-floor", "meshviz/core/meshing/mmg.py",
           "np.maximum(h_long / along_factor, h_short), h_short)",
           "h_long / along_factor, h_short)",
           "h∥ divided below h⊥ where r < along_factor (the axes swapped)", (t("test_mmg.py"),)),
    Mutant("along-warm-ignored", "meshviz/core/meshing/warm.py",
           "tensor = handed(metric.tensor_at(mesh.points), p.along_factor)",
           "tensor = metric.tensor_at(mesh.points)",
           "the warm coarsening pass hands MMG2D the metric itself", (t("test_mmg.py"),)),
    Mutant("view-searches", "meshviz/core/remesh.py",
           "search=False)", "search=True)",
           "the view-first preview runs the searched moves", (t("test_remesh_view.py"),)),
)

#: The kinds of bug a reviewer found that every test passed, one mutant each.
REVIEW: tuple[Mutant, ...] = (
    Mutant("survey-km-as-m", "meshviz/core/inputs/survey.py",
           '    values = np.asarray(values, float) * scale\n',
           '    values = np.asarray(values, float)\n',
           "a survey whose x/y are in km read as metres (placed 1000× too small)",
           (t("test_survey.py"), t("test_mosaic.py")), "review"),
    Mutant("survey-coarser-step", "meshviz/core/inputs/survey.py",
           's.crs, min(s.dx, s.dy), window)',
           's.crs, max(s.dx, s.dy), window)',
           "a survey resampled at its coarser spacing, losing detail along the finer axis",
           (t("test_survey.py"), t("test_mosaic.py")), "review"),
    Mutant("survey-dxdy-swapped", "meshviz/core/inputs/survey.py",
           'str(path), name), s.crs, (s.dx, s.dy)',
           'str(path), name), s.crs, (s.dy, s.dx)',
           "a survey's (dx, dy) swapped in the report and the patch decision",
           (t("test_survey.py"), t("test_mosaic.py")), "review"),
    Mutant("domain-tag-zero", "meshviz/core/inputs/domainfile.py",
           "f.is_integer() and f > 0)", "f.is_integer() and f >= 0)",
           "a domain-file tag 0 accepted (tags must be positive)", (t("test_domainfile.py"),), "review"),
    Mutant("domain-missing-unfloored", "meshviz/core/inputs/domainfile.py",
           "dry = inside & ~(z < 0)", "dry = inside & (z >= 0)",
           "missing bathymetry inside a domain no longer floored at depth_min",
           (t("test_domainfile.py"),), "review"),
    Mutant("warm-halving", "meshviz/core/meshing/warm.py",
           "if not (1.0 / MAX_RATIO <= new / old <= MAX_RATIO):", "if not (new / old <= MAX_RATIO):",
           "a warm remesh attempted even when the element count halves",
           (t("test_remesh.py"), t("test_warm.py")), "review"),
    Mutant("warm-constituent", "meshviz/core/meshing/warm.py",
           "(t0.enabled, t0.path, t0.format, t0.constituent) != (t1.enabled, t1.path, t1.format, t1.constituent)",
           "(t0.enabled, t0.path, t0.format) != (t1.enabled, t1.path, t1.format)",
           "a changed tidal constituent no longer forcing a cold run",
           (t("test_remesh.py"), t("test_warm.py")), "review"),
    Mutant("atomic-interrupt-left", "meshviz/core/io/atomic.py",
           "    except BaseException as exc:\n        try:\n            tmp.unlink",
           "    except Exception as exc:\n        try:\n            tmp.unlink",
           "Ctrl-C or SIGTERM during a write leaving the .tmp file",
           (t("test_atomic.py"), "tests/cli/test_cmd_signals.py"), "review"),
    Mutant("strings-sw-start", "meshviz/core/geo/nodestrings.py",
           "return dx * dx + (y.max() - y) ** 2", "return dx * dx + (y - y.min()) ** 2",
           "the boundary walk starting at the south-west corner instead of the north-west",
           (t("test_nodestrings.py"), t("test_model_formats.py")), "review"),
    Mutant("islands-smallest-first", "meshviz/core/geo/nodestrings.py",
           "islands.sort(key=lambda r: -len(r[0]))", "islands.sort(key=lambda r: len(r[0]))",
           "island strings listed smallest first instead of largest first",
           (t("test_nodestrings.py"), t("test_model_formats.py")), "review"),
    Mutant("prism-sigma-column-major", "meshviz/core/extrude.py",
           '"sigma": np.repeat(prisms.sigma, prisms.n_surface)', '"sigma": np.tile(prisms.sigma, prisms.n_surface)',
           "prism σ point data laid out column-major (a wrong σ at each node)",
           (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "review"),
    Mutant("rx0-no-abs", "meshviz/core/gauges/hydrostatic.py",
           "np.abs(d[:, a] - d[:, b]) / (d[:, a] + d[:, b])", "(d[:, a] - d[:, b]) / (d[:, a] + d[:, b])",
           "rx0 without its absolute value (edges sloping one way not counted)",
           (t("test_hydrostatic.py"),), "review"),
    Mutant("coast-lakes-added", "meshviz/core/inputs/coastline.py",
           "               - sum(geodesic_area(*np.asarray(h.coords)[:-1].T) for h in p.interiors)",
           "               + sum(geodesic_area(*np.asarray(h.coords)[:-1].T) for h in p.interiors)",
           "a coastline's land area adding its lakes instead of subtracting them",
           (t("test_coastline.py"),), "review"),
    Mutant("gap-no-cos", "meshviz/core/inputs/coastline.py",
           "math.hypot((b[0] - a[0]) * math.cos(mid), b[1] - a[1])", "math.hypot(b[0] - a[0], b[1] - a[1])",
           "the coastline gap width ignoring cos(latitude)", (t("test_coastline.py"),), "review"),
    Mutant("tiles-floored", "meshviz/core/meshing/tiling/plan.py",
           "return max(2, int(round(predicted / tp.tile_elements)))",
           "return max(2, int(predicted / tp.tile_elements))",
           "the automatic tile count floored instead of rounded", (t("test_plan.py"), t("test_tiling.py")), "review"),
    Mutant("band-one-narrower", "meshviz/core/meshing/tiling/run.py",
           'layers_from(tri, len(pts), todo, tp.band_layers)',
           'layers_from(tri, len(pts), todo, tp.band_layers - 1)',
           "the element band around seams one layer narrower than asked",
           (t("test_run.py"), t("test_tiling.py")), "review"),
    Mutant("cfl-share-of-wet", "meshviz/core/gauges/cfl.py",
           '"near_limit_share": near.size / m,', '"near_limit_share": near.size / wet.size,',
           "the CFL near_limit_share divided by the wet elements instead of all elements",
           (t("test_cfl.py"),), "review"),
    Mutant("region-p5-in-metres", "meshviz/core/gauges/anisotropy.py",
           '"h_perp_p5_km": float(np.percentile(h_perp, 5) / 1e3),',
           '"h_perp_p5_km": float(np.percentile(h_perp, 5)),',
           "the region table's h_perp_p5_km reported in metres", (t("test_anisotropy.py"),), "review"),
)

#: Written the way a reviewer writes them, across the modules; their survivors were killed by
#: new tests.
SWEEP: tuple[Mutant, ...] = (
    # ---- time step (cfl) ----------------------------------------------------------------------
    Mutant("cfl-shallowest", "meshviz/core/gauges/cfl.py",
           "deepest = np.maximum(np.asarray(depth, float)[triangles].max(axis=1), 0.0)",
           "deepest = np.maximum(np.asarray(depth, float)[triangles].min(axis=1), 0.0)",
           "Δt_e from the shallowest vertex, not the deepest", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-longest-edge", "meshviz/core/gauges/cfl.py",
           "shortest = length[index].min(axis=1)", "shortest = length[index].max(axis=1)",
           "Δt_e from the longest edge", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-courant-inverted", "meshviz/core/gauges/cfl.py",
           '"courant_max": float(dt) / steps.dt_max,', '"courant_max": steps.dt_max / float(dt),',
           "the largest Courant number at --dt inverted", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-limiting-unsorted", "meshviz/core/gauges/cfl.py",
           "return sel[np.argsort(self.dt[sel], kind=\"stable\")]", "return sel",
           "the limiting elements not listed smallest Δt first (as documented)", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-regions-smallest-first", "meshviz/core/gauges/cfl.py",
           "for grp in np.argsort(-sizes, kind=\"stable\")[:limit]:",
           "for grp in np.argsort(sizes, kind=\"stable\")[:limit]:",
           "CFL regions listed smallest first", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-over1-share-wet", "meshviz/core/gauges/cfl.py",
           '"over_1_share": over.size / m,', '"over_1_share": over.size / wet.size,',
           "the share over Courant 1 divided by the wet elements", (t("test_cfl.py"),), "sweep"),
    # ---- mosaic --------------------------------------------------------------------------------
    Mutant("mosaic-slope-power", "meshviz/core/inputs/mosaic.py",
           "return 30.0 * t * t * (1.0 - t) ** 2", "return 30.0 * t * (1.0 - t) ** 2",
           "the smoothstep's slope S' wrong (∇D across a seam)", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-weights-not-reduced", "meshviz/core/inputs/mosaic.py",
           "                weights[:i, sel] *= 1.0 - ws[:, 0]\n", "",
           "the lower sources' weights not reduced: the W_i no longer sum to 1", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-grad-blend-sign", "meshviz/core/inputs/mosaic.py",
           "+ (di - d0)[:, None] * gw[sel]", "+ (d0 - di)[:, None] * gw[sel]",
           "the weight's gradient term of ∇D with the wrong sign", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-inset-one", "meshviz/core/inputs/mosaic.py",
           "inset = INSET_DIAGONALS * src.diagonal_m", "inset = src.diagonal_m",
           "the seam's inset one cell diagonal instead of two", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-blend-km", "meshviz/core/inputs/mosaic.py",
           '"blend_km": float(blend) / 1e3,', '"blend_km": float(blend),',
           "the report's blend_km in metres", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-source-zero-based", "meshviz/core/inputs/mosaic.py",
           "return (best + 1).astype(np.int8), table", "return best.astype(np.int8), table",
           "the vertices' source index 0-based (documented 1-based)", (t("test_mosaic.py"),), "sweep"),
    # ---- survey --------------------------------------------------------------------------------
    Mutant("survey-rows-upside-down", "meshviz/core/inputs/survey.py",
           '_file_slice(s.y.size, j0, j1, s.yflip), s.yflip))',
           '_file_slice(s.y.size, j0, j1, s.yflip), False))',
           "a north-up survey read upside down", (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    Mutant("survey-sign", "meshviz/core/inputs/survey.py",
           'sign = -1.0 if direction(s.var, path, positive)[0] == "down" else 1.0',
           'sign = -1.0 if direction(s.var, path, positive)[0] == "up" else 1.0',
           "a survey's depths read as heights", (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    Mutant("survey-window-y-from-x", "meshviz/core/inputs/survey.py",
           'j1 = min(int(np.searchsorted(s.y, np.nanmax(by))) + 2, s.y.size)',
           'j1 = min(int(np.searchsorted(s.y, np.nanmax(bx))) + 2, s.y.size)',
           "the bbox window's north row found from the eastings", (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    # ---- domain files --------------------------------------------------------------------------
    Mutant("domain-islands-smallest", "meshviz/core/inputs/domainfile.py",
           "key=lambda r: -r.area))", "key=lambda r: r.area))",
           "a domain's islands not ordered largest first", (t("test_domainfile.py"),), "sweep"),
    Mutant("domain-open-coast-swapped", "meshviz/core/inputs/domainfile.py",
           "kinds = np.where(np.isin(tags, list(open_tags)), OPEN, COAST).astype(np.int8)",
           "kinds = np.where(np.isin(tags, list(open_tags)), COAST, OPEN).astype(np.int8)",
           "the --open-tags pieces made coast and the rest open", (t("test_domainfile.py"),), "sweep"),
    Mutant("domain-reversed-tags", "meshviz/core/inputs/domainfile.py",
           "return xy[::-1].copy(), np.roll(tags[::-1], -1)", "return xy[::-1].copy(), tags[::-1]",
           "a reversed loop's segment tags shifted by one segment", (t("test_domainfile.py"),), "sweep"),
    # ---- segments and node strings ------------------------------------------------------------
    Mutant("side-no-cos", "meshviz/core/geo/segments.py",
           "c = np.cos(np.radians(lat))", "c = np.ones_like(lat)",
           "the nearest bbox side found without cos(lat)", (t("test_segments.py"),), "sweep"),
    Mutant("segment-closed-length", "meshviz/core/geo/segments.py",
           "nodes = np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes", "nodes = s.nodes",
           "a closed string's length without its closing edge", (t("test_segments.py"),), "sweep"),
    Mutant("open-strings-unsorted", "meshviz/core/geo/nodestrings.py",
           "    open_strings.sort(key=lambda s: s.label)\n", "",
           "open strings in walk order, not by label first", (t("test_nodestrings.py"),), "sweep"),
    # ---- warm remesh ---------------------------------------------------------------------------
    Mutant("warm-doubling", "meshviz/core/meshing/warm.py",
           "if not (1.0 / MAX_RATIO <= new / old <= MAX_RATIO):", "if not (1.0 / MAX_RATIO <= new / old):",
           "a warm remesh attempted when the element count more than doubles",
           (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("warm-tide-path", "meshviz/core/meshing/warm.py",
           "(t0.enabled, t0.path, t0.format, t0.constituent) != (t1.enabled, t1.path, t1.format, t1.constituent)",
           "(t0.enabled, t0.format, t0.constituent) != (t1.enabled, t1.format, t1.constituent)",
           "another tidal file no longer forcing a cold run", (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    # ---- plausibility --------------------------------------------------------------------------
    Mutant("plausible-edge-flagged", "meshviz/core/inputs/plausible.py",
           "if (b.low is not None and v < b.low) or (b.high is not None and v > b.high):",
           "if (b.low is not None and v <= b.low) or (b.high is not None and v > b.high):",
           "a value exactly on a plausible bound flagged", (t("test_plausible.py"),), "sweep"),
    Mutant("plausible-km-text", "meshviz/core/inputs/plausible.py",
           'return f"{v / 1000:g} km"', 'return f"{v:g} km"',
           "the warning's bound written as 1e+06 km for 1000 km", (t("test_plausible.py"),), "sweep"),
    # ---- lock and atomic writes ---------------------------------------------------------------
    Mutant("lock-shared", "meshviz/core/io/lock.py",
           "fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)", "fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)",
           "a shared lock: two runs write into one --out", (t("test_lock.py"), "tests/cli/test_cmd_signals.py"), "sweep"),
    Mutant("lock-file-left", "meshviz/core/io/lock.py",
           "            os.unlink(path)\n", "            pass\n",
           "the lock file left in --out after the run", (t("test_lock.py"), "tests/cli/test_cmd_signals.py"), "sweep"),
    Mutant("atomic-copy-not-rename", "meshviz/core/io/atomic.py",
           "        _fsync(tmp)\n        os.replace(tmp, path)",
           "        _fsync(tmp)\n        shutil.copyfile(tmp, path)",
           "the temporary file copied, not renamed: a .tmp left beside every output",
           (t("test_atomic.py"),), "sweep"),
    Mutant("atomic-undo-deletes", "meshviz/core/io/atomic.py",
           "                    os.replace(backup, dst)", "                    dst.unlink()",
           "a failed set of renames deletes the old files instead of restoring them",
           (t("test_atomic.py"),), "sweep"),
    Mutant("stale-stage-live", "meshviz/core/io/atomic.py",
           "if pid.isdigit() and _alive(int(pid)):", "if pid.isdigit() and not _alive(int(pid)):",
           "a live writer's private directory removed, a dead one's kept", (t("test_atomic.py"),), "sweep"),
    # ---- writers -------------------------------------------------------------------------------
    Mutant("grd-zero-based-elements", "meshviz/core/io/grd.py",
           "np.full(m, 3), *(triangles + 1).T]", "np.full(m, 3), *triangles.T]",
           "fort.14 / gr3 elements 0-based", (t("test_model_formats.py"),), "sweep"),
    Mutant("grd-ne-np-swapped", "meshviz/core/io/grd.py",
           'f.write(f"{title}\\n{m} {n}\\n".encode())', 'f.write(f"{title}\\n{n} {m}\\n".encode())',
           "fort.14 / gr3 header NP NE instead of NE NP", (t("test_model_formats.py"),), "sweep"),
    Mutant("gr3-ll-swapped", "meshviz/core/io/gr3.py",
           "p.lonlat if lonlat else p.points", "p.points if lonlat else p.lonlat",
           "hgrid.gr3 in degrees and hgrid.ll in metres", (t("test_model_formats.py"),), "sweep"),
    Mutant("min-depth-as-max", "meshviz/core/io/payload.py",
           "np.maximum(depth, self.min_depth)", "np.minimum(depth, self.min_depth)",
           "model depths capped at min_depth instead of floored", (t("test_payload.py"), t("test_model_formats.py")), "sweep"),
    Mutant("2dm-open-strings", "meshviz/core/io/sms2dm.py",
           "                if s.closed:\n                    ids = np.append(ids, ids[0])\n", "",
           "2DM islands not closed", (t("test_model_formats.py"),), "sweep"),
    # ---- tides ---------------------------------------------------------------------------------
    Mutant("ellipse-no-conj", "meshviz/core/metric/tides/ellipse.py",
           "wm = 0.5 * np.conj(u - 1j * v)", "wm = 0.5 * (u - 1j * v)",
           "the clockwise rotary component without its conjugate", (t("test_ellipse.py"), t("test_tides_metric.py")), "sweep"),
    Mutant("ellipse-incl-diff", "meshviz/core/metric/tides/ellipse.py",
           "incl = 0.5 * (ep + em)", "incl = 0.5 * (ep - em)",
           "the inclination from the difference of the phases", (t("test_ellipse.py"), t("test_tides_metric.py")), "sweep"),
    Mutant("covariance-no-conj", "meshviz/core/metric/tides/ellipse.py",
           "(u * np.conj(v)).real", "(u * v).real",
           "⟨u v⟩ without the conjugate", (t("test_ellipse.py"), t("test_tides_metric.py")), "sweep"),
    Mutant("axes-no-two", "meshviz/core/metric/tides/ellipse.py",
           "return np.sqrt(2.0 * np.maximum(hi, 0.0)), np.sqrt(2.0 * lo), direction",
           "return np.sqrt(np.maximum(hi, 0.0)), np.sqrt(lo), direction",
           "the semi-axes from the covariance without the factor 2", (t("test_ellipse.py"), t("test_tides_metric.py")), "sweep"),
    Mutant("shelf-weight-linear", "meshviz/core/metric/tides/tidalmetric.py",
           "return t * t * (3.0 - 2.0 * t)", "return t * (3.0 - 2.0 * t)",
           "the shelf blend not a smoothstep (1 before its end)", (t("test_tidalmetric.py"), t("test_tides_metric.py")), "sweep"),
    # ---- extrude -------------------------------------------------------------------------------
    Mutant("prism-sigma-upside-down", "meshviz/core/extrude.py",
           "z = -(1.0 - sigma)[:, None] * D[None, :]", "z = -sigma[:, None] * D[None, :]",
           "σ = 0 at the surface instead of the seabed", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("prism-depth-repeat", "meshviz/core/extrude.py",
           '"depth": np.tile(prisms.depth, prisms.levels + 1)', '"depth": np.repeat(prisms.depth, prisms.levels + 1)',
           "prism depth point data laid out column-major", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("prism-thickness-max", "meshviz/core/extrude.py",
           "thickness = dsig[k] * D[t].mean(axis=1)", "thickness = dsig[k] * D[t].max(axis=1)",
           "a wedge's thickness from its deepest column", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("sigma-stretch-norm", "meshviz/core/extrude.py",
           "return np.sinh(stretch * t) / np.sinh(stretch)", "return np.sinh(stretch * t) / stretch",
           "stretched σ-levels not ending at 1", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("prism-hc-repeat", "meshviz/core/extrude.py",
           'cell_data["hc_over_s"] = np.tile(np.asarray(hc_over_s, float), prisms.levels)',
           'cell_data["hc_over_s"] = np.repeat(np.asarray(hc_over_s, float), prisms.levels)',
           "HC/s cell data laid out column-major", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    # ---- anisotropy and hydrostatic consistency -----------------------------------------------
    Mutant("region-lat-typo", "meshviz/core/gauges/anisotropy.py",
           "sel = (clon >= w) & (clon <= e) & (clat >= s) & (clat <= n) & (cs.depth >= lo)",
           "sel = (clon >= w) & (clon <= e) & (clat >= s) & (clat <= e) & (cs.depth >= lo)",
           "the region's north edge read from its east one", (t("test_anisotropy.py"),), "sweep"),
    Mutant("sizes-not-unprojected", "meshviz/core/gauges/anisotropy.py",
           "    if jac is not None:\n        t = unproject(t, jac)\n", "",
           "realised sizes in projected, not true, metres", (t("test_anisotropy.py"),), "sweep"),
    Mutant("hc-bands-floored", "meshviz/core/gauges/hydrostatic.py",
           "mean_d = depth[triangles].mean(axis=1)", "mean_d = d[triangles].mean(axis=1)",
           "the depth bands by the floored depth, not the true one", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("floored-share-all", "meshviz/core/gauges/hydrostatic.py",
           "touches_floor = (depth[triangles] < depth_min).any(axis=1)",
           "touches_floor = (depth[triangles] < depth_min).all(axis=1)",
           "the floored share counts elements with every node floored", (t("test_hydrostatic.py"),), "sweep"),
    # ---- boundary, coastline, bathymetry ------------------------------------------------------
    Mutant("boundary-long-merge", "meshviz/core/meshing/boundary.py",
           "SHORT, LONG = 0.5, 1.3", "SHORT, LONG = 0.5, 2.0",
           "coast edges merged up to metric length 2", (t("test_boundary.py"),), "sweep"),
    Mutant("coast-land-class-swapped", "meshviz/core/inputs/coastline.py",
           "land = candidate if _land_fraction(candidate, bathymetry) >= \\",
           "land = candidate if _land_fraction(candidate, bathymetry) <= \\",
           "coastline lines: land and water swapped", (t("test_coastline.py"),), "sweep"),
    Mutant("snap-min", "meshviz/core/inputs/coastline.py",
           "return max(dlon * _KM_PER_DEG * math.cos(math.radians(mid)), dlat * _KM_PER_DEG)",
           "return min(dlon * _KM_PER_DEG * math.cos(math.radians(mid)), dlat * _KM_PER_DEG)",
           "the default snap distance the smaller grid spacing", (t("test_coastline.py"),), "sweep"),
    Mutant("km-spelling", "meshviz/core/inputs/units.py",
           '**dict.fromkeys(("km", "kilometre", "kilometres", "kilometer", "kilometers"), 1e3),',
           '**dict.fromkeys(("km", "kilometer", "kilometers"), 1e3),',
           'a grid in "kilometres" read as metres', (t("test_bathymetry.py"), t("test_survey.py"), t("test_units.py")), "sweep"),
    # ---- tiling, partition, submesh -----------------------------------------------------------
    Mutant("tiles-most", "meshviz/core/meshing/tiling/plan.py",
           "most = max(1, int(predicted // MIN_TILE_ELEMENTS))",
           "most = max(1, int(predicted // MIN_TILE_ELEMENTS) + 1)",
           "--tiles lowered to one tile more than the elements allow", (t("test_plan.py"),), "sweep"),
    Mutant("seam-reach-one", "meshviz/core/meshing/tiling/seams.py",
           "out[s:s + len(xy)] = d < reach * h", "out[s:s + len(xy)] = d < h",
           "the seam gauges' band one h wide instead of reach·h", (t("test_seams.py"),), "sweep"),
    Mutant("snap-far-vertex", "meshviz/core/meshing/tiling/tiles.py",
           "for near in ((va, vb) if t < 0.5 else (vb, va)):", "for near in ((vb, va) if t < 0.5 else (va, vb)):",
           "a cut end snapped to the farther vertex of the boundary edge", (t("test_tiles.py"), t("test_tiling.py")), "sweep"),
    Mutant("bisect-short-axis", "meshviz/core/meshing/partition.py",
           "axis = 0 if (x1 - x0) >= (y1 - y0) else 1", "axis = 0 if (x1 - x0) < (y1 - y0) else 1",
           "boxes bisected across their short side", (t("test_partition.py"), t("test_tiling.py")), "sweep"),
    Mutant("bisect-drops-on-cut", "meshviz/core/meshing/partition.py",
           "right = idx[v >= at]", "right = idx[v > at]",
           "points exactly on a cut dropped from both boxes", (t("test_partition.py"), t("test_tiling.py")), "sweep"),
    Mutant("layers-one-fewer", "meshviz/core/meshing/submesh.py",
           "    for _ in range(layers):\n", "    for _ in range(layers - 1):\n",
           "layers_from one element layer short", (t("test_submesh.py"), t("test_run.py")), "sweep"),
    Mutant("submesh-interface-coast", "meshviz/core/meshing/submesh.py",
           "tags = np.array([bkeys.get(int(x), INTERFACE) for x in uk[cnt == 1]], np.int8)",
           "tags = np.array([bkeys.get(int(x), 1) for x in uk[cnt == 1]], np.int8)",
           "a sub-mesh's cut edges tagged coast", (t("test_submesh.py"), t("test_tiling.py")), "sweep"),
    # ---- the CLI's summary ---------------------------------------------------------------------
    Mutant("summary-spacing-swapped", "meshviz/cli/summary.py",
           'return f"{dx:.0f} × {dy:.0f} m" if max(dx, dy) < 2000 else f"{dx / 1e3:.1f} × {dy / 1e3:.1f} km"',
           'return f"{dy:.0f} × {dx:.0f} m" if max(dx, dy) < 2000 else f"{dx / 1e3:.1f} × {dy / 1e3:.1f} km"',
           "a source's spacing printed dy × dx", (t("test_summary.py"),), "sweep"),
    # ---- a second sweep, the same modules ----------------------------------------------------
    Mutant("cfl-arc-twelfth", "meshviz/core/gauges/cfl.py",
           "chord * (1.0 + chord * chord * inv_r * inv_r / 24.0)", "chord * (1.0 + chord * chord * inv_r * inv_r / 12.0)",
           "the chord-to-arc correction doubled", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-element-hperp-m", "meshviz/core/gauges/cfl.py",
           '"h_perp_km": float(h_perp[0] / 1e3)', '"h_perp_km": float(h_perp[0])',
           "the limiting element's h⊥ in metres under a _km key", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-dry-count", "meshviz/core/gauges/cfl.py",
           '"dry_elements": int(m - wet.size),', '"dry_elements": int(wet.size),',
           "the dry elements counted as the wet ones", (t("test_cfl.py"),), "sweep"),
    Mutant("cfl-g-standard", "meshviz/core/metric/timestep.py",
           'G = 9.81\n',
           'G = 9.80665\n',
           "g taken as standard gravity, not the documented 9.81", (t("test_cfl.py"), t("test_timestep.py")), "sweep"),
    Mutant("mosaic-once-for-all", "meshviz/core/inputs/mosaic.py",
           "    if len(values) <= 1:\n        return (values or [None]) * n",
           "    if len(values) < 1:\n        return (values or [None]) * n",
           "a --positive given once no longer applying to every source", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-blend-finer", "meshviz/core/inputs/mosaic.py",
           "return BLEND_CELLS * max(s.cell_m for s in sources[:i + 1])",
           "return BLEND_CELLS * min(s.cell_m for s in sources[:i + 1])",
           "the default band from the finer grid, not the coarser", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-index-zero", "meshviz/core/inputs/mosaic.py",
           '"index": index + 1,', '"index": index,',
           "report.json's source index 0-based", (t("test_mosaic.py"), t("test_survey.py")), "sweep"),
    Mutant("survey-widest-lat", "meshviz/core/inputs/survey.py",
           "near_equator = 0.0 if s <= 0.0 <= n else min(abs(s), abs(n))",
           "near_equator = 0.0 if s <= 0.0 <= n else max(abs(s), abs(n))",
           "the lon step from the latitude farthest from the equator (coarser there)",
           (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    Mutant("domain-floor-inside-only", "meshviz/core/inputs/domainfile.py",
           "near = shapely.buffer(poly, 1.5 * cell)", "near = shapely.buffer(poly, -1.5 * cell)",
           "land within a cell of the domain's edge not floored", (t("test_domainfile.py"),), "sweep"),
    Mutant("domain-densify-coarse", "meshviz/core/inputs/domainfile.py",
           "step = None if bathymetry is None else float(min(np.median(np.diff(bathymetry.lon)),",
           "step = None if bathymetry is None else float(max(np.median(np.diff(bathymetry.lon)),",
           "domain sides densified at the coarser node spacing", (t("test_domainfile.py"),), "sweep"),
    Mutant("side-south-north", "meshviz/core/geo/segments.py",
           "d = np.stack([np.abs(lon - w) * c, np.abs(lat - s), np.abs(lon - e) * c, np.abs(lat - n)])",
           "d = np.stack([np.abs(lon - w) * c, np.abs(lat - n), np.abs(lon - e) * c, np.abs(lat - s)])",
           "open-south and open-north swapped", (t("test_segments.py"),), "sweep"),
    Mutant("segment-start-latlon", "meshviz/core/geo/segments.py",
           '"start": [float(lon[0]), float(lat[0])],', '"start": [float(lat[0]), float(lon[0])],',
           "a segment's start written lat, lon", (t("test_segments.py"),), "sweep"),
    Mutant("warm-changed-tenfold", "meshviz/core/meshing/warm.py",
           "CHANGED = 0.03\n", "CHANGED = 0.3\n",
           "vertices counted as changed only beyond 30 %", (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("warm-change-sqrt", "meshviz/core/meshing/warm.py",
           "return np.expm1(0.5 * np.maximum(np.abs(np.log(lo)), np.abs(np.log(hi))))",
           "return np.expm1(np.maximum(np.abs(np.log(lo)), np.abs(np.log(hi))))",
           "a metric's length change without the square root of its eigenvalues",
           (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("plausible-h-min-100", "meshviz/core/inputs/plausible.py",
           'Bound("metric", "h_min", 10.0, 1e6, "m", _SIZE),', 'Bound("metric", "h_min", 100.0, 1e6, "m", _SIZE),',
           "a harbour model's 50 m h_min called implausible", (t("test_plausible.py"),), "sweep"),
    Mutant("lock-errno", "meshviz/core/io/lock.py",
           "if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):", "if exc.errno in (errno.EACCES,):",
           "a busy --out reported as a lock failure, not as another run", (t("test_lock.py"),), "sweep"),
    Mutant("lock-inode", "meshviz/core/io/lock.py",
           "same = os.fstat(fd).st_ino == os.stat(path).st_ino", "same = os.fstat(fd).st_ino != os.stat(path).st_ino",
           "the lock taken on a replaced file, or never", (t("test_lock.py"),), "sweep"),
    Mutant("lock-no-truncate", "meshviz/core/io/lock.py",
           "        os.ftruncate(fd, 0)\n", "",
           "the lock file keeps a dead owner's pid beside the new one", (t("test_lock.py"),), "sweep"),
    Mutant("stage-stale-kept", "meshviz/core/io/atomic.py",
           "    remove_stale_stages(out)\n    stage = out", "    stage = out",
           "a killed run's private directory never removed", (t("test_atomic.py"), "tests/cli/test_cmd_signals.py"), "sweep"),
    Mutant("fort14-open-type", "meshviz/core/io/fort14.py",
           "IBTYPEE_OPEN = 0\n", "IBTYPEE_OPEN = 1\n",
           "fort.14's open boundaries written IBTYPEE 1", (t("test_model_formats.py"),), "sweep"),
    Mutant("gr3-flags-swapped", "meshviz/core/io/gr3.py",
           "LAND, ISLAND = 0, 1\n", "LAND, ISLAND = 1, 0\n",
           "hgrid.gr3's land and island flags swapped", (t("test_model_formats.py"),), "sweep"),
    Mutant("vtu-wedge-type", "meshviz/core/io/vtu.py",
           '"hexahedron": 12, "wedge": 13, "pyramid": 14}', '"hexahedron": 12, "wedge": 14, "pyramid": 13}',
           "VTK wedge and pyramid cell types swapped", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py", t("test_io.py")), "sweep"),
    Mutant("section-unsorted", "meshviz/core/extrude.py",
           "    order = np.argsort(tlo, kind=\"stable\")\n", "    order = np.arange(len(tlo))\n",
           "a section's quads not in order along it", (t("test_extrude.py"),), "sweep"),
    Mutant("depth-from-bathy-sign", "meshviz/core/extrude.py",
           "return np.maximum(-f(np.column_stack([lat, lon])), 0.0)", "return np.maximum(f(np.column_stack([lat, lon])), 0.0)",
           "extrude's depths from the bathymetry as heights", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("surface-start-index", "meshviz/core/extrude.py",
           'faces = faces - int(getattr(fv, "start_index", 0))', 'faces = faces + int(getattr(fv, "start_index", 0))',
           "a 1-based UGRID surface read off by two", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("column-hc-unfloored", "meshviz/core/extrude.py",
           "floored(np.asarray(depth, float), depth_min)", "np.asarray(depth, float)",
           "the prisms' HC/s without eq. 5's depth floor", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("aniso-sizes-swapped", "meshviz/core/gauges/anisotropy.py",
           "    h_long, h_short, _ = sizes(t)\n", "    h_short, h_long, _ = sizes(t)\n",
           "realised h∥ and h⊥ swapped", (t("test_anisotropy.py"),), "sweep"),
    Mutant("hc-p99-p95", "meshviz/core/gauges/hydrostatic.py",
           '"hc_p99": float(np.percentile(h, 99)),', '"hc_p99": float(np.percentile(h, 95)),',
           "the report's HC p99 is the p95", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("boundary-run-floor", "meshviz/core/meshing/boundary.py",
           "    n = max(min_edges, int(round(cum[-1])))\n", "    n = max(min_edges, int(cum[-1]))\n",
           "a coast run cut into floor(length) edges, not the nearest count", (t("test_boundary.py"),), "sweep"),
    Mutant("boundary-island-one-edge", "meshviz/core/meshing/boundary.py",
           "_run_params(poly, metric, hausdorff, 3 if len(runs) == 1 else 1)])",
           "_run_params(poly, metric, hausdorff, 1)])",
           "a ring of one run (an island) allowed fewer than 3 edges", (t("test_boundary.py"),), "sweep"),
    Mutant("gap-disc-no-cell", "meshviz/core/inputs/coastline.py",
           "radius = (0.5 * g.km + cell) / _KM_PER_DEG", "radius = (0.5 * g.km) / _KM_PER_DEG",
           "the isobath's circle across a wide gap one cell too small", (t("test_coastline.py"),), "sweep"),
    Mutant("threshold-inclusive", "meshviz/core/meshing/tiling/plan.py",
           "    if predicted < tp.threshold:\n        return 1", "    if predicted <= tp.threshold:\n        return 1",
           "a mesh predicted exactly at the threshold not tiled", (t("test_plan.py"),), "sweep"),
    Mutant("split-too-few", "meshviz/core/meshing/partition.py",
           "if k <= 1 or len(elements) < 2 * k:", "if k <= 1 or len(elements) < k:",
           "parts of a single element made", (t("test_partition.py"),), "sweep"),
    Mutant("merge-tight", "meshviz/core/meshing/submesh.py",
           "tol = 1e-7 * max(float(np.ptp(fx[:, 0])), float(np.ptp(fx[:, 1])), 1.0)",
           "tol = 1e-13 * max(float(np.ptp(fx[:, 0])), float(np.ptp(fx[:, 1])), 1.0)",
           "MMG2D's round-off on required vertices refused as a move", (t("test_submesh.py"), t("test_tiling.py")), "sweep"),
    # ---- a third sweep: tides readers, writers, more of the same modules -------------------
    Mutant("units-cm-per-s", "meshviz/core/metric/tides/currents.py",
           '"cm/s": (1e-2, "velocity")', '"cm/s": (1e-3, "velocity")',
           "cm/s read as mm/s", (t("test_tides_formats.py"), t("test_currents.py")), "sweep"),
    Mutant("units-transport", "meshviz/core/metric/tides/currents.py",
           '"cm2/s": (1e-4, "transport")', '"cm2/s": (1e-2, "transport")',
           "cm²/s read as cm·m/s", (t("test_tides_formats.py"), t("test_currents.py")), "sweep"),
    Mutant("centre-one-face", "meshviz/core/metric/tides/currents.py",
           "return np.where(n > 0, total / np.maximum(n, 1.0), 0), n > 0",
           "return np.where(n > 0, total / 2.0, 0), n > 0",
           "a cell with one wet face halved", (t("test_tides_formats.py"), t("test_currents.py")), "sweep"),
    Mutant("otis-face-depth", "meshviz/core/metric/tides/otis.py",
           "hu, mu = 0.5 * (hz_w[:, :-1] + hz_w[:, 1:]), wet[:, :-1] & wet[:, 1:]",
           "hu, mu = hz_w[:, 1:], wet[:, :-1] & wet[:, 1:]",
           "OTIS u-face depth taken from one cell", (t("test_tides_formats.py"), t("test_otis.py")), "sweep"),
    Mutant("ellipse-file-radians", "meshviz/core/metric/tides/cfellipse.py",
           '        if inc_units.startswith("rad"):\n            inc = np.degrees(inc)\n', "",
           "an ellipse file's inclination in radians read as degrees", (t("test_tides_formats.py"), t("test_cfellipse.py")), "sweep"),
    Mutant("ellipse-minor-check", "meshviz/core/metric/tides/cfellipse.py",
           "if (np.abs(np.where(ok, minor, 0)) > np.where(ok, major, 0) * (1 + 1e-6) + 1e-9).any():",
           "if (np.where(ok, minor, 0) > np.where(ok, major, 0) * (1 + 1e-6) + 1e-9).any():",
           "a negative minor axis longer than the major accepted", (t("test_tides_formats.py"), t("test_cfellipse.py")), "sweep"),
    Mutant("field-ratio-swapped", "meshviz/core/metric/tides/field.py",
           "return np.where(self.valid & (self.major > 0), self.major / self.minor, 1.0)",
           "return np.where(self.valid & (self.major > 0), self.minor / self.major, 1.0)",
           "the ellipse ratio inverted", (t("test_tides_metric.py"), t("test_field.py")), "sweep"),
    Mutant("ugrid-tag-meanings", "meshviz/core/io/ugrid.py",
           'f"interior {TAG_NAMES[COAST]} {TAG_NAMES[OPEN]}"',
           'f"interior {TAG_NAMES[OPEN]} {TAG_NAMES[COAST]}"',
           "UGRID tag meanings in the wrong order", (t("test_ugrid_client.py"), t("test_io.py")), "sweep"),
    Mutant("ugrid-lon-lat-swapped", "meshviz/core/io/ugrid.py",
           'create_var(ds, f"{TOPOLOGY}_node_lon", p.lonlat[:, 0],',
           'create_var(ds, f"{TOPOLOGY}_node_lon", p.lonlat[:, 1],',
           "mesh.nc's longitudes are the latitudes", (t("test_ugrid_client.py"), t("test_io.py")), "sweep"),
    Mutant("msh-sea-group", "meshviz/core/io/msh.py",
           'self.text(f\'2 {SEA} "sea"\\n$EndPhysicalNames\\n\')', 'self.text(f\'2 {SEA + 1} "sea"\\n$EndPhysicalNames\\n\')',
           "the sea's physical group named under another number", (t("test_io.py"),), "sweep"),
    Mutant("vtu-line-type", "meshviz/core/io/vtu.py",
           'VTK_CELL_TYPES = {"vertex": 1, "line": 3, "triangle": 5,', 'VTK_CELL_TYPES = {"vertex": 1, "line": 4, "triangle": 5,',
           "boundary edges written as VTK polylines (4), not lines (3)", (t("test_io.py"),), "sweep"),
    Mutant("2dm-nodes-per-line", "meshviz/core/io/sms2dm.py",
           "                ids[-1] = -ids[-1]\n", "",
           "2DM node strings never ended", (t("test_model_formats.py"),), "sweep"),
    Mutant("grd-open-total", "meshviz/core/io/grd.py",
           'f"{sum(len(nodes) for nodes, _ in strings)} = Total number of {kind} "',
           'f"{len(strings)} = Total number of {kind} "',
           "NETA / NVEL written as the number of strings", (t("test_model_formats.py"), t("test_grd.py")), "sweep"),
    Mutant("many-order", "meshviz/core/io/many.py",
           "    paths = {name: directory / FORMATS[name].filename for name in formats}",
           "    paths = {name: directory / FORMATS[name].filename for name in sorted(formats)}",
           "write_many's paths not in the order of the formats asked", (t("test_many.py"),), "sweep"),
    Mutant("domain-open-missing-check", "meshviz/core/inputs/domainfile.py",
           "    if missing:\n        raise ReadError(", "    if False:\n        raise ReadError(",
           "--open-tags naming tags the file has not, accepted", (t("test_domainfile.py"),), "sweep"),
    Mutant("coast-two-colours-ends", "meshviz/core/inputs/coastline.py",
           "        candidates.append((_km((x, y), foot), a, None, foot))\n", "",
           "a line end near the bbox edge never joined to it", (t("test_coastline.py"),), "sweep"),
    Mutant("bathy-km-depth", "meshviz/core/inputs/units.py",
           '**dict.fromkeys(("m", "metre", "metres", "meter", "meters"), 1.0),',
           '**dict.fromkeys(("m", "metre", "metres", "meter", "meters"), 1e3),',
           "a grid in metres read as km", (t("test_bathymetry.py"), t("test_units.py")), "sweep"),
    Mutant("cfl-wet-percentiles", "meshviz/core/gauges/cfl.py",
           "p1, p5, p50 = np.percentile(wet, [1.0, 5.0, 50.0])", "p1, p5, p50 = np.percentile(np.minimum(steps.dt, 1e9), [1.0, 5.0, 50.0])",
           "the Δt percentiles counting dry elements", (t("test_cfl.py"),), "sweep"),
    Mutant("regions-centroid-first", "meshviz/core/gauges/cfl.py",
           '"lon": float(c[0]), "lat": float(c[1]),', '"lon": float(c[1]), "lat": float(c[0]),',
           "a CFL region's place written lat, lon", (t("test_cfl.py"),), "sweep"),
    Mutant("prism-wedge-order", "meshviz/core/extrude.py",
           "wedges = np.concatenate([t + (k * n)[:, None], t + ((k + 1) * n)[:, None]], axis=1)",
           "wedges = np.concatenate([t + ((k + 1) * n)[:, None], t + (k * n)[:, None]], axis=1)",
           "wedges top face first: negative volumes in VTK", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("hc-floor-max", "meshviz/core/gauges/hydrostatic.py",
           "    return np.maximum(depth, depth_min)\n", "    return np.minimum(depth, depth_min)\n",
           "the depth floor a ceiling", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("aniso-region-west", "meshviz/core/gauges/anisotropy.py",
           "sel = (clon >= w) & (clon <= e)", "sel = (clon >= e) & (clon <= e)",
           "the region's west edge read from its east one", (t("test_anisotropy.py"),), "sweep"),
    Mutant("warm-islands-not-added", "meshviz/core/remesh.py",
           'len(aims.domain.islands) + len(previous.domain.islands):',
           'len(aims.domain.islands) * len(previous.domain.islands):',
           "islands not adjusted when the old or the new sea has none", (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("tile-predicted-nodes", "meshviz/core/meshing/tiling/tiles.py",
           "        predicted[ti] = w[m].sum()\n", "        predicted[ti] = m.sum()\n",
           "a tile's work counted in grid nodes, not predicted elements", (t("test_tiles.py"), t("test_tiling.py")), "sweep"),
    Mutant("plausible-and", "meshviz/core/inputs/plausible.py",
           "if (b.low is not None and v < b.low) or (b.high is not None and v > b.high):",
           "if (b.low is not None and v < b.low) and (b.high is not None and v > b.high):",
           "a value flagged only when below and above its bounds at once", (t("test_plausible.py"),), "sweep"),
    Mutant("survey-footprint-cut", "meshviz/core/inputs/survey.py",
           "        w, e = max(w, window[0]), min(e, window[1])", "        w, e = min(w, window[0]), max(e, window[1])",
           "a survey read over a bbox resampled over the whole bbox", (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    # ---- a fourth sweep, measured before any test was written for it -----------------------
    Mutant("coast-land-at-zero", "meshviz/core/inputs/coastline.py",
           "return float(np.mean(z >= 0)) if z.size else -1.0", "return float(np.mean(z > 0)) if z.size else -1.0",
           "grid nodes at exactly 0 m counted as water when telling land from water", (t("test_coastline.py"),), "sweep"),
    Mutant("coast-margin-zero", "meshviz/core/inputs/coastline.py",
           "    return _MARGIN_CELLS * float(max(np.median(np.diff(bathymetry.lon)),",
           "    return 0.0 * float(max(np.median(np.diff(bathymetry.lon)),",
           "land polygons clipped at the bbox itself: slivers along the sea's edge", (t("test_coastline.py"),), "sweep"),
    Mutant("bbox-hemisphere", "meshviz/core/inputs/bathymetry.py",
           "        if east + 360.0 - west > 180.0:", "        if east + 360.0 - west > 360.0:",
           "swapped bbox edges (13 -20) read as a box across 180°", (t("test_bathymetry.py"),), "sweep"),
    Mutant("bbox-span-check", "meshviz/core/inputs/bathymetry.py",
           "    if east - west > 360.0:", "    if east - west > 720.0:",
           "a bbox wider than the Earth accepted", (t("test_bathymetry.py"),), "sweep"),
    Mutant("never-wins-ns", "meshviz/core/inputs/mosaic.py",
           "    if ew <= need_ew or ns <= need_ns:", "    if ew <= need_ew and ns <= need_ns:",
           "a source too narrow one way not warned about", (t("test_mosaic.py"),), "sweep"),
    Mutant("survey-km-elevation", "meshviz/core/inputs/survey.py",
           "    elev = sign * scale * block + 0.0", "    elev = sign * block + 0.0",
           "a survey's depths in km read as metres", (t("test_survey.py"), t("test_mosaic.py")), "sweep"),
    Mutant("covered-tolerance", "meshviz/core/inputs/domainfile.py",
           "if outside.is_empty or outside.area < 1e-12 * grid.area:", "if outside.is_empty or outside.area < 1e-2 * grid.area:",
           "a domain 1 % beyond the bathymetry accepted", (t("test_domainfile.py"),), "sweep"),
    Mutant("restricted-params", "meshviz/core/metric/paper.py",
           "        return MetricField(self.grid.window(bbox, margin), self.params)",
           "        return MetricField(self.grid, self.params)",
           "a tile's task carries the whole grid, not its window", (t("test_work.py"), t("test_tiling.py")), "sweep"),
    Mutant("sample-top-edge", "meshviz/core/geo/grid.py",
           "        fy = np.clip((xy[:, 1] - self.y[0]) / self.dy, 0.0, ny - 1.000001)",
           "        fy = np.clip((xy[:, 1] - self.y[0]) / self.dy, 0.0, ny - 1.0)",
           "a point at or beyond the grid's north edge sampled off the array", (t("test_grid.py"), t("test_work.py")), "sweep"),
    Mutant("nodestring-closed-flag", "meshviz/core/geo/nodestrings.py",
           "        return [NodeString(ring, int(ring_tags[0]), True, island, int(ring_labels[0]))]",
           "        return [NodeString(ring, int(ring_tags[0]), False, island, int(ring_labels[0]))]",
           "a ring of one label not marked closed", (t("test_nodestrings.py"), t("test_model_formats.py")), "sweep"),
    Mutant("string-names-dot", "meshviz/core/geo/nodestrings.py",
           'return base if seen[s.label] == 1 else f"{base}.{seen[s.label]}"', 'return base if seen[s.label] == 1 else f"{base}.{seen[s.label] - 1}"',
           "a label's second string named .1, not .2", (t("test_nodestrings.py"), t("test_segments.py")), "sweep"),
    Mutant("cfl-limiting-factor", "meshviz/core/gauges/cfl.py",
           "NEAR_LIMIT = 1.2\n", "NEAR_LIMIT = 1.5\n",
           "the near-limit band 1.5 × Δt, not the documented 1.2", (t("test_cfl.py"),), "sweep"),
    Mutant("hc-share-strict", "meshviz/core/gauges/hydrostatic.py",
           '"share_le_s": float((h <= s).mean()),', '"share_le_s": float((h < s).mean()),',
           "elements exactly at HC = s not counted within s", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("aniso-depth-band-upper", "meshviz/core/gauges/anisotropy.py",
           "gsel = (glon >= w) & (glon <= e) & (glat >= s) & (glat <= n) & (g.depth >= lo) & (g.depth < hi)",
           "gsel = (glon >= w) & (glon <= e) & (glat >= s) & (glat <= n) & (g.depth >= lo)",
           "the metric's side of the region table without the band's deep end", (t("test_anisotropy.py"),), "sweep"),
    Mutant("extrude-min-depth", "meshviz/core/extrude.py",
           "    D = np.maximum(d, p.min_depth)\n", "    D = d + p.min_depth\n",
           "every column made min_depth deeper", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("lock-read-pid", "meshviz/core/io/lock.py",
           "    return int(text) if text.isdigit() else None", "    return None",
           "a busy --out no longer names the run holding it", (t("test_lock.py"), "tests/cli/test_cmd_signals.py"), "sweep"),
    Mutant("atomic-dir-check", "meshviz/core/io/atomic.py",
           '    if path.is_dir():\n        raise WriteError(f"cannot write {path}: it is a directory")\n', "",
           "a directory given as the file to write", (t("test_atomic.py"),), "sweep"),
    Mutant("grd-flag-after-count", "meshviz/core/io/grd.py",
           'head = f"{len(nodes)}" if flag is None else f"{len(nodes)} {flag}"', 'head = f"{len(nodes)}"',
           "fort.14's IBTYPE and gr3's land flags not written", (t("test_model_formats.py"), t("test_grd.py")), "sweep"),
    Mutant("fort14-island-open-end", "meshviz/core/io/fort14.py",
           "    lands = [(np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes,",
           "    lands = [(s.nodes,",
           "fort.14 islands not closed by their first node", (t("test_model_formats.py"),), "sweep"),
    Mutant("tides-shelf-depth", "meshviz/core/metric/tides/tidalmetric.py",
           "        return (depth < p.tidal_depth).astype(float)", "        return (depth <= p.tidal_depth).astype(float)",
           "with a sharp cut, the shelf break itself on the shelf", (t("test_tidalmetric.py"), t("test_tides_metric.py")), "sweep"),
    Mutant("tiles-most-floor", "meshviz/core/meshing/tiling/plan.py",
           "        if tp.tiles > most:", "        if tp.tiles >= most:",
           "as many tiles as allowed asked for, and warned about", (t("test_plan.py"),), "sweep"),
    Mutant("partition-tol-window", "meshviz/core/meshing/partition.py",
           "        hi_i = int(np.searchsorted(cw, (f + tol) * total))", "        hi_i = int(np.searchsorted(cw, (f + 10 * tol) * total))",
           "the cut may move ten times further from equal work", (t("test_partition.py"), t("test_tiling.py")), "sweep"),
    Mutant("submesh-local-ids", "meshviz/core/meshing/submesh.py",
           "    le = np.searchsorted(ids, bd)", "    le = np.searchsorted(ids, bd[:, ::-1])",
           "a sub-mesh's boundary edges reversed", (t("test_submesh.py"), t("test_tiling.py")), "sweep"),
    Mutant("boundary-short", "meshviz/core/meshing/boundary.py",
           "        short = lengths < SHORT\n", "        short = lengths < 0.25 * SHORT\n",
           "only stubs below an eighth of an edge merged", (t("test_boundary.py"),), "sweep"),
    Mutant("segments-open-only", "meshviz/core/geo/segments.py",
           "        names = {COAST_LABEL: TAG_NAMES[COAST]} if (tags == COAST).any() else {}",
           "        names = {COAST_LABEL: TAG_NAMES[COAST]}",
           "a label name for a coast the mesh does not have", (t("test_segments.py"),), "sweep"),
    # ---- a fifth sweep, also measured before any test was written for it --------------------
    Mutant("island-area-strict", "meshviz/core/geo/sea.py",
           "kept = tuple(r for r in every if r.area >= area)", "kept = tuple(r for r in every if r.area > area)",
           "an island exactly at the area threshold dropped", (t("test_sea.py"), t("test_pipeline.py")), "sweep"),
    Mutant("survey-axis-attr", "meshviz/core/inputs/survey.py",
           'if standard_name == "projection_x_coordinate" or axis == "X" or name in _X_NAMES:',
           'if standard_name == "projection_x_coordinate" or name in _X_NAMES:',
           "a survey's x axis known by its axis attribute alone not recognised", (t("test_survey.py"),), "sweep"),
    Mutant("survey-cf-mapping", "meshviz/core/inputs/survey.py",
           "crs = pyproj.CRS.from_wkt(wkt) if wkt else pyproj.CRS.from_cf(attrs)",
           "crs = pyproj.CRS.from_wkt(wkt)",
           "a survey whose CRS is given by CF parameters (no WKT) refused", (t("test_survey.py"),), "sweep"),
    Mutant("later-warns", "meshviz/core/inputs/mosaic.py",
           'if not (later and "reaches beyond the grid" in str(w.message)):', 'if True:',
           "a later source warned that the domain reaches beyond it (it always does)", (t("test_mosaic.py"),), "sweep"),
    Mutant("band-open", "meshviz/core/gauges/quality.py",
           "inside = (self.lengths >= 1 / SQRT2) & (self.lengths <= SQRT2)", "inside = (self.lengths > 1 / SQRT2) & (self.lengths < SQRT2)",
           "edges exactly at 1/√2 or √2 left out of the band", (t("test_quality.py"),), "sweep"),
    Mutant("isotropy-inclusive", "meshviz/core/metric/tides/tidalmetric.py",
           "(r < p.isotropy_threshold) | (field.major < p.min_speed)", "(r <= p.isotropy_threshold) | (field.major <= p.min_speed)",
           "r exactly at the isotropy threshold, or a current exactly at min_speed, ignored", (t("test_tidalmetric.py"),), "sweep"),
    Mutant("warm-enabled-dropped", "meshviz/core/meshing/warm.py",
           "if (t0.enabled, t0.path, t0.format, t0.constituent) != (t1.enabled, t1.path, t1.format, t1.constituent):",
           "if (t0.path, t0.format, t0.constituent) != (t1.path, t1.format, t1.constituent) and t0.enabled:",
           "tides switched on after a run without them remeshed warm", (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("depth-by-standard-name", "meshviz/core/inputs/ncfind.py",
           '        "down" if standard_name in DOWN_STANDARD_NAMES else',
           '        "up" if standard_name in DOWN_STANDARD_NAMES else',
           "a variable named sea_floor_depth read as heights", (t("test_bathymetry.py"), t("test_ncfind.py")), "sweep"),
    Mutant("coast-gap-warning-count", "meshviz/core/inputs/coastline.py",
           '    joined = [g for g in gaps if g.how == "joined"]', '    joined = [g for g in gaps if g.how == "isobath"]',
           "the gap warning's joined and crossed gaps mixed up", (t("test_coastline.py"),), "sweep"),
    Mutant("domain-tag-float", "meshviz/core/inputs/domainfile.py",
           "        if not (math.isfinite(f) and f.is_integer() and f > 0):",
           "        if not (math.isfinite(f) and f > 0):",
           "a tag of 1.5 accepted (and truncated)", (t("test_domainfile.py"),), "sweep"),
    Mutant("extrude-levels-bound", "meshviz/core/extrude.py",
           "not 1 <= self.levels <= 200:", "not 1 <= self.levels <= 2000:",
           "2000 σ-layers accepted (the documented limit is 200)", (t("test_extrude.py"), "tests/cli/test_cmd_extrude.py"), "sweep"),
    Mutant("cfl-exceeding-inclusive", "meshviz/core/gauges/cfl.py",
           "        return np.flatnonzero(self.courant(dt) > 1.0)", "        return np.flatnonzero(self.courant(dt) >= 1.0)",
           "elements exactly at Courant 1 counted as exceeding it", (t("test_cfl.py"),), "sweep"),
    Mutant("hc-band-edges", "meshviz/core/gauges/hydrostatic.py",
           "**figures((mean_d >= lo) & (mean_d < hi))}", "**figures((mean_d > lo) & (mean_d <= hi))}",
           "an element exactly at a band's lower depth put in the band below", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("strings-label-change", "meshviz/core/geo/nodestrings.py",
           "    change = np.flatnonzero(ring_labels != np.roll(ring_labels, 1))\n    if len(change) == 0:",
           "    change = np.flatnonzero(ring_tags != np.roll(ring_tags, 1))\n    if len(change) == 0:",
           "strings split where the kind changes, not the segment", (t("test_nodestrings.py"), t("test_segments.py")), "sweep"),
    Mutant("lock-owner-pid-text", "meshviz/core/io/lock.py",
           '                who = f" (pid {owner})" if owner else ""', '                who = ""',
           "a busy --out not naming the process holding it", (t("test_lock.py"), "tests/cli/test_cmd_signals.py"), "sweep"),
    Mutant("many-one-worker", "meshviz/core/io/many.py",
           "    if n <= 1 or sys.platform != \"linux\":", "    if n < 1 or sys.platform != \"linux\":",
           "one writer forked for a single format", (t("test_many.py"),), "sweep"),
    Mutant("seams-far-mean", "meshviz/core/meshing/tiling/seams.py",
           '"beta_near": float(beta[ne].mean()), "beta_far": float(beta[~ne].mean()),',
           '"beta_near": float(beta[ne].mean()), "beta_far": float(beta.mean()),',
           "the seam's 'far' β over every element, near ones included", (t("test_seams.py"),), "sweep"),
    Mutant("partition-weights-order", "meshviz/core/meshing/partition.py",
           "        cw = np.cumsum(w[idx][order])", "        cw = np.cumsum(w[idx])",
           "the weights summed in the points' order, not along the axis", (t("test_partition.py"), t("test_tiling.py")), "sweep"),
    Mutant("segment-length-km", "meshviz/core/geo/segments.py",
           '"length_km": float(geod.line_length(lon, lat)) / 1e3,', '"length_km": float(geod.line_length(lon, lat)) / 1.609e3,',
           "a segment's length in miles under a _km key", (t("test_segments.py"),), "sweep"),
    Mutant("aniso-min-not-p5", "meshviz/core/gauges/anisotropy.py",
           '"h_perp_min_km": float(h_perp.min() / 1e3),', '"h_perp_min_km": float(np.percentile(h_perp, 1) / 1e3),',
           "the region's h⊥ min is its first percentile", (t("test_anisotropy.py"),), "sweep"),
    # ---- a sixth sweep, the kinds of the reviewer's list, written before any test for them --
    Mutant("atlas-conjugate", "meshviz/core/metric/tides/atlas.py",
           "q = factor * (np.where(ok, re, 0) + 1j * np.where(ok, im, 0))", "q = factor * (np.where(ok, re, 0) - 1j * np.where(ok, im, 0))",
           "TPXO atlas amplitudes conjugated (the sense of rotation reversed)", (t("test_atlas.py"), t("test_tides_formats.py")), "sweep"),
    Mutant("fes-zero-land", "meshviz/core/metric/tides/fes.py",
           "ok = np.isfinite(amp) & np.isfinite(pha) & ~((amp == 0) & (pha == 0))", "ok = np.isfinite(amp) & np.isfinite(pha)",
           "FES land cells (amplitude and phase 0) taken as still water", (t("test_fes.py"), t("test_tides_formats.py")), "sweep"),
    Mutant("subset-rows-copy", "meshviz/core/inputs/bathymetry.py",
           "        return Bathymetry(lon[keep], self.lat[rows].copy(), elev[:, keep].copy(),",
           "        return Bathymetry(lon[keep], self.lat[rows][::-1].copy(), elev[:, keep].copy(),",
           "a subset's latitudes reversed against its rows", (t("test_bathymetry.py"), t("test_region.py")), "sweep"),
    Mutant("cmd-h-perp-as-par", "meshviz/core/outputs.py",
           '        "h_perp": np.asarray(sample.h_perp, np.float32),',
           '        "h_perp": np.asarray(sample.h_par, np.float32),',
           "mesh.nc's h_perp holds h_par", (t("test_outputs.py"), "tests/cli/test_cmd_mesh.py", t("test_ugrid_client.py")), "sweep"),
    Mutant("cmd-depth-unfloored", "meshviz/core/outputs.py",
           '        "depth": np.asarray(sample.depth, np.float32),',
           '        "depth": np.asarray(sample.lengthscale, np.float32),',
           "mesh.nc's depth holds the length scale", (t("test_outputs.py"), "tests/cli/test_cmd_mesh.py"), "sweep"),
    Mutant("mosaic-elev-weight", "meshviz/inputs/mosaic.py".replace("meshviz/inputs", "meshviz/core/inputs"),
           "                elev[sel] = ws[:, 0] * ei + (1.0 - ws[:, 0]) * e0", "                elev[sel] = ws[:, 0] * e0 + (1.0 - ws[:, 0]) * ei",
           "the blended elevation weighted the wrong way round", (t("test_mosaic.py"),), "sweep"),
    Mutant("mosaic-east-vector", "meshviz/core/inputs/mosaic.py",
           "    east = np.stack([-np.sin(lam), np.cos(lam), np.zeros_like(lam)], axis=-1)",
           "    east = np.stack([np.sin(lam), np.cos(lam), np.zeros_like(lam)], axis=-1)",
           "the local east vector wrong in the weight's gradient", (t("test_mosaic.py"),), "sweep"),
    Mutant("survey-diagonal-lat", "meshviz/core/inputs/mosaic.py",
           "        ew = math.radians(dlon) * float(n[0]) * math.cos(math.radians(lat))",
           "        ew = math.radians(dlon) * float(n[0])",
           "a lon/lat grid's cell diagonal without cos(lat): the seam's inset too wide", (t("test_mosaic.py"),), "sweep"),
    Mutant("seam-gauges-gamma", "meshviz/core/meshing/tiling/seams.py",
           '"gamma_near": float(gamma[nf].mean()), "gamma_far": float(gamma[~nf].mean())}',
           '"gamma_near": float(gamma[nf].mean()), "gamma_far": float(gamma[nf].mean())}',
           "the seam's far γ is its near one", (t("test_seams.py"),), "sweep"),
    Mutant("run-band-rounds", "meshviz/core/meshing/tiling/run.py",
           'layers_from(tri, len(pts), todo, 2),',
           'layers_from(tri, len(pts), todo, 1),',
           "round 3's discs one layer thin", (t("test_run.py"), t("test_tiling.py")), "sweep"),
    Mutant("warm-record-from", "meshviz/core/remesh.py",
           'warm=_record(previous.params, islands, changed)',
           'warm=_record(params, islands, changed)',
           "the warm record's 'from' s is the new one", (t("test_remesh.py"), t("test_warm.py")), "sweep"),
    Mutant("extrude-section-depth", "meshviz/core/extrude.py",
           "        return (_barycentric(v, q) * D[tri[cand]]).sum(1)", "        return (_barycentric(v, q) * D[tri[cand]]).mean(1)",
           "a section's depth the mean of barycentric products, a third of it", (t("test_extrude.py"),), "sweep"),
    Mutant("cfl-regions-bbox-lat", "meshviz/core/gauges/cfl.py",
           "                     float(pts[:, 1].min()), float(pts[:, 1].max())],",
           "                     float(pts[:, 1].max()), float(pts[:, 1].min())],",
           "a CFL region's bbox south and north swapped", (t("test_cfl.py"),), "sweep"),
    Mutant("hydro-rx0-p99", "meshviz/core/gauges/hydrostatic.py",
           '"rx0_p99": float(np.percentile(r, 99)),', '"rx0_p99": float(np.percentile(h, 99)),',
           "rx0 p99 computed from HC", (t("test_hydrostatic.py"),), "sweep"),
    Mutant("aniso-count-metric", "meshviz/core/gauges/anisotropy.py",
           '            "metric": _stats(grid_m.h_perp[gsel], grid_m.anisotropy[gsel]),',
           '            "metric": _stats(grid_m.h_par[gsel], grid_m.anisotropy[gsel]),',
           "the metric's h⊥ in the region table is its h∥", (t("test_anisotropy.py"),), "sweep"),
    Mutant("gr3-title-crs", "meshviz/core/io/gr3.py",
           '    crs = "lon/lat degrees (WGS 84)" if lonlat else f"{p.crs.name}, metres"',
           '    crs = "lon/lat degrees (WGS 84)" if not lonlat else f"{p.crs.name}, metres"',
           "hgrid.gr3's title names lon/lat and hgrid.ll's metres", (t("test_model_formats.py"), t("test_grd.py")), "sweep"),
    Mutant("atomic-wraps-meshviz", "meshviz/core/io/atomic.py",
           "        if isinstance(exc, Exception) and not isinstance(exc, MeshvizError):",
           "        if isinstance(exc, Exception):",
           "a writer's own MeshvizError re-worded as a generic write error", (t("test_atomic.py"),), "sweep"),
    Mutant("domain-bbox-lat", "meshviz/core/inputs/domainfile.py",
           "        return (float(lon.min()), float(lon.max()), float(lat.min()), float(lat.max()))",
           "        return (float(lon.min()), float(lon.max()), float(lat.max()), float(lat.min()))",
           "a domain's bbox south and north swapped", (t("test_domainfile.py"),), "sweep"),
    Mutant("plausible-finding-value", "meshviz/core/inputs/plausible.py",
           "            out.append(Finding(b, float(v)))", "            out.append(Finding(b, float(b.low or b.high)))",
           "the finding names the bound instead of the value", (t("test_plausible.py"),), "sweep"),
)

MUTANTS: tuple[Mutant, ...] = AUTHOR + REVIEW + SWEEP


def stamp() -> dict:
    """Machine, date and commit of this run."""
    cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text().splitlines()
                if ln.startswith("model name")), platform.processor()) if Path("/proc/cpuinfo").exists() else platform.processor()

    def git(*a):
        return subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True).stdout.strip()

    return {"cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
            "date": dt.datetime.now().astimezone().isoformat(timespec="seconds"),
            "commit": git("rev-parse", "--short", "HEAD") + ("-dirty" if git("status", "--porcelain", "meshviz", "tests") else ""),
            "load_average": os.getloadavg()}


def scratch_copy() -> Path:
    """The repository without its venvs, git data and caches, in a new temporary directory."""
    dest = Path(tempfile.mkdtemp(prefix="meshviz-mutants-")) / "repo"
    shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(
        ".venv*", ".git", "__pycache__", "*.egg-info", "out", "build", "dist", ".pytest_cache"))
    return dest


def env_for(repo: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(repo) + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # a same-size mutant must never meet a stale .pyc
    return env


def check_isolated(repo: Path, python: str) -> None:
    """The scratch copy's meshviz is the one imported (not the editable install's)."""
    out = subprocess.run([python, "-c", "import meshviz; print(meshviz.__file__)"], cwd=repo,
                         env=env_for(repo), capture_output=True, text=True, check=True).stdout.strip()
    if not Path(out).resolve().is_relative_to(repo.resolve()):
        raise SystemExit(f"mutate.py: the scratch copy is not the meshviz imported ({out})")


def pytest(repo: Path, python: str, tests, timeout: float, marker: str | None = None
           ) -> tuple[str, int | None, float, str]:
    """(outcome, exit code, seconds, last line) of one pytest run in ``repo``."""
    cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
    if marker:
        cmd += ["-m", marker]
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=repo, env=env_for(repo), capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return "killed", None, time.perf_counter() - t0, "timeout"
    last = (proc.stdout.strip().splitlines() or [""])[-1]
    outcome = {0: "survived", 1: "killed"}.get(proc.returncode, "error")
    return outcome, proc.returncode, time.perf_counter() - t0, last


def locate(root: Path, m: Mutant) -> tuple[str | None, int]:
    """The file holding ``m.original`` exactly once, and the number of matches: ``m.file`` if it
    does, else the one file of the package that does (the code moved, e.g. a module split in
    two), else (None, matches in ``m.file``) — a stale mutant."""
    path = root / m.file
    n = path.read_text(encoding="utf-8").count(m.original) if path.exists() else 0
    if n == 1:
        return m.file, 1
    hits = [(f, f.read_text(encoding="utf-8").count(m.original)) for f in sorted((root / "meshviz").rglob("*.py"))]
    hits = [(f, k) for f, k in hits if k]
    if len(hits) == 1 and hits[0][1] == 1:
        return str(hits[0][0].relative_to(root)), 1
    return None, n


def test_runs(m: Mutant, repo: Path, against: str) -> list[list[str]]:
    """The pytest runs a mutant meets, in order (a later one only for a survivor); none when
    ``listed`` finds none of its files (pytest given no path would run every test there is)."""
    listed = [x for x in m.tests if (repo / x).exists()]
    wide = listed + [w for w in WIDE if w not in listed]
    runs = {"listed": [listed], "all": [wide], "listed+all": [listed, wide]}[against]
    return [r for r in runs if r]


def rate(rows) -> tuple[int, int, float]:
    k = sum(r["outcome"] == "killed" for r in rows)
    s = sum(r["outcome"] == "survived" for r in rows)
    return k, s, (k / (k + s) if k + s else float("nan"))


def chosen_mutants(a) -> list[Mutant]:
    if len({m.id for m in MUTANTS}) != len(MUTANTS):
        raise SystemExit("mutant ids must be unique")
    sets = set(SETS) if "all" in a.set else set(a.set)
    chosen = [m for m in MUTANTS if m.group in sets and (not a.only or m.id in a.only)
              and (not a.module or any(m.module.startswith(p.strip("/")) for p in a.module))]
    if a.only and len(chosen) != len(set(a.only)):
        raise SystemExit(f"unknown mutant(s) or not in --set/--module: {sorted(set(a.only) - {m.id for m in chosen})}")
    return chosen


def list_table(chosen) -> int:
    for m in chosen:
        where, n = locate(ROOT, m)
        state = "ok" if where == m.file else f"moved to {where}" if where else f"STALE ({n} matches)"
        missing = [x for x in m.tests if not (ROOT / x).exists()]
        if missing:
            state += f"; no test file {', '.join(missing)}"
        print(f"{m.id:<28} {m.group:<7} {m.module:<32} {state:<10} {m.breaks}")
    return 0


def report(results, info, markdown: bool) -> None:
    print()
    for label in SETS:
        rows = [r for r in results if r["group"] == label]
        if not rows:
            continue
        k, s, f = rate(rows)
        other = len(rows) - k - s
        print(f"{label:<8} killed {k} / {k + s}" + (f"  ({100 * f:.0f} %)" if k + s else "")
              + (f", {other} stale or error" if other else ""))
    k, s, f = rate(results)
    print(f"{'all':<8} killed {k} / {k + s}" + (f"  ({100 * f:.0f} %)" if k + s else ""))
    by_module = defaultdict(list)
    for r in results:
        by_module[r["module"]].append(r)
    print("\nper module:" if not markdown else "\n| module | killed | mutants |\n|---|---|---|")
    for mod in sorted(by_module):
        k, s, f = rate(by_module[mod])
        text = f"{k} / {k + s}" + (f" ({100 * f:.0f} %)" if k + s else "")
        print(f"| `{mod}` | {text} | {len(by_module[mod])} |" if markdown else f"  {mod:<40} {text}")
    survivors = [r["id"] for r in results if r["outcome"] == "survived"]
    if survivors:
        print("survived:", ", ".join(survivors))
    print(f"machine: {info['cpu']}, {info['cores']} cores; {info['date']}; commit {info['commit']}; "
          f"load at start {info['load_average'][0]:.1f}, at end {os.getloadavg()[0]:.1f}")


def run_one(m: Mutant, repo: Path, a) -> dict:
    where, n = locate(repo, m)
    row = {**asdict(m), "module": m.module}
    if where is None:
        print(f"{m.id:<28} stale ({n} matches of the snippet)", flush=True)
        return {**row, "outcome": "stale", "matches": n, "seconds": 0.0, "last": ""}
    path = repo / where
    pristine = path.read_text(encoding="utf-8")
    path.write_text(pristine.replace(m.original, m.mutated), encoding="utf-8")
    runs = test_runs(m, repo, a.against)
    if not runs:
        print(f"{m.id:<28} error     none of its test files exists", flush=True)
        return {**row, "applied_in": where, "outcome": "error", "returncode": None, "seconds": 0.0,
                "stage": "", "last": "no test file"}
    try:
        secs, stage = 0.0, ""
        for stage_tests in runs:
            outcome, rc, s, last = pytest(repo, a.python, stage_tests, a.timeout, a.marker)
            secs += s
            stage = "listed" if stage_tests == [x for x in m.tests if (repo / x).exists()] else "all"
            if outcome != "survived":
                break
    finally:
        path.write_text(pristine, encoding="utf-8")
    print(f"{m.id:<28} {outcome:<9} {secs:6.0f} s  [{stage}] {last}", flush=True)
    return {**row, "applied_in": where, "outcome": outcome, "returncode": rc, "seconds": secs,
            "stage": stage, "last": last}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="+", metavar="ID", help="run these mutants only")
    ap.add_argument("--set", nargs="+", choices=[*SETS, "all"], default=["all"])
    ap.add_argument("--module", nargs="+", metavar="PATH",
                    help="only the mutants of modules under these paths (e.g. core/inputs/survey, core/io)")
    ap.add_argument("--against", choices=["listed", "all", "listed+all"], default="listed+all",
                    help="the tests each mutant meets (default: its listed files, then, for a survivor, "
                         "all of tests/core and tests/cli)")
    ap.add_argument("--marker", help="pytest -m expression for every run, e.g. 'not slow'")
    ap.add_argument("--list", action="store_true", help="print the table and stale snippets, run nothing")
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--markdown", action="store_true", help="print the per-module rates as a table")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per pytest run (default 1800)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the unmutated run of the tests")
    ap.add_argument("--python", default=sys.executable)
    a = ap.parse_args(argv)

    chosen = chosen_mutants(a)
    if a.list:
        return list_table(chosen)

    # SIGTERM stops a run as Ctrl-C does: the running pytest is killed, the scratch copy removed
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    info = stamp()
    print(f"mutation run: {info['date']}, commit {info['commit']}, {info['cpu']}, {info['cores']} cores, "
          f"load {info['load_average'][0]:.1f}; {len(chosen)} mutants against {a.against}", flush=True)
    repo = scratch_copy()
    results = []
    try:
        check_isolated(repo, a.python)
        if not a.no_baseline:
            files = sorted({x for m in chosen for run in test_runs(m, repo, a.against) for x in run})
            outcome, rc, secs, last = pytest(repo, a.python, files, a.timeout * 2, a.marker)
            print(f"baseline ({len(files)} paths, unmutated): {last} [{secs:.0f} s]", flush=True)
            if outcome != "survived":
                raise SystemExit("mutate.py: the unmutated tests do not pass; fix them first")
        for m in chosen:
            results.append(run_one(m, repo, a))
    finally:
        shutil.rmtree(repo.parent, ignore_errors=True)
    report(results, info, a.markdown)
    if a.json:
        a.json.write_text(json.dumps({"stamp": info, "against": a.against, "results": results}, indent=1),
                          encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
