"""Colormap names offered in the layer panel and how to resolve them for pyvista."""

from __future__ import annotations

CHOICES = ["deep", "haline", "thermal", "dense", "matter", "balance", "viridis", "plasma",
           "magma", "cividis", "turbo", "coolwarm", "RdYlGn"]

_CMOCEAN = {"deep", "haline", "thermal", "dense", "matter", "balance", "speed", "amp", "tempo"}


def resolve(name: str):
    """A colormap object / name pyvista accepts (cmocean names map to cmocean.cm objects)."""
    if name in _CMOCEAN:
        import cmocean

        return getattr(cmocean.cm, name)
    return name
