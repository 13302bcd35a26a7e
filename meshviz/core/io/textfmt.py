"""Rows of numbers as text, formatted by numpy rather than one Python call per row.

The ASCII writers (MSH, fort.14, gr3, 2DM) print millions of rows. Integers are turned into
digits with array arithmetic; floats with numpy's shortest round-trip repr (float64 as float64,
float32 as float32), so every value reads back bit-exactly. Columns are joined by one space and
rows end with a newline; padding never reaches the file.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

#: Rows formatted per piece: bounded memory (a few tens of MB) and few Python-level calls.
CHUNK = 1 << 18
#: Longest shortest-repr text of a float (sign, 17 digits, point, exponent) per item size.
_FLOAT_WIDTH = {4: 16, 8: 25}


def rows(columns: Sequence[np.ndarray], chunk: int = CHUNK) -> Iterator[bytes]:
    """Text of the rows ``columns[0][i] columns[1][i] ...``, one line each, in pieces.

    Parameters
    ----------
    columns : sequence of (m,) arrays
        Integers (any sign), floats (finite; float32 printed at float32 precision) or byte
        strings (``S`` dtype, printed as they are). All of the same length.
    chunk : int
        Rows per yielded piece.

    Yields
    ------
    bytes
        Consecutive pieces; their concatenation is the whole text.
    """
    m = len(columns[0])
    for lo in range(0, m, chunk):
        hi = min(m, lo + chunk)
        parts = []
        for c in columns:
            parts.append(_matrix(np.asarray(c[lo:hi])))
            parts.append(np.full((hi - lo, 1), ord(" "), np.uint8))
        parts[-1][:] = ord("\n")
        buf = np.concatenate(parts, axis=1)
        yield buf[buf != 0].tobytes()


def write_rows(f, columns: Sequence[np.ndarray]) -> None:
    """Write :func:`rows` of ``columns`` to the binary file ``f``."""
    for piece in rows(columns):
        f.write(piece)


def _matrix(c: np.ndarray) -> np.ndarray:
    """(m, w) uint8: the text of each value, NUL-padded."""
    if c.dtype.kind in "iu":
        return _int_matrix(c.astype(np.int64))
    if c.dtype.kind == "f":
        width = _FLOAT_WIDTH.get(c.dtype.itemsize, 25)
        s = c.astype(f"S{width}")
        return s.view(np.uint8).reshape(len(c), width)
    if c.dtype.kind == "S":
        return c.view(np.uint8).reshape(len(c), c.dtype.itemsize)
    raise TypeError(f"cannot format dtype {c.dtype} as text")


def _int_matrix(v: np.ndarray) -> np.ndarray:
    """(m, w) uint8 decimal digits of ``v``, right-aligned, NUL on the left."""
    neg = v < 0
    a = np.abs(v)
    top = int(a.max()) if a.size else 0
    width = len(str(top)) + (1 if neg.any() else 0)
    out = np.zeros((len(v), width), np.uint8)
    ndig = np.ones(len(v), np.int64)
    power = 10
    while power <= top:
        ndig += a >= power
        power *= 10
    rest = a.copy()
    for j in range(width - 1, -1, -1):
        out[:, j] = 48 + rest % 10
        rest //= 10
    cols = np.arange(width)
    first = width - ndig  # column of the leading digit
    out[cols[None, :] < first[:, None]] = 0
    if neg.any():
        out[np.flatnonzero(neg), first[neg] - 1] = ord("-")
    return out
