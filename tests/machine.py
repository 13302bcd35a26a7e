"""How slow this machine is right now, for the few waits a test must bound.

A test never asserts a speed and waits for events, not for times; but a wait for an event needs
an upper bound (a hung child must fail the test, not hang the suite), and so do the behavioural
bounds some tests keep ("killed, not finished"). Those bounds are written for a quiet 2-core
machine and multiplied by :func:`factor`: a yardstick MMG2D pass (an anisotropic metric on the
unit square, as /work/shared/tools/yardstick.py times) timed now, over its time on a quiet
machine. The factor is measured on first use, again at most once a minute, and never goes down
within a session, so a bound only grows when the machine gets busier.

``python -m tests.machine`` prints the pass's median seconds and the factor.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

#: The yardstick pass's median seconds on a quiet 2-core machine of the kind the bounds were
#: written on (``python -m tests.machine`` measures it).
REFERENCE_SECONDS = 0.06
#: Re-measure at most this often, seconds.
EVERY = 60.0

_state = {"factor": 1.0, "at": -1e9}


def square(n: int):
    """The unit square's (n², 2) grid nodes and its (2(n−1)², 3) int32 triangles."""
    x = np.linspace(0.0, 1.0, n)
    X, Y = np.meshgrid(x, x)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    i = np.arange(n - 1)
    ii, jj = np.meshgrid(i, i)
    a = (jj * n + ii).ravel()
    tri = np.vstack([np.column_stack([a, a + 1, a + n + 1]), np.column_stack([a, a + n + 1, a + n])])
    return pts, tri.astype(np.int32)


def metric(pts: np.ndarray, h0: float) -> np.ndarray:
    """The yardstick's (n, 3) anisotropic tensor at ``pts``: size ``h0``, h0/5 across a wavy band."""
    x, y = pts[:, 0], pts[:, 1]
    band = np.exp(-(((x - 0.5 - 0.1 * np.sin(6 * y)) / 0.05) ** 2))
    h_par, h_perp = h0 + 0 * x, h0 / (1 + 4 * band)
    th = np.arctan(0.6 * np.cos(6 * y))
    vx, vy = -np.sin(th), np.cos(th)
    l1, l2 = 1 / h_par**2, 1 / h_perp**2
    return np.column_stack([l1 * vx * vx + l2 * vy * vy, (l1 - l2) * vx * vy, l1 * vy * vy + l2 * vx * vx])


def yardstick(h0: float = 0.02, repeat: int = 3) -> float:
    """Median wall seconds of one MMG2D pass (mmgpy) on the fixed anisotropic problem."""
    import mmgpy

    times = []
    for _ in range(repeat):
        pts, tri = square(40)
        m = mmgpy.MmgMesh2D()
        m.set_mesh_size(vertices=len(pts), triangles=len(tri), edges=0)
        m.set_vertices(np.ascontiguousarray(pts, np.float64))
        m.set_triangles(np.ascontiguousarray(tri, np.int32))
        m["tensor"] = np.ascontiguousarray(metric(pts, h0), np.float64)
        t0 = time.perf_counter()
        m.remesh(verbose=-1, hgrad=-1.0)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def factor() -> float:
    """≥ 1: how many times slower than the quiet reference this machine runs now."""
    now = time.monotonic()
    if now - _state["at"] >= EVERY:
        _state["factor"] = max(_state["factor"], yardstick() / REFERENCE_SECONDS)
        _state["at"] = now
    return _state["factor"]


def scaled(seconds: float) -> float:
    """A bound of ``seconds`` on a quiet machine, for this machine now."""
    return seconds * factor()


if __name__ == "__main__":
    s = yardstick(repeat=7)
    print(f"yardstick pass {s:.4f} s; factor {max(1.0, s / REFERENCE_SECONDS):.2f} "
          f"(reference {REFERENCE_SECONDS} s)")
