"""The summary ``meshviz mesh`` prints on stdout, from report.json's figures."""

from __future__ import annotations

from pathlib import Path

from .common import PROG


def _pct(rel: float | None) -> str:
    return "n/a" if rel is None else f"{100 * rel:+.1f} %"


def _num(v: float | None, fmt: str = ".3f") -> str:
    return "n/a" if v is None else format(v, fmt)


def spacing_text(dx: float, dy: float) -> str:
    """A grid's node spacing, "200 × 200 m" or "5.1 × 9.3 km" (east–west × north–south)."""
    return f"{dx:.0f} × {dy:.0f} m" if max(dx, dy) < 2000 else f"{dx / 1e3:.1f} × {dy / 1e3:.1f} km"


def _spacing(src: dict) -> str:
    """A source's resolution, and its CRS when it is not lon/lat."""
    return spacing_text(*src["spacing_m"]) + ("" if src.get("epsg") == 4326 else f" in {src['crs']}")


def _reason(why: str, inp: dict) -> str:
    """A reason the run is not Table 1's, as the inputs were: the bundled grid blended with
    other sources is not "not the bundled asset"."""
    sources = inp.get("sources") or []
    if why.startswith("bathymetry is not the bundled") and len(sources) > 1:
        from meshviz.core.inputs.bathymetry import is_default_asset

        if is_default_asset(sources[0]["path"]):
            others = ", ".join(Path(src["path"]).name for src in sources[1:])
            return f"the bundled ETOPO-5 grid is blended with {others}"
    return why


def _worst_beta(beta: dict) -> str:
    """The worst β, and what a 0 means: eq. 8 gives 0 where an element's three edge lengths in
    the metric (integrated along the edges) break the triangle inequality, which a metric that
    varies across the element allows; the triangle itself is not degenerate (every mesh is
    validated)."""
    worst = beta.get("min")
    p1 = beta.get("p1")
    tail = f", 1 % below {p1:.3f}" if p1 is not None else ""
    if worst is not None and worst < 5e-4:
        return ("worst β 0 (the metric varies so much across some elements that their metric "
                f"edge lengths break the triangle inequality; not degenerate triangles){tail}")
    return f"worst β {_num(worst)}{tail}"


def _where(lon: float, lat: float) -> str:
    return f"{abs(lon):.2f}°{'W' if lon < 0 else 'E'} {abs(lat):.2f}°{'S' if lat < 0 else 'N'}"


def _row(label: str, text: str) -> str:
    """One line of the summary: the label in its column, then the text."""
    return f"  {label:<10} {text}"


def _cfl_lines(f: dict) -> list[str]:
    """The time step line (and, with --dt, the Courant line) from report["cfl"]."""
    if not f or f.get("dt_max_s") is None:
        return []
    e = f["element"]
    lines = [_row("time step", f"Δt ≤ {f['dt_max_s']:.1f} s at Courant 1: element "
                  f"{e['index']:,} at {_where(e['lon'], e['lat'])} (edge {e['shortest_edge_m'] / 1e3:.2f} "
                  f"km, D {e['depth_m']:.0f} m, r {e['anisotropy']:.1f}); p1 {f['p1_s']:.1f} s, p5 "
                  f"{f['p5_s']:.1f} s; {100 * f['near_limit_share']:.2f} % of elements within "
                  f"{f['near_limit_factor']:g} × Δt")]
    b = f.get("metric_bound") or {}
    if b.get("bound_s") is not None:
        lines.append(_row("metric", f"its own bound Δt ≤ {b['bound_s']:.1f} s (h⊥ {b['h_perp_km']:.2f} km at D "
                          f"{b['depth_m']:.0f} m, {_where(b['lon'], b['lat'])}): the mesh allows "
                          f"{f['dt_max_over_bound']:.2f} × that and {f['dt_max_over_p1']:.2f} × its elements' p1"))
    md = f.get("min_dt")
    if md:
        lines.append(_row("min dt", f"{md['asked_s']:g} s asked at Courant {md['courant']:g}: the mesh allows "
                          f"{md['allowed_s']:.1f} s ({'met' if md['met'] else 'NOT met'}, within "
                          f"{100 * md['tolerance']:g} %); the floored metric's bound "
                          f"{md['mesher_metric_bound']['bound_s']:.1f} s"))
    at = f.get("at_dt")
    if at:
        big = at["over_1_regions"]["largest"]
        where = (f" in {at['over_1_regions']['count']:,} regions, largest {big[0]['elements']:,} "
                 f"around {_where(big[0]['lon'], big[0]['lat'])}" if big else "")
        lines.append(_row("at Δt", f"{at['dt_s']:g} s: {100 * at['over_1_share']:.2f} % of elements "
                          f"({at['over_1_count']:,}) have Courant > 1 (max {at['courant_max']:.2f}){where}"))
    return lines


