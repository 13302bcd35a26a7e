"""Colormap names offered in the layer panel and how to resolve them."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

CHOICES = ["deep", "haline", "thermal", "dense", "matter", "balance", "viridis", "plasma",
           "magma", "cividis", "turbo", "coolwarm", "RdYlGn"]

_CMOCEAN = {"deep", "haline", "thermal", "dense", "matter", "balance", "speed", "amp", "tempo"}


def resolve(name: str):
    """A matplotlib colormap (callable on [0, 1] → RGBA) for ``name`` (cmocean or matplotlib)."""
    if name in _CMOCEAN:
        import cmocean

        return getattr(cmocean.cm, name)
    import matplotlib

    return matplotlib.colormaps[name]


@lru_cache(maxsize=64)
def table(name: str, n: int = 256) -> np.ndarray:
    """(n, 4) uint8 RGBA samples of colormap ``name`` (read-only, shared)."""
    t = (np.asarray(resolve(name)(np.linspace(0.0, 1.0, n)))[:, :4] * 255 + 0.5).astype(np.uint8)
    t.setflags(write=False)
    return t
