"""Tidal current ellipses (section 5, Fig. 6): readers, ellipses, and the tidal metric.

Nothing here imports netCDF4 until a file is read.
"""

from .currents import TidalCurrents
from .ellipse import Ellipses, ellipse, from_ellipse
from .formats import FAMILIES, FORMATS, TideFormat, detect_format, read_currents

__all__ = ["Ellipses", "FAMILIES", "FORMATS", "TidalCurrents", "TideFormat", "detect_format",
           "ellipse", "from_ellipse", "read_currents"]