def summary_lines(report: dict) -> list[str]:
    """The summary of a ``meshviz mesh`` run, one string per line, from its report."""
    c = report["counts"]
    g = report["gauges"]
    t1 = report.get("table1") or {}
    # Table 1's percentages for Table 1's run only; otherwise the first line says why not
    rows = t1.get("rows", {}) if t1.get("comparable") else {}
    inp = report["input"]
    epsg = f"EPSG:{inp['crs_epsg']}" if inp.get("crs_epsg") else "custom CRS"
    why = [_reason(w, inp) for w in t1.get("not_comparable_because") or []]
    names = " + ".join(Path(src["path"]).name for src in inp.get("sources") or []) \
        or Path(inp["bathymetry"]).name
    lines = [f"{PROG}: mesh of {names} "
             f"(preset {report.get('preset') or 'custom'}"
             + ("" if t1.get("parameters_match_preset", True) else ", modified")
             + (f"; not Table 1's run: {'; '.join(why)}" if why else "")
             + f"; {inp['crs']}, {epsg})"]

    def vs(key, fmt):
        r = rows.get(key)
        return "" if not r else f"   Table 1: {format(r['paper'], fmt)} ({_pct(r['rel_diff'])})"

    for key in ("vertices", "elements", "edges"):
        lines.append(_row(key, f"{c[key]:>12,}{vs(key, ',')}"))
    lines.append(_row("boundary", f"{c['boundary_edges']:>12,} edges ({c['boundary_edges_coast']:,} coast, "
                      f"{c['boundary_edges_open']:,} open); islands {c['islands_kept']} kept, "
                      f"{c['islands_dropped']} dropped; {c['water_bodies_dropped']} water bodies dropped"))
    gp = g["paper"]
    for key, sym in (("beta", "β"), ("gamma", "γ")):
        r = rows.get(key)
        paper = f"   Table 1: {r['paper']:.2f} ({_pct(r['rel_diff'])})" if r else ""
        label = (g.get("mesher") or {}).get("metric") or "paper ∩ tidal"
        handed = "the paper's ∩ the tidal metric" if label == "paper ∩ tidal" else label
        mesher = (f"  (against the mesher's, {handed}: {_num(g['mesher'][key]['mean'])})"
                  if g.get("mesher") else "")
        lines.append(_row(f"{sym} ({key})", f"{_num(gp[key]['mean']):>12}{paper}{mesher}"))
    return lines + [line for section in _SECTIONS for line in section(report)]


def _quality(report: dict) -> list[str]:
    gp = report["gauges"]["paper"]
    return [_row("quality", f"against the paper's metric: {_worst_beta(gp['beta'])}, "
                 f"{gp['beta']['below_0.5']:,} elements with β < 0.5, "
                 f"{100 * gp['edges_in_unit_band']:.1f} % of edges in [1/√2, √2]")]


def _slope(report: dict) -> list[str]:
    regions = [a for a in report.get("anisotropy", []) if a["mesh"].get("count")]
    if not regions:
        return []
    return [_row("slope", "h⊥ min km / r p99, mesh (metric): " + "; ".join(
        f"{a['name']} {a['mesh']['h_perp_min_km']:.1f} / {a['mesh']['r_p99']:.1f} "
        f"({a['metric']['h_perp_min_km']:.1f} / {a['metric']['r_p99']:.1f})"
        if a["metric"].get("count") else
        f"{a['name']} {a['mesh']['h_perp_min_km']:.1f} / {a['mesh']['r_p99']:.1f}"
        for a in regions))]


