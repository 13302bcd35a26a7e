"""Rows of numbers as text, formatted by numpy rather than one Python call per value.

The ASCII writers (MSH, fort.14, gr3, 2DM) print millions of rows. Integers become digits by
array arithmetic (four at a time, from a table). Floats are printed so that they read back
bit-exactly, in the same precision (float64 as float64, float32 as float32):

- values whose binary exponent k lies in a range where it is exact with 64-bit integers
  (float64: 2^16 ≤ |x| < 2^52, i.e. projected coordinates in metres; float32: 2^-10 ≤ |x| <
  2^23, i.e. depths and sizes) are printed in fixed point with D decimals,
  D = ⌊(p − k) log10 2⌋ + 1 (p = 52 or 23 mantissa bits): then 10^-D is below the value's
  spacing, so the nearest D-decimal number reads back as the same float. The decimals come from
  the exact binary fraction by integer arithmetic (no rounding error), trailing zeros removed;
- other values (rare: |x| < 65 m in metres, lon/lat) use numpy's shortest round-trip repr,
  one Python call a value, the slow path (docs/performance.md).

Columns are joined by one space and rows end with a newline; padding never reaches the file.

The model grids print the same columns (node numbers, x and y, the triangles) several times
over when ``--format all`` writes them in one process: the text of each column piece, and of
each piece of rows, is kept, keyed by a digest of the values, up to :data:`CACHE_BYTES`, and
formatted once.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from collections.abc import Iterator, Sequence

import numpy as np

#: Rows formatted per piece: bounded memory (a few tens of MB) and few Python-level calls.
CHUNK = 1 << 18
#: Bytes of formatted column pieces kept for reuse (least recently used dropped first).
CACHE_BYTES = 1 << 30
_cache: OrderedDict[bytes, np.ndarray | bytes] = OrderedDict()
_cached = [0]
#: Longest shortest-repr text of a float (sign, 17 digits, point, exponent) per item size.
_FLOAT_WIDTH = {4: 16, 8: 25}
#: "0000" ... "9999" as (10000, 4) uint8.
_DIGITS4 = np.frombuffer("".join(f"{i:04d}" for i in range(10000)).encode(),
                         np.uint8).reshape(10000, 4)
_POW10 = np.array([10**k for k in range(1, 19)], dtype=np.int64)
_LOG10_2 = np.log10(2.0)
#: (mantissa bits, smallest and largest binary exponent of the exact fixed-point path).
_FIXED = {8: (52, 16, 52), 4: (23, -10, 23)}


def rows(columns: Sequence[np.ndarray], chunk: int = CHUNK) -> Iterator[bytes]:
    """Text of the rows ``columns[0][i] columns[1][i] ...``, one line each, in pieces.

    Parameters
    ----------
    columns : sequence of (m,) arrays
        Integers (any sign), finite floats (float32 printed at float32 precision) or byte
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
        pieces = [np.ascontiguousarray(c[lo:hi]) for c in columns]
        keys = [_key(c) for c in pieces]
        whole = b"rows" + b"".join(keys) if all(keys) else None
        if whole is not None and whole in _cache:  # the same rows printed before
            _cache.move_to_end(whole)
            yield _cache[whole]
            continue
        parts = []
        for c, key in zip(pieces, keys):
            parts.append(_cached_matrix(c, key))
            parts.append(np.full((hi - lo, 1), ord(" "), np.uint8))
        parts[-1][:] = ord("\n")
        buf = np.concatenate(parts, axis=1)
        text = buf[buf != 0].tobytes()
        if whole is not None:
            _keep(whole, text, len(text))
        yield text


def write_rows(f, columns: Sequence[np.ndarray]) -> None:
    """Write :func:`rows` of ``columns`` to the binary file ``f``."""
    for piece in rows(columns):
        f.write(piece)


def _key(c: np.ndarray) -> bytes | None:
    """A digest of a column piece's values and dtype; None for pieces not worth keeping."""
    if c.dtype.kind == "S" or len(c) < 4096:
        return None
    h = hashlib.sha1(c.dtype.str.encode())  # the fastest digest here; the data is not hostile
    h.update(memoryview(c).cast("B"))
    return h.digest()


def _keep(key: bytes, value, nbytes: int) -> None:
    _cache[key] = value
    _cached[0] += nbytes
    while _cached[0] > CACHE_BYTES and _cache:
        old = _cache.popitem(last=False)[1]
        _cached[0] -= old.nbytes if isinstance(old, np.ndarray) else len(old)


def _cached_matrix(c: np.ndarray, key: bytes | None) -> np.ndarray:
    """:func:`_matrix` of ``c``, from the cache when the same values were formatted before."""
    if key is None:
        return _matrix(c)
    hit = _cache.get(key)
    if hit is not None:
        _cache.move_to_end(key)
        return hit
    out = _matrix(c)
    out.flags.writeable = False  # shared: rows() only reads it
    _keep(key, out, out.nbytes)
    return out


