"""Gauges near the round-1 cuts against the rest: a tiled mesh should show no seams."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from ...metric.paper import Metric


def seam_gauges(mesh, metric: Metric, beta: np.ndarray, gamma: np.ndarray, edges: np.ndarray,
                cuts: np.ndarray, reach: float = 2.0) -> dict:
    """β and γ near the round-1 cuts against the rest ("no visible seams").

    An element (edge) is near when its centroid (midpoint) lies within ``reach`` local sizes h
    of a round-1 cut, h = (det M)^(-1/4) of the metric there (projected metres). ``cuts`` is
    (c, 2, 2); ``beta`` (m,) per element and ``gamma`` (e,) per edge of ``edges`` (e, 2).
    """
    if not len(cuts):
        return {}
    sub = 8  # cut edges have unit metric length: points every h/8 bound the distance error by h/16
    t = (np.arange(sub + 1) / sub)[None, :, None]
    dense = (cuts[:, :1] + t * (cuts[:, 1:] - cuts[:, :1])).reshape(-1, 2)
    tree = cKDTree(dense)

    def near(centre, n, chunk=65_536):  # chunked: bounded memory and cache-sized temporaries
        out = np.empty(n, bool)
        for s in range(0, n, chunk):
            xy = centre(slice(s, min(s + chunk, n)))
            m = metric.tensor_at(xy)
            h = (m[:, 0] * m[:, 2] - m[:, 1] ** 2) ** -0.25
            d, _ = tree.query(xy, distance_upper_bound=float(reach * h.max()))
            out[s:s + len(xy)] = d < reach * h
        return out

    p, t = mesh.points, mesh.triangles
    ne = near(lambda s: (p[t[s, 0]] + p[t[s, 1]] + p[t[s, 2]]) / 3.0, len(t))
    nf = near(lambda s: 0.5 * (p[edges[s, 0]] + p[edges[s, 1]]), len(edges))
    out = {"reach_h": reach, "elements_near": int(ne.sum()), "edges_near": int(nf.sum()),
           "beta_near": float(beta[ne].mean()), "beta_far": float(beta[~ne].mean()),
           "gamma_near": float(gamma[nf].mean()), "gamma_far": float(gamma[~nf].mean())}
    out["beta_difference"] = out["beta_near"] - out["beta_far"]
    out["gamma_difference"] = out["gamma_near"] - out["gamma_far"]
    # The cuts avoid the coast, where β is lowest (the 5′ isobath's cusps): also compare with
    # the elements that touch no boundary vertex, a fairer "rest".
    on_b = np.zeros(mesh.n_vertices, bool)
    on_b[mesh.boundary_edges.ravel()] = True
    inner = ~on_b[mesh.triangles].any(axis=1)
    out["beta_far_interior"] = float(beta[~ne & inner].mean())
    out["beta_difference_interior"] = out["beta_near"] - out["beta_far_interior"]
    return out