def _section(key: str, label: str, text):
    """The lines of the report's part ``key``: one, ``text`` of it under ``label``, when the
    report has it, else none."""
    def lines(report: dict) -> list[str]:
        part = report.get(key)
        return [_row(label, text(part))] if part else []

    return lines


def _tides_text(t: dict) -> str:
    return (f"{t['constituent']} from {t['format']}: tidal r median {t['anisotropy_median']:.2f}, "
            f"max {t['anisotropy_max']:.2f} on {t['grid_nodes_anisotropic']:,} grid nodes; fastest "
            f"{t['major_axis_max_m_s']:.2f} m/s")


def _hydrostatic_text(h: dict) -> str:
    return (f"HC ≤ s in {100 * h['share_le_s']:.1f} % of elements, ≤ 2s in {100 * h['share_le_2s']:.1f} %; "
            f"worst HC/s {h['hc_max'] / h['s']:.2f}; rx0 max {h['rx0_max']:.2f}, p99 {h['rx0_p99']:.2f}")


def _raised_text(t: dict) -> str:
    """With --min-dt: where and how much the metric MMG2D was handed was raised."""
    return (f"h⊥ and h∥ floored at {t['min_dt_s']:g} s·√(gD)/{t['courant']:g} over "
            f"{100 * t['area_share']:.1f} % of the sea ({t['area_km2']:,.0f} km², "
            f"{100 * t['element_share']:.1f} % of elements), h⊥ × {t['h_perp_ratio_median']:.2f} median, "
            f"× {t['h_perp_ratio_max']:.1f} at most; eq. 5 (HC ≤ s) asked over "
            f"{100 * t['hc_le_s_before']:.1f} % of the sea before, {100 * t['hc_le_s_after']:.1f} % after")


def _orthogonality_text(o: dict) -> str:
    return (f"D-Flow FM's |cos| of edge and circumcentre link: median {o['p50']:.3f}, "
            f"p99 {o['p99']:.2f}; {100 * o['above_guideline_share']:.1f} % of inner edges above "
            f"{o['guideline']:g}; {100 * o['obtuse_share']:.1f} % of triangles obtuse "
            f"(largest angle {o['largest_angle_deg']['max']:.0f}°)")


def _segments(report: dict) -> list[str]:
    opens = report.get("open_segments")
    if opens is None:
        return []
    lands = [r for r in report.get("segments") or [] if r["kind"] != "open"]
    return [_row("segments", f"{len(opens)} open"
                 + (": " + "; ".join(
                     f"{o['name']} {o['nodes']:,} nodes, {o['length_km']:,.0f} km"
                     + (f" in {o['strings']} strings" if o["strings"] > 1 else "")
                     for o in opens) if opens else "")
                 + f"; {len(lands)} land strings")]


def _domain_text(d: dict) -> str:
    tags = ", ".join(f"{k} {v}" for k, v in d["tags"].items())
    return (f"{Path(d['file']).name}: tags {tags}; {d['mesh_nodes_floored']:,} nodes on the "
            f"bathymetry's land or missing data floored at {d['depth_floor_m']:g} m")


def _depths_text(md: dict) -> str:
    return (f"{', '.join(md['formats'])}: {md['nodes_raised']:,} nodes raised to "
            f"{md['min_output_depth_m']:g} m (--min-output-depth; {md['nodes_at_zero']:,} were at 0 m)")


def _sizes(report: dict) -> list[str]:
    """The predicted size and section 4's uniform grid, the sea's area, each source's part."""
    c, inp = report["counts"], report["input"]
    lines = [_row("predicted", f"{c['predicted_elements']:>12,} elements (density integral); "
                  f"uniform {c['uniform_grid_h_km']:g} km grid: {c['uniform_grid_squares']:,} squares"),
             _row("sea area", f"{c['sea_area_km2']:>12,.0f} km²")]
    if len(inp.get("sources") or []) > 1:
        lines.append(_row("sources", "; ".join(
            f"{Path(src['path']).name} {_spacing(src)}: {src['sea_area_km2']:,.0f} km²"
            for src in inp["sources"])))
    return lines


