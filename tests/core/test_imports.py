"""The core must never load Qt, pyvista, vtk or dask (checked in a fresh interpreter)."""

import subprocess
import sys

BANNED = ("PySide6", "PyQt5", "PyQt6", "qtpy", "pyvista", "pyvistaqt", "vtk", "vtkmodules", "matplotlib", "dask",
          "distributed")


def test_core_imports_no_gui_modules():
    # every module of meshviz.core and meshviz.cli, walked, so a new one is checked too
    code = (
        "import importlib, pkgutil, sys, meshviz, meshviz.core, meshviz.cli\n"
        "names = [m.name for pkg in (meshviz.core, meshviz.cli)\n"
        "         for m in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + '.')]\n"
        "for n in names: importlib.import_module(n)\n"
        f"bad = [m for m in sys.modules if m.split('.')[0] in {BANNED!r}]\n"
        "print(len(names), ','.join(bad))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    count, bad = (out.stdout.strip().split(" ", 1) + [""])[:2]
    assert int(count) > 40 and bad == ""
