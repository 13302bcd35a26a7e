"""What every subcommand shares (meshviz.cli.common): argument types that take what the help
says and refuse the rest in one argparse message, and the progress line (rewritten on a
terminal, plain lines in a log, heartbeats at most every BEAT_EVERY seconds there, a warning or
error ending a rewritten line first)."""

from __future__ import annotations

import argparse
import io

import pytest

import meshviz.cli.common as common
from meshviz.cli.common import (
    ProgressLine,
    err,
    hgrad_type,
    km_type,
    list_type,
    positive_int,
    preset_default,
    scale_type,
    seconds_type,
    warn,
)
from meshviz.core.progress import Heartbeat, Progress


@pytest.mark.parametrize("fn, text, value", [
    (km_type, "0", 0.0), (km_type, "2.5", 2.5), (seconds_type, "120", 120.0),
    (positive_int, "6_000_000", 6_000_000), (positive_int, "4e2", 400), (hgrad_type, "1.3", 1.3),
    (hgrad_type, "off", None), (hgrad_type, " None ", None), (scale_type, "2", 2), (scale_type, "1.5", 1.5),
    (list_type, "nc, msh,,vtu ", ["nc", "msh", "vtu"])])
def test_argument_types_take_what_the_help_says(fn, text, value):
    got = fn(text)
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("fn, text, needle", [
    (km_type, "-1", "≥ 0 km"), (km_type, "inf", "≥ 0 km"), (km_type, "far", "distance in km"),
    (seconds_type, "0", "> 0 s"), (seconds_type, "nan", "> 0 s"), (seconds_type, "x", "seconds"),
    (positive_int, "2.5", "integer"), (positive_int, "four", "integer"),
    (hgrad_type, "steep", "number > 1 or 'off'"), (scale_type, "big", "number")])
def test_argument_types_refuse_the_rest(fn, text, needle):
    with pytest.raises(argparse.ArgumentTypeError, match=needle):
        fn(text)


def test_preset_defaults_are_shown_for_both_presets():
    assert preset_default(lambda p: p.metric.h_min / 1e3) == "6 coarse / 0.5 fine"


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_a_log_gets_plain_lines_a_terminal_one_rewritten_line():
    log = io.StringIO()
    line = ProgressLine(log)
    line.show("remesh", step=2, total=4, vertices=12_345, elements=23_456)
    line.show("done", step=4, total=4)
    rows = log.getvalue().splitlines()
    assert len(rows) == 2 and rows[0].startswith("meshviz: remesh       pass 2/4  12,345 vertices  23,456 elements")
    assert rows[0].endswith(" s") and "\r" not in log.getvalue()
    tty = Tty()
    line = ProgressLine(tty)
    line.show("remesh", step=1, total=4, vertices=1_000_000)
    line.show("done")
    out = tty.getvalue()
    assert out.startswith("\r") and out.count("\r") == 2 and "\n" not in out
    # the shorter second text is padded over the first
    first, second = out.split("\r")[1:]
    assert len(second) == len(first)
    line.close()
    assert tty.getvalue().endswith("\n")


def test_a_warning_or_an_error_first_ends_the_rewritten_line(capsys, monkeypatch):
    tty = Tty()
    monkeypatch.setattr(ProgressLine, "active", None)
    ProgressLine(tty).show("seed")
    warn("careful\nthere")
    err("broken")
    assert tty.getvalue().endswith("\n")  # the line was ended before the messages
    assert capsys.readouterr().err == "meshviz: warning: careful there\nmeshviz: error: broken\n"


def test_heartbeats_in_a_log_are_throttled(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(common.time, "perf_counter", lambda: clock[0])
    log = io.StringIO()
    line = ProgressLine(log)
    beat = Heartbeat("remesh", 1, 4, 10, 20, 0.0, "", running=3.0, left=7.0)
    line.progress(beat)
    clock[0] += ProgressLine.BEAT_EVERY - 0.1
    line.progress(beat)  # too soon: not shown
    clock[0] += 0.2
    line.progress(beat)
    rows = log.getvalue().splitlines()
    assert len(rows) == 2 and all("running 3 s, ~7 s left" in r for r in rows)
    # a landed pass is always shown
    line.progress(Progress("remesh", 2, 4, 10, 20, 0.0, ""))
    assert len(log.getvalue().splitlines()) == 3


def test_the_optimisers_rounds_in_a_log_are_one_line_per_beat_with_their_counts(monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(common.time, "perf_counter", lambda: clock[0])
    log = io.StringIO()
    line = ProgressLine(log)
    for k in range(1, 31):  # thirty rounds within a second
        line.progress(Progress("optimise", k, 30, 10, 20, 0.0, f"{k} edge flips"))
        clock[0] += 0.03
    rows = log.getvalue().splitlines()
    assert rows == [rows[0]] and "round 1/30" in rows[0] and rows[0].endswith("1 edge flips")
    clock[0] += ProgressLine.BEAT_EVERY
    line.progress(Progress("optimise", 31, 40, 10, 20, 0.0, "31 edge flips"))
    assert len(log.getvalue().splitlines()) == 2 and "round 31/40" in log.getvalue()


def test_the_optimisers_rounds_on_a_terminal_rewrite_one_line():
    class Tty(io.StringIO):
        def isatty(self):
            return True

    out = Tty()
    line = ProgressLine(out)
    for k in range(1, 6):
        line.progress(Progress("optimise", k, 5, 10, 20, 0.0, f"{k} edge flips"))
    assert out.getvalue().count("\r") == 5 and "\n" not in out.getvalue() and "round 5/5" in out.getvalue()