def _coastline(report: dict) -> list[str]:
    b = report["boundary"]
    fit = b.get("coast_fit") or {}
    steps = (("merged", "coast vertices merged"), ("slid", "slid along the isobath"),
             ("shifted", "moved off it within the bound"))
    # the coast repair after the passes: vertices closer than the metric allows, or in slivers
    done = [f"{fit[k]:,} {what}" for k, what in steps if fit.get(k)]
    off, far = fit.get("off_isobath", 0), fit.get("off_isobath_max_m", 0.0)
    if off and off == fit.get("shifted"):  # every vertex off the isobath is one moved on purpose
        done[-1] += f" (up to {far:.0f} m)"
        off = 0
    repaired = "; " + ", ".join(done) if done else ""
    off = f"; {off} vertices off the isobath, up to {far:.0f} m" if off else ""
    dev = f"max deviation {_num(b['max_deviation'])} × h (bound {b['hausdorff']:g})"
    return [_row("coastline", f"{dev}{repaired}{off}")]


def _rework_text(rw: dict | None) -> str:
    """The patches meshed again around the optimiser's worst elements (meshing/rework.py)."""
    if not rw or not rw.get("patches"):
        return ""
    n = rw["patches"]
    what = f", {n} patch{'es' if n != 1 else ''} around elements below β 0.3 meshed again"
    if not rw["kept"]:
        return f"{what}, none kept"
    free = f", the coast moved in {rw['coast_free']}" if rw.get("coast_free") else ""
    refused = (f", {rw['refused_anisotropy']} tr{'ies' if rw['refused_anisotropy'] != 1 else 'y'} refused for "
               "the slope's anisotropy" if rw.get("refused_anisotropy") else "")
    after = rw.get("worst_made", min(rw["worst_after"]))
    return f"{what} ({rw['kept']} kept{free}{refused}: their worst β {min(rw['worst_before']):.2f} → {after:.2f})"


def _passes(report: dict) -> list[str]:
    opt = report.get("optimised")
    opt = (f"; then {opt['flips']:,} flips, {opt['moves'] + opt.get('length_moves', 0):,} moves, "
           f"{opt.get('collapses', 0):,} collapses and {opt.get('splits', 0):,} splits in the "
           f"integrated metric{_rework_text(opt.get('rework'))} ({report['timings']['mesh']['optimise']:.1f} s)"
           if opt else "")
    # what MMG2D was handed beyond the metric itself (the gauges stay against the paper's)
    along = report.get("parameters", {}).get("mesher", {}).get("along_factor", 1.0)
    handed = f" (MMG2D handed h∥ ÷ {along:g} where anisotropic)" if along != 1.0 else ""
    total = report["timings"].get("total", 0)
    return [_row("passes", f"{len(report['passes']):>12}{handed}   time {total:.1f} s{opt}"),
            _row("files", ", ".join(report["files"].values()))]


#: The summary after the counts and the means, one function of the report per part, in order:
#: quality, slope, tides, eq. 4, time step, raised, orthogonality, segments, domain, depths,
#: sizes, coastline, passes and files.
_SECTIONS = (_quality, _slope, _section("tides", "tides", _tides_text),
             _section("hydrostatic", "eq. 4", _hydrostatic_text), lambda r: _cfl_lines(r.get("cfl")),
             _section("timestep", "raised", _raised_text),
             _section("orthogonality", "orthogonal", _orthogonality_text), _segments,
             _section("domain", "domain", _domain_text), _section("model_depths", "depths", _depths_text),
             _sizes, _coastline, _passes)


def print_summary(report: dict, stream) -> None:
    """Print the summary of ``report`` on ``stream`` (stdout); never raises: the run is done
    and its files written whatever happens to stdout (closed, broken, full, any encoding). A
    failure other than a reader that went away is one warning on stderr."""
    from .streams import write_out

    why = write_out("\n".join(summary_lines(report)) + "\n", stream)
    if why:
        from .common import warn

        warn(f"the summary could not be printed on stdout ({why}); report.json holds it")
