"""Chart arithmetic for the map's decorations (pure numpy + the core's Projector, no Qt).

- :func:`x_scale`: the point scale factor along the screen's x axis (the scale bar's length);
- :func:`north_angle`: where true north points on the screen (the north arrow).

Both go through the projection's Jacobian J (true east / north metres → projected metres), so
they hold for any CRS, conformal or not.
"""

from __future__ import annotations

import math

import numpy as np


def x_scale(projector, x: float, y: float) -> float:
    """Projected metres per true metre along the screen's x axis at (x, y) projected metres:
    a projected step (dx, 0) is the true step J⁻¹ (dx, 0). 1 where it cannot be evaluated."""
    try:
        lon, lat = projector.inverse(np.array([x]), np.array([y]))
        inv = np.linalg.inv(projector.jacobian(lon, lat)[0])
        k = 1.0 / float(np.hypot(inv[0, 0], inv[1, 0]))
    except (ValueError, np.linalg.LinAlgError):
        return 1.0
    return k if np.isfinite(k) and k > 0 else 1.0


def north_angle(projector, x: float, y: float) -> float | None:
    """True north at (x, y) projected metres as an angle on the screen, radians clockwise from
    the screen's up (the projected +y axis): the direction of J (0, 1). Positive where the
    meridian leans right of the grid's north (east of a transverse Mercator's central
    meridian, in the northern hemisphere). None where it cannot be evaluated."""
    try:
        lon, lat = projector.inverse(np.array([x]), np.array([y]))
        jn = projector.jacobian(lon, lat)[0][:, 1]
    except ValueError:
        return None
    a = math.atan2(float(jn[0]), float(jn[1]))
    return a if math.isfinite(a) else None
