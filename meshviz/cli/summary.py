"""The summary ``meshviz mesh`` prints on stdout, from report.json's figures."""

from __future__ import annotations

from pathlib import Path

from .common import PROG


def _pct(rel: float | None) -> str:
    return "n/a" if rel is None else f"{100 * rel:+.1f} %"


def _num(v: float | None, fmt: str = ".3f") -> str:
    return "n/a" if v is None else format(v, fmt)


def print_summary(report: dict, stream) -> None:
    c = report["counts"]
    g = report["gauges"]
    t1 = report.get("table1") or {}
    # Table 1's percentages only for Table 1's run (preset, bundled asset, whole grid,
    # parameters unchanged); otherwise say why they are not shown.
    rows = t1.get("rows", {}) if t1.get("comparable") else {}
    inp = report["input"]
    epsg = f"EPSG:{inp['crs_epsg']}" if inp.get("crs_epsg") else "custom CRS"
    why = t1.get("not_comparable_because") or []
    lines = [f"{PROG}: mesh of {Path(inp['bathymetry']).name} "
             f"(preset {report.get('preset') or 'custom'}"
             + ("" if t1.get("parameters_match_preset", True) else ", modified")
             + (f"; not Table 1's run: {'; '.join(why)}" if why else "")
             + f"; {inp['crs']}, {epsg})"]

    def vs(key, fmt):
        r = rows.get(key)
        return "" if not r else f"   Table 1: {format(r['paper'], fmt)} ({_pct(r['rel_diff'])})"

    for key in ("vertices", "elements", "edges"):
        lines.append(f"  {key:<10} {c[key]:>12,}{vs(key, ',')}")
    lines.append(f"  {'boundary':<10} {c['boundary_edges']:>12,} edges ({c['boundary_edges_coast']:,} coast, "
                 f"{c['boundary_edges_open']:,} open); islands {c['islands_kept']} kept, "
                 f"{c['islands_dropped']} dropped; {c['water_bodies_dropped']} water bodies dropped")
    for key, sym in (("beta", "β"), ("gamma", "γ")):
        r = rows.get(key)
        paper = f"   Table 1: {r['paper']:.2f} ({_pct(r['rel_diff'])})" if r else ""
        lines.append(f"  {sym + ' (' + key + ')':<10} mesher {_num(g['mesher'][key]['mean'])}  "
                     f"raw {_num(g['raw'][key]['mean'])}{paper}")
    lines.append(f"  {'predicted':<10} {c['predicted_elements']:>12,} elements (density integral); "
                 f"uniform {c['uniform_grid_h_km']:g} km grid: {c['uniform_grid_squares']:,} squares")
    lines.append(f"  {'sea area':<10} {c['sea_area_km2']:>12,.0f} km²")
    b = report["boundary"]
    lines.append(f"  {'coastline':<10} max deviation {_num(b['max_deviation'])} × h "
                 f"(bound {b['hausdorff']:g})")
    lines.append(f"  {'passes':<10} {len(report['passes']):>12}   time {report['timings'].get('total', 0):.1f} s")
    lines.append(f"  {'files':<10} " + ", ".join(report["files"].values()))
    try:
        stream.write("\n".join(lines) + "\n")
        stream.flush()
    except BrokenPipeError:  # pragma: no cover - e.g. `meshviz mesh … | head -1`
        pass
