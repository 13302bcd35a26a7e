"""The core must never load Qt, pyvista, vtk or dask (checked in a fresh interpreter)."""

import subprocess
import sys

BANNED = ("PySide6", "PyQt5", "PyQt6", "qtpy", "pyvista", "pyvistaqt", "vtk", "vtkmodules", "matplotlib", "dask", "distributed")


def test_core_imports_no_gui_modules():
    code = (
        "import sys, meshviz, meshviz.core, meshviz.core.pipeline, meshviz.core.io, meshviz.core.tiling, meshviz.core.executor, meshviz.cli\n"
        f"bad = [m for m in sys.modules if m.split('.')[0] in {BANNED!r}]\n"
        "print(','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