def _matrix(c: np.ndarray) -> np.ndarray:
    """(m, w) uint8: the text of each value, NUL-padded."""
    if c.dtype.kind in "iu":
        return _int_matrix(c.astype(np.int64))
    if c.dtype.kind == "f":
        return _float_matrix(c)
    if c.dtype.kind == "S":
        return c.view(np.uint8).reshape(len(c), c.dtype.itemsize)
    raise TypeError(f"cannot format dtype {c.dtype} as text")


def _ndigits(a: np.ndarray) -> np.ndarray:
    """Decimal digits of the non-negative int64 ``a`` (1 for 0)."""
    return 1 + np.searchsorted(_POW10, a, side="right")


def _int_matrix(v: np.ndarray, pad_to: int | None = None) -> np.ndarray:
    """(m, w) uint8 decimal digits of ``v``, right-aligned, NUL on the left; with ``pad_to``,
    exactly that many digits, zero-padded (for the decimals of a fixed-point number)."""
    neg = v < 0
    a = np.abs(v)
    ndig = _ndigits(a)
    digits = pad_to if pad_to is not None else int(ndig.max(initial=1))
    groups = -(-digits // 4)
    out = np.empty((len(v), 4 * groups), np.uint8)
    rest = a.copy()
    for g in range(groups - 1, -1, -1):
        out[:, 4 * g:4 * g + 4] = _DIGITS4[rest % 10000]
        rest //= 10000
    out = out[:, 4 * groups - digits:]
    if pad_to is not None:
        return out
    sign = int(neg.any())
    if sign:
        out = np.concatenate([np.zeros((len(v), 1), np.uint8), out], axis=1)
    first = out.shape[1] - ndig  # column of the leading digit
    out[np.arange(out.shape[1])[None, :] < first[:, None]] = 0
    if sign:
        out[np.flatnonzero(neg), first[neg] - 1] = ord("-")
    return out


def _float_matrix(c: np.ndarray) -> np.ndarray:
    """(m, w) uint8 text of finite floats that read back exactly (see the module docstring)."""
    bits, k_lo, k_hi = _FIXED.get(c.dtype.itemsize, (0, 1, 0))
    x = c.astype(np.float64)  # exact for float32
    ax = np.abs(x)
    k = np.frexp(ax)[1] - 1  # ax in [2^k, 2^(k+1))
    fast = (k >= k_lo) & (k < k_hi) & (ax > 0)
    parts: list[tuple[np.ndarray, np.ndarray]] = []
    if (~fast).any():
        idx = np.flatnonzero(~fast)
        width = _FLOAT_WIDTH.get(c.dtype.itemsize, 25)
        s = c[idx].astype(f"S{width}")
        parts.append((idx, s.view(np.uint8).reshape(len(idx), width)))
    if fast.any():
        dec = np.floor((bits - k) * _LOG10_2).astype(np.int64) + 1
        for d in np.unique(dec[fast]).tolist():
            idx = np.flatnonzero(fast & (dec == d))
            parts.append((idx, _fixed(x[idx], k[idx], bits, d)))
    width = max(p.shape[1] for _, p in parts)
    out = np.zeros((len(c), width), np.uint8)
    for idx, p in parts:
        out[idx, :p.shape[1]] = p
    return out


def _fixed(x: np.ndarray, k: np.ndarray, bits: int, d: int) -> np.ndarray:
    """Fixed-point text with ``d`` decimals (trailing zeros dropped) of floats with binary
    exponents ``k``; exact integer arithmetic on the binary fraction."""
    ax = np.abs(x)
    whole = np.floor(ax)
    # the fraction is a multiple of the spacing 2^(k - bits): an exact integer count of it
    shift = (bits - k).astype(np.int64)
    count = np.ldexp(ax - whole, shift.astype(np.int32)).astype(np.uint64)
    scaled = count * np.uint64(5**d)  # fraction × 10^d × 2^(shift - d), < 2^63 in range
    s = (shift - d).astype(np.uint64)  # ≥ 0; 0 only when the value is a multiple of 0.5
    half = np.where(s > 0, np.left_shift(np.uint64(1), np.maximum(s, np.uint64(1)) - np.uint64(1)),
                    np.uint64(0))
    frac = ((scaled + half) >> s).astype(np.int64)  # round to nearest
    whole = whole.astype(np.int64)
    carry = frac >= 10**d
    whole[carry] += 1
    frac[carry] -= 10**d
    ints = _int_matrix(np.where(x < 0, -whole, whole))
    neg_zero = (x < 0) & (whole == 0)
    if neg_zero.any():  # -0.5 → "-0.5": the integer part alone lost the sign
        ints = np.concatenate([np.zeros((len(x), 1), np.uint8), ints], axis=1)
        col = ints.shape[1] - 2
        ints[neg_zero, col] = ord("-")
    decimals = _int_matrix(frac, pad_to=d)
    trailing = np.logical_and.accumulate(decimals[:, ::-1] == ord("0"), axis=1)[:, ::-1]
    trailing[:, 0] = False  # keep one decimal: "5.0", not "5."
    decimals[trailing] = 0
    point = np.full((len(x), 1), ord("."), np.uint8)
    return np.concatenate([ints, point, decimals], axis=1)
