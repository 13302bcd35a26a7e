"""Hydrostatic consistency of a mesh: eq. (4) per element, and the σ-model users' rx0.

Eq. (4) at the seabed (σ = 0) asks ‖∇D / D‖ h⊥ < δσ, and eq. (5) sets h⊥ = s ‖∇D/D‖⁻¹ so that
the mesh meets it with s in place of δσ. On a mesh, per element e,

    HC_e = ‖∇D_h‖ / D̄ · ℓ_e,

with ∇D_h the gradient of the piecewise-linear depth on the element (node depths from the
bathymetry), D̄ its mean node depth and ℓ_e the element's extent along ∇D_h. For a linear
function the rise across the extent along its gradient is the range of its node values, so
HC_e = (D_max − D_min) / D̄ exactly, and it is independent of the projection (the true gradient
and the true extent scale by k and 1/k). Eq. (5) is met where HC_e ≤ s.

rx0 (Beckmann & Haidvogel 1993; ROMS asks rx0 < 0.2) is max over the element's edges of
|D_i − D_j| / (D_i + D_j).

Nodes at the depth floor: as in eq. (5), node depths are floored at ``depth_min`` before both
measures (``max(D, depth_min)``), so the coast, where D → 0, is measured as the metric was built;
the report also gives the share of elements with a floored node.
"""

from __future__ import annotations

import numpy as np

#: Depth bands (m) of the report: [lo, hi) of the element's mean true node depth.
DEPTH_BANDS = ((0.0, 25.0), (25.0, 50.0), (50.0, 100.0), (100.0, 200.0), (200.0, 1000.0),
               (1000.0, 2500.0), (2500.0, np.inf))


def element_hc(triangles: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """HC_e = ‖∇D_h‖ ℓ_e / D̄ = (D_max − D_min) / D̄ per element (eq. 4), dimensionless.

    Parameters
    ----------
    triangles : (m, 3) int
        Vertex indices.
    depth : (n,) float
        Node depth, metres, > 0 (floor it first; see :func:`floored`).
    """
    d = depth[triangles]
    return (d.max(axis=1) - d.min(axis=1)) / d.mean(axis=1)


def element_rx0(triangles: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """rx0 per element: max over its three edges of |D_i − D_j| / (D_i + D_j), dimensionless."""
    d = depth[triangles]
    out = np.zeros(len(d))
    for a, b in ((0, 1), (1, 2), (2, 0)):
        out = np.maximum(out, np.abs(d[:, a] - d[:, b]) / (d[:, a] + d[:, b]))
    return out


def floored(depth: np.ndarray, depth_min: float) -> np.ndarray:
    """max(D, depth_min): the node depths eq. (5) sees, metres."""
    return np.maximum(depth, depth_min)


def summary(triangles: np.ndarray, depth: np.ndarray, s: float, depth_min: float) -> dict:
    """The hydrostatic-consistency section of the report.

    Parameters
    ----------
    triangles : (m, 3) int
    depth : (n,) float
        True node depths, metres (≥ 0).
    s : float
        Eq. (5)'s factor (the target HC).
    depth_min : float
        The depth floor of eq. (5), metres.

    Returns
    -------
    dict
        ``share_le_s``, ``share_le_2s`` (fractions of elements), ``hc_max``, ``hc_p99``,
        ``rx0_max``, ``rx0_p99``, ``floored_share`` and ``bands``: per depth band of the
        element's mean true node depth, the same figures and the element count.
    """
    d = floored(depth, depth_min)
    hc = element_hc(triangles, d)
    rx0 = element_rx0(triangles, d)
    mean_d = depth[triangles].mean(axis=1)  # bands by the true depth, so the coast has its own
    touches_floor = (depth[triangles] < depth_min).any(axis=1)

    def figures(sel: np.ndarray) -> dict:
        if not sel.any():
            return {"elements": 0}
        h, r = hc[sel], rx0[sel]
        return {
            "elements": int(sel.sum()),
            "share_le_s": float((h <= s).mean()),
            "share_le_2s": float((h <= 2 * s).mean()),
            "hc_max": float(h.max()),
            "hc_p99": float(np.percentile(h, 99)),
            "rx0_max": float(r.max()),
            "rx0_p99": float(np.percentile(r, 99)),
        }

    out = figures(np.ones(len(hc), bool))
    out.update({
        "s": float(s),
        "depth_min": float(depth_min),
        "floored_share": float(touches_floor.mean()),
        "bands": [{"depth_m": [lo, None if not np.isfinite(hi) else hi],
                   **figures((mean_d >= lo) & (mean_d < hi))} for lo, hi in DEPTH_BANDS],
    })
    return out
