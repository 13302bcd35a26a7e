"""The File menu's open dialogs (ui/controllers/files.py): the chosen file goes to its own
action, with the dialog's title and filter for it; a cancelled dialog calls nothing."""

import pytest
from qtpy import QtWidgets

from meshviz.ui.controllers.files import NETCDF_FILTER, FileActions

ACTIONS = ("open_bathymetry", "add_bathymetry", "open_coastline", "load_params_file")


class Window(FileActions):
    """The mixin with its actions recorded instead of run."""

    def __init__(self):
        self.calls = []
        for name in ACTIONS:
            setattr(self, name, lambda path, name=name: self.calls.append((name, path)))


@pytest.fixture
def dialog(monkeypatch):
    """The open dialog replaced by one that answers ``answer[0]`` and records what it was asked."""
    asked, answer = [], ["/data/chosen"]

    def get_open_file_name(parent, title, directory, file_filter):
        asked.append((parent, title, file_filter))
        return answer[0], ""

    monkeypatch.setattr(QtWidgets.QFileDialog, "getOpenFileName", staticmethod(get_open_file_name))
    return asked, answer


@pytest.mark.parametrize("ask, action, title, file_filter", [
    ("_ask_open_bathymetry", "open_bathymetry", "Open bathymetry", NETCDF_FILTER),
    ("_ask_add_bathymetry", "add_bathymetry", "Add bathymetry", NETCDF_FILTER),
    ("_ask_open_coastline", "open_coastline", "Open coastline", "*.shp *.gpkg *.geojson"),
    ("_ask_load_params", "load_params_file", "Load parameters", "TOML (*.toml)"),
])
def test_chosen_file_goes_to_its_action(dialog, ask, action, title, file_filter):
    asked, _ = dialog
    w = Window()
    getattr(w, ask)()
    assert w.calls == [(action, "/data/chosen")]
    assert len(asked) == 1 and asked[0][0] is w
    assert asked[0][1].startswith(title) and file_filter in asked[0][2]


@pytest.mark.parametrize("ask", ["_ask_open_bathymetry", "_ask_add_bathymetry", "_ask_open_coastline",
                                 "_ask_load_params"])
def test_cancelled_dialog_calls_nothing(dialog, ask):
    asked, answer = dialog
    answer[0] = ""  # what Qt returns for Cancel
    w = Window()
    getattr(w, ask)()
    assert len(asked) == 1 and w.calls == []
