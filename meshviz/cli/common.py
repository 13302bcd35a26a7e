"""What every ``meshviz`` subcommand shares: messages, argument types and the progress line."""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
import warnings

from meshviz.core.errors import one_line
from meshviz.core.params import PRESETS
from meshviz.core.progress import Heartbeat, TileDone

from .signals import Terminated, interrupt_once  # noqa: F401 - used by the subcommands

PROG = "meshviz"


def err(message: str) -> None:
    """Print ``meshviz: error: <message>`` on one line of stderr (never raises)."""
    _say(f"{PROG}: error: {one_line(message)}")


def warn(message: str) -> None:
    """Print ``meshviz: warning: <message>`` on one line of stderr (never raises)."""
    _say(f"{PROG}: warning: {one_line(message)}")


def _say(line: str) -> None:
    ProgressLine.break_line()
    try:
        print(line, file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass  # stderr closed or broken: there is nowhere left to say it


@contextlib.contextmanager
def warnings_as_lines():
    """Show :class:`~meshviz.core.errors.MeshvizWarning` s as ``meshviz: warning:`` lines
    (each once); other warnings as Python shows them."""
    from meshviz.core.errors import MeshvizWarning

    with warnings.catch_warnings():
        warnings.simplefilter("always", MeshvizWarning)
        default = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if issubclass(category, MeshvizWarning):
                warn(str(message))
            else:
                default(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        yield


def os_message(exc: OSError) -> str:
    what = exc.strerror or one_line(exc) or type(exc).__name__
    return f"{exc.filename}: {what}" if exc.filename else what


def preset_default(getter, fmt=lambda v: f"{v:g}") -> str:
    """'6 coarse / 0.5 fine' — a default shown for every preset."""
    return " / ".join(f"{fmt(getter(p))} {name}" for name, p in PRESETS.items())


def hgrad_type(text: str) -> float | None:
    if text.strip().lower() in ("off", "none", "no", "false"):
        return None
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number > 1 or 'off', got {text!r}") from None


def positive_int(text: str) -> int:
    """An integer ≥ 1 (``--workers``, ``--levels``, ``--tiles``, ...): argparse names the flag
    in its one-line usage error."""
    try:
        value = float(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}")
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer ≥ 1, got {text!r}")
    return int(value)


def seconds_type(text: str) -> float:
    """A time in seconds, finite and > 0 (``--dt``)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a time in seconds, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a time > 0 s, got {text!r}")
    return value


def km_type(text: str) -> float:
    """A distance in km, finite and ≥ 0 (``--blend``)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a distance in km, got {text!r}") from None
    if not (0 <= value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a distance ≥ 0 km, got {text!r}")
    return value


def list_type(text: str) -> list[str]:
    """'a,b, c' → ['a', 'b', 'c']."""
    return [t.strip() for t in text.split(",") if t.strip()]


def scale_type(text: str) -> int | float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    return int(v) if v.is_integer() else v


class ProgressLine:
    """One progress line on ``stream``: rewritten with ``\\r`` on a TTY, plain lines otherwise."""

    #: The line being rewritten on a TTY, if any (a warning or error first ends it).
    active: "ProgressLine | None" = None

    @classmethod
    def break_line(cls) -> None:
        if cls.active is not None:
            cls.active.close()

    def __init__(self, stream=None, enabled: bool = True):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        try:
            self.tty = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self._width = 0
        self._open = False
        self.t0 = time.perf_counter()

    #: Seconds between heartbeat lines when stderr is not a terminal (a log file).
    BEAT_EVERY = 10.0

    def show(self, stage: str, *, step: int | None = None, total: int | None = None,
             vertices: int | None = None, elements: int | None = None, unit: str = "pass",
             note: str = "") -> None:
        if not self.enabled:
            return
        parts = [f"{PROG}: {stage:<11}"]
        if step is not None and total:
            parts.append(f"{unit} {step}/{total}")
        if vertices is not None:
            parts.append(f"{vertices:,} vertices")
        if elements is not None:
            parts.append(f"{elements:,} elements")
        parts.append(f"{time.perf_counter() - self.t0:.1f} s")
        if note:
            parts.append(note)
        text = "  ".join(parts)
        try:
            if self.tty:
                pad = max(self._width - len(text), 0)
                self.stream.write("\r" + text + " " * pad)
                self._width = len(text)
                self._open = True
                ProgressLine.active = self
            else:
                self.stream.write(text + "\n")
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False

    def progress(self, p) -> None:
        """Show a :class:`~meshviz.core.progress.Progress`: passes, tiles done / total, and
        heartbeats (elapsed time and ETA of a running pass or round)."""
        beat = isinstance(p, Heartbeat)
        if beat and not self._beat_due():
            return
        if p.stage == "tile":
            left = p.left if isinstance(p, (Heartbeat, TileDone)) else None
            rnd = (p.round if isinstance(p, (Heartbeat, TileDone)) else None) or 1
            note = ""
            if left is not None and p.step < p.total:  # past every estimate: say so, not "~0 s"
                note = (f"~{left:.0f} s left" if left >= 1.0 else
                        "the last tiles are taking longer" if p.step > 0 else
                        "no tile has finished yet")
            self.show(f"tiles r{rnd}", step=int(p.step), total=p.total, unit="tile",
                      elements=p.elements or None, note=note)
            return
        rounds = p.stage == "optimise" and not beat
        if rounds and not self._beat_due():
            return  # the optimiser's rounds come several a second: in a log, a line every BEAT_EVERY s
        passes = p.stage in ("remesh", "done") or rounds
        note = p.message if rounds else ""
        if beat:
            note = f"running {p.running:.0f} s" + (f", ~{p.left:.0f} s left" if p.left else "")
        self.show(p.stage, step=int(p.step) if passes else None, total=p.total if passes else None,
                  vertices=p.vertices, elements=p.elements or None, note=note,
                  unit="round" if rounds else "pass")

    def beat(self, stage: str, seconds: float, **counts) -> None:
        """A heartbeat of a long step that yields no Progress (the writers): a line every
        :data:`BEAT_EVERY` s when stderr is not a terminal, the rewritten line otherwise."""
        if self._beat_due():
            self.show(stage, note=f"running {seconds:.0f} s", **counts)

    def _beat_due(self) -> bool:
        """Whether a heartbeat is shown now: always on a terminal (the line is rewritten),
        every :data:`BEAT_EVERY` s in a log file."""
        if self.tty:
            return True
        now = time.perf_counter()
        if now - getattr(self, "_last_beat", -1e9) < self.BEAT_EVERY:
            return False
        self._last_beat = now
        return True

    def close(self) -> None:
        if ProgressLine.active is self:
            ProgressLine.active = None
        if self._open:
            try:
                self.stream.write("\n")
                self.stream.flush()
            except (OSError, ValueError):
                pass
            self._open = False
            self._width = 0

