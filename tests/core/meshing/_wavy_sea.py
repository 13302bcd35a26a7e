"""A hand-made sea for the moving coast's tests (isobath, coastfit, coastpins): a 100 km box
in UTM 30N, its south side open sea, its north coast a sine of 8 km amplitude drawn with 400
vertices; meshed by a constrained triangulation of its boundary discretised to a uniform
metric of 10 km (so coast chords cut the waves)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from meshviz.core.geo.projection import Projector, utm_crs
from meshviz.core.geo.sea import Domain, Ring
from meshviz.core.mesh import COAST, OPEN

X0, Y0, SIDE = 500_000.0, 6_000_000.0, 100_000.0


class Uniform:
    """An isotropic metric of size h (m) everywhere."""

    def __init__(self, h):
        self.h = h
        self.grid = SimpleNamespace(dx=1e9, dy=1e9)

    def tensor_at(self, xy):
        t = np.zeros((len(xy), 3))
        t[:, 0] = t[:, 2] = 1.0 / self.h**2
        return t


def domain() -> Domain:
    x = np.linspace(X0 + SIDE, X0, 401)[1:-1]  # the north coast, east to west
    north = np.column_stack([x, Y0 + SIDE + 8_000.0 * np.sin(2 * np.pi * (x - X0) / 25_000.0)])
    xy = np.vstack([[X0, Y0], [X0 + SIDE, Y0], [X0 + SIDE, Y0 + SIDE], north, [X0, Y0 + SIDE]])
    proj = Projector(utm_crs(-3.0, 54.5))
    lon, lat = proj.inverse(xy[:, 0], xy[:, 1])
    tags = np.full(len(xy), COAST, np.int8)
    tags[0] = OPEN  # the south side
    return Domain(Ring(np.column_stack([lon, lat]), xy, tags, 1.0), (), proj)


def mesh(h: float = 10_000.0):
    """(domain, points, triangles, edges, tags) of the first discretisation's triangulation."""
    from meshviz.core.meshing.boundary import discretise
    from meshviz.core.meshing.mmg import initial_triangulation

    dom = domain()
    bnd = discretise(dom, Uniform(h), 0.25)
    pts, tri = initial_triangulation(bnd)
    return dom, pts, np.asarray(tri, np.int64), bnd.edges, bnd.tags
