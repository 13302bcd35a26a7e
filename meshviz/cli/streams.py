"""stdout and stderr as a user's shell hands them over: any encoding, closed, or broken.

Under ``PYTHONIOENCODING=ascii`` (or a C locale, or a Windows code page) the summary's "β",
"γ", "h⊥", "°" and "×" cannot be encoded: :func:`prepare_streams` gives both streams an error
handler that writes ASCII spellings instead ("beta", "gamma", "h-perp", "deg", "x"), so every
line is still printed and readable. A closed stdout (``>&-``) is None in Python; a broken one
(EPIPE, a full disk: ``> /dev/full``) raises on write or at the interpreter's final flush.
:func:`write_out` writes a finished run's summary whatever happens to stdout, so that the files
and the exit status of ``meshviz mesh`` are what they would have been.
"""

from __future__ import annotations

import codecs
import os
import sys
import unicodedata

#: The error handler's name (codecs registry).
HANDLER = "meshviz-ascii"
#: What meshviz prints that ASCII has no letter for, in ASCII spellings.
ASCII = {
    "β": "beta", "γ": "gamma", "σ": "sigma", "θ": "theta", "π": "pi", "Δ": "d", "∇": "grad ",
    "⊥": "-perp", "∥": "-par", "°": " deg", "×": "x", "≤": "<=", "≥": ">=", "≈": "~",
    "±": "+/-", "√": "sqrt", "∩": "&", "·": "*", "²": "^2", "³": "^3", "⁻¹": "^-1",
    "−": "-", "–": "-", "—": "--", "…": "...", "′": "'", "″": '"', "→": "->", "µ": "u",
    "μ": "u", "’": "'", "‘": "'", "“": '"', "”": '"',
}
#: Characters meshviz's messages use, to test whether a stream can encode them.
_SAMPLE = "β×°≤√⊥"


def _ascii(text: str) -> str:
    """``text`` in ASCII: meshviz's own spellings, then accents dropped, then "?"."""
    out = []
    i = 0
    while i < len(text):
        pair = text[i:i + 2]
        if pair in ASCII:
            out.append(ASCII[pair])
            i += 2
            continue
        ch = text[i]
        if ch in ASCII:
            out.append(ASCII[ch])
        elif ord(ch) < 128:
            out.append(ch)
        else:
            plain = unicodedata.normalize("NFKD", ch).encode("ascii", "ignore").decode()
            out.append(plain or "?")
        i += 1
    return "".join(out)


def _handler(exc: UnicodeError):
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    run = exc.object[exc.start:exc.end]
    if run.endswith("°") and exc.object[exc.end:exc.end + 1] in ("N", "S", "E", "W"):
        run = run[:-1]  # 5.52°W is 5.52W: the compass letter says it is an angle
    return _ascii(run), exc.end


codecs.register_error(HANDLER, _handler)


def _cannot_encode(stream) -> bool:
    try:
        _SAMPLE.encode(stream.encoding or "ascii", errors="strict")
        return False
    except (LookupError, UnicodeEncodeError, TypeError):
        return True


def prepare_streams() -> None:
    """Give stdout and stderr the ASCII fallback when their encoding cannot write meshviz's
    symbols (UTF-8 streams are left exactly as they are)."""
    for stream in (sys.stdout, sys.stderr):
        if stream is None or not hasattr(stream, "reconfigure"):
            continue
        try:
            if _cannot_encode(stream):
                stream.reconfigure(errors=HANDLER)
        except (ValueError, OSError, AttributeError):
            pass  # a closed or detached stream: nothing will be written to it anyway


def silence_stdout() -> None:
    """Point file descriptor 1 at /dev/null, so that the interpreter's last flush of a broken
    stdout neither fails nor prints "Exception ignored"."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):
        pass


def write_out(text: str, stream=None) -> str | None:
    """Write ``text`` to ``stream`` (default stdout) and flush, never raising.

    Returns None when written, or why not ("stdout is closed", the OS's reason) for the caller
    to mention; a reader that went away (EPIPE, ``| head``) returns "" (nothing to say).
    """
    stream = sys.stdout if stream is None else stream
    if stream is None:
        return "it is closed"
    try:
        stream.write(text)
        stream.flush()
        return None
    except BrokenPipeError:
        silence_stdout()
        return ""
    except OSError as exc:
        silence_stdout()
        return exc.strerror or type(exc).__name__
    except UnicodeEncodeError as exc:  # a stream prepare_streams could not give the fallback
        return f"its encoding {exc.encoding} cannot write {exc.object[exc.start:exc.end]!r}"
    except ValueError:  # closed file
        return "it is closed"
