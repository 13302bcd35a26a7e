"""Mutation testing: would the tests catch a realistic one-line bug?

Each mutant below is one small bug of the kind a person makes (a transposed inverse, a dropped
square root, ``|`` for ``&``, a forgotten ``.lower()``), written as a unique snippet of the
source and its replacement. For each mutant the script copies the repository once into a
scratch directory (never touching the working tree), applies that one mutant, runs the test
files relevant to it, and puts the file back:

- **killed**: a test failed (pytest exit 1) or the run timed out;
- **survived**: every test passed — the tests would not have caught that bug;
- **stale**: the snippet no longer occurs exactly once in its file, nor in exactly one other file
  of the package (where it is used, and ``--list`` says "moved to"): fix the table; a stale
  mutant is not counted either way;
- **error**: pytest could not run (collection error, exit 2–5): not counted either way.

The kill rate is killed / (killed + survived), printed with the machine, the date and the commit.
It is a benchmark, not a test: the whole table takes 10–25 minutes on 2 cores (the mutants of the
coast bound and the guard each run Table 1's coarse mesh).

Usage::

    .venv/bin/python benchmarks/mutate.py                 # every mutant
    .venv/bin/python benchmarks/mutate.py --list          # the table (and which are stale)
    .venv/bin/python benchmarks/mutate.py --only metric-jinvT tags-or --json out.json
    .venv/bin/python benchmarks/mutate.py --set issue     # only the nine mutants of issue 17
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    """One bug: in ``file``, the unique ``original`` snippet becomes ``mutated``."""

    id: str
    file: str
    original: str
    mutated: str
    breaks: str
    tests: tuple[str, ...]
    issue: bool = False  # one of the nine of issue 17's table


def t(name: str) -> str:
    """The test file ``name`` wherever it lives under tests/ (the tree mirrors the code's)."""
    found = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "tests").rglob(name))
    if len(found) != 1:
        raise SystemExit(f"mutate.py: {name} matches {found or 'no file'} under tests/")
    return found[0]


METRIC = (t("test_metric.py"), t("test_metric_projection.py"))
GAUGES = (t("test_quality.py"), t("test_anisotropy.py"), t("test_hydrostatic.py"))
DOMAIN = (t("test_domain_tags.py"), t("test_boundary.py"))
COAST = (t("test_boundary.py"), t("test_mesher.py"), t("test_acceptance.py"))
GUARD = (t("test_optimise.py"), t("test_acceptance.py"))
TILING = (t("test_tiling.py"),)
IO = (t("test_model_formats.py"), t("test_ugrid_client.py"), t("test_io.py"), t("test_nodestrings.py"))
INPUT = (t("test_bathymetry.py"), t("test_params.py"), "tests/cli/test_cmd_inputs.py")
REPORT = (t("test_acceptance.py"), t("test_reproduction.py"))

