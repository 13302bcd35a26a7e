"""Every documented default is the code's: the tables of docs/parameters.md and docs/tides.md
and the defaults ``meshviz mesh --help`` prints, read as a user reads them (their units
converted by hand: km on the command line, metres in the core), against the presets and the
parameter dataclasses."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from meshviz.core.extrude import ExtrudeParams
from meshviz.core.meshing.tiling.plan import TilingParams
from meshviz.core.params import COARSE, FINE, DomainParams, MesherParams, TideParams

DOCS = Path(__file__).resolve().parents[1] / "docs"


def table(path: Path, first_header: str) -> dict[str, list[str]]:
    """The markdown table whose header starts with ``| first_header |``: first cell → cells."""
    lines = path.read_text(encoding="utf-8").splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith(f"| {first_header} |"))
    rows = {}
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return rows


def number(text: str) -> float:
    return float(text.replace(" ", "").replace("\u202f", "").replace(",", ""))


def test_the_metric_table_is_table_1_of_the_presets():
    rows = table(DOCS / "parameters.md", "parameter")  # the first table: [metric]
    km = {"h_star", "h_min", "h_max"}
    seen = set()
    for cell, (flag, coarse, fine, _) in rows.items():
        names = re.findall(r"`(\w+)`", cell)
        for k, name in enumerate(names):
            for preset, text in ((COARSE, coarse), (FINE, fine)):
                value = number(text.split(",")[k]) * (1e3 if name in km else 1.0)
                assert getattr(preset.metric, name) == pytest.approx(value), (name, preset.name)
            seen.add(name)
        assert ("(km)" in flag) == bool(km & set(names)), cell  # the flag's unit as stated
    assert seen == {"D_star", "h_star", "s", "h_min", "h_max", "depth_min", "max_anisotropy"}


def _defaults_table(header_row_start: str) -> dict[str, str]:
    text = (DOCS / "parameters.md").read_text(encoding="utf-8")
    section = text[text.index(header_row_start):]
    lines = section.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("| parameter |"))
    out = {}
    for ln in lines[start + 2:]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", ln.strip("|"))]
        out[cells[0].strip("`")] = cells[2]
    return out


def test_the_domain_and_mesher_defaults():
    d, m = DomainParams(), MesherParams()
    dom = _defaults_table("### `[domain]`")
    assert d.crs is None and "UTM" in dom["crs"]
    assert d.grid_spacing is None and "finest spacing" in dom["grid_spacing"]
    assert d.island_area_factor == number(dom["island_area_factor"])
    assert d.channel_factor == number(dom["channel_factor"])
    mes = _defaults_table("### `[mesher]`")
    assert m.hgrad is None and mes["hgrad"] == "off"
    for name in ("max_passes", "tolerance", "hausdorff", "max_elements"):
        assert getattr(m, name) == number(mes[name]), name
    assert m.move_coast is True and m.optimise is True
    assert mes["move_coast"] == mes["optimise"] == "true"
    # both presets share them
    assert COARSE.mesher == FINE.mesher == m and COARSE.domain == FINE.domain == d


def test_the_tide_defaults():
    text = (DOCS / "tides.md").read_text(encoding="utf-8").splitlines()
    t = TideParams()
    found = {}
    for ln in text:
        m = re.match(r"\| `(\w+)` \| `--[\w-]+` \| [^|]* \| ([^|]+) \|", ln)
        if m:
            found[m.group(1)] = m.group(2).strip()
    assert set(found) == {"path", "format", "constituent", "tidal_depth", "blend_width",
                          "tidal_fraction", "isotropy_threshold", "min_speed"}
    assert t.path is None and found["path"] == "none"
    assert t.format is None and found["format"] == "detected"
    assert t.constituent == found["constituent"] == "m2"
    for name in ("tidal_depth", "blend_width", "tidal_fraction", "isotropy_threshold", "min_speed"):
        assert getattr(t, name) == number(found[name]), name


def test_the_run_options_extrude_and_tiling_defaults():
    text = (DOCS / "parameters.md").read_text(encoding="utf-8")
    e = ExtrudeParams()
    assert "`--levels N` (σ-layers, 10)" in text and e.levels == 10
    assert "sinh(θk/N)/sinh θ, 0)" in text and e.stretch == 0.0
    assert "`--min-depth M` (m, 1)" in text and e.min_depth == 1.0
    tp = TilingParams()
    spaced = lambda n: f"{n:,}".replace(",", " ")  # noqa: E731 (the docs' thousands separator)
    assert f"`threshold` (predicted elements, {spaced(tp.threshold)})" in text
    assert f"`tile_elements` (predicted elements per tile, {spaced(tp.tile_elements)})" in text
    assert f"round 2, {tp.band_layers})" in text


def _help(sub: str) -> str:
    import contextlib
    import io

    from meshviz.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([sub, "--help"]) == 0
    text = out.getvalue()
    return " ".join(text[text.index("options:"):].split())  # argparse wraps lines; no usage


def test_the_help_prints_both_presets_defaults_in_the_flags_units():
    text = _help("mesh")
    km = {"h_star", "h_min", "h_max"}
    for flag, name in (("--D-star", "D_star"), ("--h-star", "h_star"), ("--s", "s"),
                       ("--h-min", "h_min"), ("--h-max", "h_max"), ("--depth-min", "depth_min"),
                       ("--max-anisotropy", "max_anisotropy")):
        m = re.search(rf"{re.escape(flag)} \S+ .*?\(default: ([\d.]+) coarse / ([\d.]+) fine\)", text)
        assert m, flag
        f = 1e3 if name in km else 1.0
        assert float(m.group(1)) * f == getattr(COARSE.metric, name), flag
        assert float(m.group(2)) * f == getattr(FINE.metric, name), flag
    m = re.search(r"--max-passes N .*?\(default: (\d+) coarse / (\d+) fine\)", text)
    assert int(m.group(1)) == int(m.group(2)) == MesherParams().max_passes
    m = re.search(r"--max-elements N .*?\(default: ([\d,]+) coarse", text)
    assert number(m.group(1)) == MesherParams().max_elements
    m = re.search(r"--min-output-depth M .*?\(default: ([\d.]+)\)", text)
    assert float(m.group(1)) == 1.0
    assert "default: nc,msh,vtu)" in text
    tp = TilingParams()
    spaced = lambda n: f"{n:,}".replace(",", " ")  # noqa: E731 (the help's thousands separator)
    assert (f"(default: tiles of about {spaced(tp.tile_elements)} predicted elements above "
            f"{spaced(tp.threshold)} predicted, else one)") in text
