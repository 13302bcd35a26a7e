"""The named lon/lat boxes whose realised anisotropy is reported (Fig. 4 and 5, other slopes).

Pure data (no numpy), so the command line can list the regions without loading the pipeline;
:mod:`meshviz.core.gauges.anisotropy` measures the meshes in them.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Region:
    """A named lon/lat box (degrees, W E S N) and the depth band (m) that counts in it."""

    name: str
    bbox: tuple[float, float, float, float]
    depth: tuple[float, float] = (200.0, 2500.0)  # the continental slope

    def __post_init__(self) -> None:
        from ..errors import ParameterError

        w, e, s, n = self.bbox
        if not (w < e and s < n and -90 <= s and n <= 90 and e - w <= 360):
            shown = " ".join(f"{k} {v:.6g}°" for k, v in zip("WESN", self.bbox))
            raise ParameterError(f"region {self.name}: its box must have W < E, S < N, "
                                 f"latitudes within ±90°, in degrees, got {shown}")
        lo, hi = self.depth
        if not (0 <= lo < hi):
            raise ParameterError(f"region {self.name}: its depth band must be 0 ≤ shallowest < "
                                 f"deepest, in m, got {lo:g} to {hi:g} m")


#: The regions of Fig. 4 and 5 and the other slopes of the domain (slope = depth 200–2500 m).
#: "anton-dohrn" is the fidelity issue's box, which also holds the Hebridean and Rockall slopes at
#: its edges; "anton-dohrn-seamount" is the seamount's flanks alone.
REGIONS = (
    Region("hebridean-slope", (-10.5, -8.0, 55.5, 58.5)),
    Region("anton-dohrn", (-12.5, -9.5, 56.7, 58.3)),
    Region("rockall", (-15.5, -12.5, 56.5, 58.5)),
    Region("porcupine-bank", (-15.0, -11.0, 50.5, 54.0)),
    Region("biscay-slope", (-8.0, -1.5, 43.3, 47.5)),
    Region("anton-dohrn-seamount", (-11.6, -10.2, 56.9, 57.6)),
)