MUTANTS: tuple[Mutant, ...] = (
    # ---- the nine of issue 17's table ---------------------------------------------------------
    Mutant("metric-jinvT", "meshviz/core/metric/paper.py",
           "a11, a12, a21, a22 = j22 / det, -j12 / det, -j21 / det, j11 / det",
           "a11, a12, a21, a22 = j22 / det, -j21 / det, -j12 / det, j11 / det",
           "J⁻ᵀ for J⁻¹: the tensor turns by twice the meridian convergence", METRIC, True),
    Mutant("density-scale", "meshviz/core/metric/paper.py",
           "cell = self.grid.dx * self.grid.dy / self.grid.scale**2",
           "cell = self.grid.dx * self.grid.dy / self.grid.scale",
           "scale for scale²: predicted elements +31 % in EPSG:4087", METRIC, True),
    Mutant("tags-or", "meshviz/core/geo/sea.py",
           "tags[on & on[nxt]] = OPEN", "tags[on | on[nxt]] = OPEN",
           "coast segments leaving the bbox edge tagged open", DOMAIN, True),
    Mutant("chord-sqrt", "meshviz/core/meshing/coastfit.py",
           "ratio = np.hypot(*(ap - t[:, None] * ab[chord]).T) / np.sqrt(ln2[chord])",
           "ratio = np.hypot(*(ap - t[:, None] * ab[chord]).T) / ln2[chord]",
           "chord ratio without sqrt: the coast bound is never enforced and reads 0", COAST, True),
    Mutant("guard-off", "meshviz/core/meshing/guards.py",
           "    r_old, h_old = old\n",
           "    r_old, h_old = old\n    return np.ones(len(r), bool)\n",
           "the optimiser's anisotropy guard always true: β bought with slivers", GUARD, True),
    Mutant("round3-freed", "meshviz/core/meshing/tiling.py",
           "                freed[boundary_ids] = False\n", "",
           "piece-boundary vertices counted as freed: round 3 never runs", TILING, True),
    Mutant("ugrid-boundary-start", "meshviz/core/io/ugrid.py",
           '"long_name": "vertices of each boundary edge (coastline, islands, open sea)",\n'
           '        "start_index": np.int32(0),',
           '"long_name": "vertices of each boundary edge (coastline, islands, open sea)",\n'
           '        "start_index": np.int32(1),',
           "start_index = 1 on the 0-based boundary array", IO, True),
    Mutant("fort14-closed-island", "meshviz/core/io/fort14.py",
           "IBTYPE_ISLAND if s.island else IBTYPE_MAINLAND",
           "IBTYPE_ISLAND if s.closed else IBTYPE_MAINLAND",
           "a closed basin's mainland written as an island (IBTYPE 21)", IO, True),
    Mutant("positive-case", "meshviz/core/inputs/bathymetry.py",
           'said = _attr(var, "positive").lower()', 'said = _attr(var, "positive")',
           'positive = "Down" read as up, the contradiction check silent', INPUT, True),
    # ---- metric (eqs 2–7, the safeguards, the projection) -------------------------------------
    Mutant("eq6-sqrt", "meshviz/core/metric/paper.py",
           "p.h_star * np.sqrt(np.maximum(depth, 0.0) / p.D_star)",
           "p.h_star * (np.maximum(depth, 0.0) / p.D_star)",
           "eq. 3 without its square root", METRIC),
    Mutant("cap-dropped", "meshviz/core/metric/paper.py",
           "h_perp = np.maximum(np.minimum(h_par, p.s * lengthscale), h_par / p.max_anisotropy)",
           "h_perp = np.minimum(h_par, p.s * lengthscale)",
           "the anisotropy cap forgotten", METRIC),
    Mutant("eq2-offdiag-sign", "meshviz/core/metric/paper.py",
           "vx * vy * (a - b), vy * vy * a + ny * ny * b",
           "vx * vy * (b - a), vy * vy * a + ny * ny * b",
           "eq. 2's off-diagonal with the wrong sign: ellipses mirrored", METRIC),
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
    Mutant("boundary-dev-ln2", "meshviz/core/meshing/boundary.py",
           "d = np.hypot(*(ap - t[:, None] * ab).T) / np.maximum(ln, 1e-300)",
           "d = np.hypot(*(ap - t[:, None] * ab).T) / np.maximum(ln * ln, 1e-300)",
           "first discretisation's deviation over length² (never splits)", COAST),
    Mutant("boundary-2h", "meshviz/core/meshing/boundary.py",
           "bad = np.flatnonzero(worst > hausdorff)", "bad = np.flatnonzero(worst > 2 * hausdorff)",
           "first discretisation refined only beyond twice the bound", COAST),
    Mutant("merge-ignores-bound", "meshviz/core/meshing/boundary.py",
           "ok = (worst[k] <= hausdorff) & (new_len[k] <= LONG)", "ok = new_len[k] <= LONG",
           "short coast edges merged across the Hausdorff bound", COAST),
    Mutant("close-coast-2h", "meshviz/core/meshing/coastfit.py",
           "for k in np.flatnonzero(on)[dev > hausdorff]:",
           "for k in np.flatnonzero(on)[dev > 2 * hausdorff]:",
           "the moving coast repaired only beyond twice the bound", COAST),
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
    Mutant("move-boundary", "meshviz/core/meshing/optimise.py",
           "cand = np.flatnonzero((worst < BELOW) & ~s.boundary)",
           "cand = np.flatnonzero(worst < BELOW)",
           "boundary vertices moved off the coast", GUARD),
    Mutant("flip-loses-beta", "meshviz/core/meshing/optimise.py",
           "good = gain > MIN_GAIN", "good = gain > -MIN_GAIN",
           "flips that lower the worst β accepted", GUARD),
    Mutant("moved-lonlat", "meshviz/core/meshing/optimise.py",
           "lonlat[moved] = np.column_stack([lon, lat])", "lonlat[moved] = np.column_stack([lat, lon])",
           "moved vertices' lon/lat swapped", GUARD),
    # ---- tiling -------------------------------------------------------------------------------
    Mutant("bisect-half", "meshviz/core/meshing/tiling.py",
           "f = k1 / k\n", "f = 0.5\n",
           "odd tile counts split in halves: unequal work", TILING),
    Mutant("cut-floor", "meshviz/core/meshing/tiling.py",
           "n = max(1, int(round(cum[-1])))", "n = max(1, int(cum[-1]))",
           "cut edges floored, not rounded, to unit metric length", TILING),
    Mutant("still-inverted", "meshviz/core/meshing/tiling.py",
           "still = todo[~freed[todo]]", "still = todo[freed[todo]]",
           "round 3 works on the freed vertices, not the kept ones", TILING),
    # ---- writers ------------------------------------------------------------------------------
    Mutant("gr3-closed-island", "meshviz/core/io/gr3.py",
           "ISLAND if s.island else LAND", "ISLAND if s.closed else LAND",
           "a closed basin's mainland flagged as an island in hgrid.gr3", IO),
    Mutant("ugrid-face-start", "meshviz/core/io/ugrid.py",
           '"long_name": "vertices of each triangle, counter-clockwise",\n'
           '        "start_index": np.int32(0),',
           '"long_name": "vertices of each triangle, counter-clockwise",\n'
           '        "start_index": np.int32(1),',
           "start_index = 1 on the 0-based face array", IO),
    Mutant("ugrid-flag-order", "meshviz/core/io/ugrid.py",
           '"flag_values": np.array([COAST, OPEN], dtype=np.int8),',
           '"flag_values": np.array([OPEN, COAST], dtype=np.int8),',
           "UGRID tag values and meanings paired the wrong way round", IO),
    Mutant("2dm-first-negative", "meshviz/core/io/sms2dm.py",
           "ids[-1] = -ids[-1]", "ids[0] = -ids[0]",
           "the 2DM node string's first id negated, not its last", IO),
    Mutant("2dm-z-depth", "meshviz/core/io/sms2dm.py",
           "p.points[:, 1], -depth + 0.0])", "p.points[:, 1], depth + 0.0])",
           "2DM z written as depth (positive down) instead of bed elevation", IO),
    Mutant("fort14-not-closed", "meshviz/core/io/fort14.py",
           "np.append(s.nodes, s.nodes[0]) if s.closed else s.nodes",
           "s.nodes", "islands not closed by repeating their first node", IO),
    Mutant("strings-orientation", "meshviz/core/geo/nodestrings.py",
           "return np.where(forward[:, None], edges, edges[:, ::-1])",
           "return np.where(backward[:, None], edges, edges[:, ::-1])",
           "boundary strings walked with the water on the right", IO),
    # ---- input checks -------------------------------------------------------------------------
    Mutant("km-ignored", "meshviz/core/inputs/bathymetry.py",
           "scale = 1000.0 if _unit_word(var) in _KM_UNITS else 1.0", "scale = 1.0",
           "a grid in km read as metres", INPUT),
    Mutant("contradiction-silent", "meshviz/core/inputs/bathymetry.py",
           "if own is not None and positive != own:", "if own is None and positive != own:",
           "--positive contradicting the file accepted", INPUT),
    Mutant("bool-accepted", "meshviz/core/params.py",
           "ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)",
           "ok = isinstance(value, (int, float)) and math.isfinite(value)",
           "h_min = true accepted as 1 m", INPUT),
    Mutant("hausdorff-unchecked", "meshviz/core/params.py",
           '        _positive("hausdorff", self.hausdorff)\n', "",
           "a negative Hausdorff bound accepted", INPUT),
    Mutant("toml-km", "meshviz/core/inputs/paramfile.py",
           '"km": 1e3, "kilometre": 1e3', '"km": 1e2, "kilometre": 1e3',
           '"6 km" in a parameter file read as 600 m', INPUT),
)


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


