"""Errors raised by meshviz.

Library code raises one of these with a message that names the problem and, where it helps,
the fix; only :mod:`meshviz.cli` prints them (one line) and chooses an exit code.
"""

from __future__ import annotations


class MeshvizError(Exception):
    """Base class of every error meshviz raises on purpose."""


class ReadError(MeshvizError):
    """A file could not be read: missing, not netCDF, no usable variable or coordinates."""


class WriteError(MeshvizError):
    """An output file could not be written (nothing half-written is left behind)."""


class BathymetryError(MeshvizError):
    """The bathymetry is unusable for the request: bbox outside the grid, all land, all NaN."""


class ParameterError(MeshvizError, ValueError):
    """A parameter is out of range or inconsistent with another (e.g. h_min > h_max)."""


class DomainError(MeshvizError):
    """No sea could be extracted from the bathymetry inside the bbox."""


class BudgetError(MeshvizError):
    """The request would exceed the element budget; raised before any meshing starts."""


class MeshingError(MeshvizError):
    """The mesher failed or produced an invalid mesh."""


class Cancelled(MeshvizError):
    """A long computation was cancelled between two of its steps."""


class MeshvizWarning(UserWarning):
    """Something the user should know that does not stop the run (e.g. a clipped bbox); the
    CLI prints it as one ``meshviz: warning: ...`` line."""


def one_line(text) -> str:
    """``text`` (an exception or any object) as one line: whitespace runs become one space."""
    return " ".join(str(text).split())
