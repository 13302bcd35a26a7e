"""The errors (meshviz.core.errors): every anticipated error is a MeshvizError a caller can catch
as one type; messages are made one line whatever the text they wrap."""

from __future__ import annotations

import pytest

from meshviz.core import errors


def test_every_error_is_a_meshviz_error_and_parameters_are_value_errors():
    for name in ("ReadError", "WriteError", "BathymetryError", "ParameterError", "DomainError",
                 "BudgetError", "MeshingError", "Cancelled"):
        assert issubclass(getattr(errors, name), errors.MeshvizError)
    assert issubclass(errors.ParameterError, ValueError)
    assert issubclass(errors.MeshvizWarning, UserWarning)
    assert not issubclass(errors.MeshvizWarning, errors.MeshvizError)


@pytest.mark.parametrize("text, line", [("a\nb", "a b"), ("  tabs\t\tand  spaces ", "tabs and spaces"),
                                        (OSError(2, "No such file"), "[Errno 2] No such file"), ("", "")])
def test_one_line(text, line):
    assert errors.one_line(text) == line