def pytest(repo: Path, python: str, tests, timeout: float) -> tuple[str, int | None, float, str]:
    """(outcome, exit code, seconds, last line) of one pytest run in ``repo``."""
    cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *tests]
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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="+", metavar="ID", help="run these mutants only")
    ap.add_argument("--set", choices=["issue", "own", "all"], default="all")
    ap.add_argument("--list", action="store_true", help="print the table and stale snippets, run nothing")
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--timeout", type=float, default=1200.0, help="seconds per mutant (default 1200)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the unmutated run of the tests")
    ap.add_argument("--python", default=sys.executable)
    a = ap.parse_args(argv)

    chosen = [m for m in MUTANTS if (a.set == "all" or m.issue == (a.set == "issue"))
              and (not a.only or m.id in a.only)]
    if a.only and len(chosen) != len(set(a.only)):
        raise SystemExit(f"unknown mutant(s): {sorted(set(a.only) - {m.id for m in chosen})}")
    if len({m.id for m in MUTANTS}) != len(MUTANTS):
        raise SystemExit("mutant ids must be unique")
    if a.list:
        for m in chosen:
            where, n = locate(ROOT, m)
            state = "ok" if where == m.file else f"moved to {where}" if where else f"STALE ({n} matches)"
            print(f"{m.id:<24} {'issue' if m.issue else 'own  '} {m.file:<32} {state:<16} {m.breaks}")
        return 0

    info = stamp()
    print(f"mutation run: {info['date']}, commit {info['commit']}, {info['cpu']}, {info['cores']} cores, "
          f"load {info['load_average'][0]:.1f}", flush=True)
    repo = scratch_copy()
    results = []
    try:
        check_isolated(repo, a.python)
        if not a.no_baseline:
            files = sorted({t for m in chosen for t in m.tests if (repo / t).exists()})
            outcome, rc, secs, last = pytest(repo, a.python, files, a.timeout * 2)
            print(f"baseline ({len(files)} files, unmutated): {last} [{secs:.0f} s]", flush=True)
            if outcome != "survived":
                raise SystemExit("mutate.py: the unmutated tests do not pass; fix them first")
        for m in chosen:
            where, n = locate(repo, m)
            if where is None:
                results.append({**asdict(m), "outcome": "stale", "matches": n, "seconds": 0.0, "last": ""})
                print(f"{m.id:<24} stale ({n} matches of the snippet)", flush=True)
                continue
            path = repo / where
            pristine = path.read_text(encoding="utf-8")
            tests = [t for t in m.tests if (repo / t).exists()]
            path.write_text(pristine.replace(m.original, m.mutated), encoding="utf-8")
            try:
                outcome, rc, secs, last = pytest(repo, a.python, tests, a.timeout)
            finally:
                path.write_text(pristine, encoding="utf-8")
            results.append({**asdict(m), "applied_in": where, "outcome": outcome, "returncode": rc,
                            "seconds": secs, "last": last})
            print(f"{m.id:<24} {outcome:<9} {secs:6.0f} s  {last}", flush=True)
    finally:
        shutil.rmtree(repo.parent, ignore_errors=True)

    def rate(rows):
        k = sum(r["outcome"] == "killed" for r in rows)
        s = sum(r["outcome"] == "survived" for r in rows)
        return k, s, (k / (k + s) if k + s else float("nan"))

    print()
    for label, rows in (("issue 17's nine", [r for r in results if r["issue"]]),
                        ("own", [r for r in results if not r["issue"]]), ("all", results)):
        if not rows:
            continue
        k, s, f = rate(rows)
        other = len(rows) - k - s
        print(f"{label:<16} killed {k} / {k + s}" + (f"  ({100 * f:.0f} %)" if k + s else "")
              + (f", {other} stale or error" if other else ""))
    survivors = [r["id"] for r in results if r["outcome"] == "survived"]
    if survivors:
        print("survived:", ", ".join(survivors))
    print(f"machine: {info['cpu']}, {info['cores']} cores; {info['date']}; commit {info['commit']}; "
          f"load at start {info['load_average'][0]:.1f}, at end {os.getloadavg()[0]:.1f}")
    if a.json:
        a.json.write_text(json.dumps({"stamp": info, "results": results}, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
