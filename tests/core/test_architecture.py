"""The house's import graph, drawn from the sources: no circles, the core below the cli and the ui,
and no GUI or Dask loaded by the core at import time.

The graph is built with :mod:`ast` from every file of ``meshviz/``, not by importing it, so an
import that runs only inside a function is an arrow too. Arrows are the ``import`` and
``from … import`` statements anywhere in a module (module level or in a function), relative or
absolute, and what a package resolves lazily: a PEP 562 table of name → submodule (``_EXPORTS``
in ``meshviz.core`` and ``meshviz.core.meshing.tiling``), ``import_module`` with a literal, and module
names written as strings (the io registry's ``"meshviz.core.io.ugrid"``). Imports under
``if TYPE_CHECKING:`` never run and are left out; so are the implicit loads of a module's own
parent packages.

The cycle check covers the whole package: meshviz.core, meshviz.cli, meshviz.ui and the top
package (the ui's two former circles, ui.app → ui.files → ui.prisms → ui.app and ui.geometry ↔
ui.picking, were removed when MainWindow was split into controllers).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: Packages whose modules must form no circle (see the module docstring).
CYCLE_FREE = ("meshviz.core", "meshviz.cli", "meshviz.ui")
#: What the core may not import at module level: the GUI (Qt bindings, VTK, PyVista, and the
#: gui extra's colour maps) and Dask (the parallel extra).
GUI_AND_DASK = ("PySide6", "PyQt5", "PyQt6", "qtpy", "shiboken6", "pyvista", "pyvistaqt", "vtk",
                "vtkmodules", "matplotlib", "cmocean", "dask", "distributed")


def _modules(root: Path, package: str) -> dict[str, tuple[Path, bool]]:
    """{dotted module name: (file, is a package's __init__)} for every .py under root/package."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


def _is_type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def _walk(tree: ast.AST):
    """(node, at module level) for every node, skipping ``if TYPE_CHECKING:`` bodies."""
    stack = [(tree, True)]
    while stack:
        node, top = stack.pop()
        yield node, top
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child):
                stack.extend((c, top) for c in child.orelse)
                continue
            inner = top and not isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            stack.append((child, inner))


def _lazy_table(tree: ast.Module, package: str, modules: dict) -> dict[str, str]:
    """A package's PEP 562 tables: {exported name: module} from module-level dict literals
    whose values name a submodule (``"params"``) or a module (``"meshviz.core.meshing.partition"``)."""
    table = {}
    for node in tree.body:
        value = node.value if isinstance(node, (ast.Assign, ast.AnnAssign)) else None
        if not isinstance(value, ast.Dict):
            continue
        for k, v in zip(value.keys, value.values):
            if isinstance(k, ast.Constant) and isinstance(v, ast.Constant) and isinstance(v.value, str):
                for target in (f"{package}.{v.value}", v.value):
                    if target in modules:
                        table[k.value] = target
    return table


def import_graph(root: Path = ROOT, package: str = "meshviz") -> dict[str, dict[str, bool]]:
    """{module: {meshviz module it imports: whether at module level}} for every module of
    ``root/package`` (see the module docstring)."""
    modules = _modules(root, package)
    trees = {m: ast.parse(p.read_text(encoding="utf-8"), str(p)) for m, (p, _) in modules.items()}
    lazy = {m: _lazy_table(trees[m], m, modules) for m, (_, is_pkg) in modules.items() if is_pkg}

    def nearest(name: str) -> str | None:
        while name and name not in modules:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, dict[str, bool]] = {}
    for m, (_path, is_pkg) in modules.items():
        here = m if is_pkg else m.rpartition(".")[0]
        arrows: dict[str, bool] = {}

        def add(target, top):
            if target and target != m:
                arrows[target] = arrows.get(target, False) or top

        for node, top in _walk(trees[m]):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == package:
                        add(nearest(alias.name), top)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = here.split(".")[: len(here.split(".")) - (node.level - 1)]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                if source.split(".")[0] != package:
                    continue
                for alias in node.names:
                    full = f"{source}.{alias.name}"
                    if full in modules:
                        add(full, top)
                    elif alias.name in lazy.get(source, {}):
                        add(lazy[source][alias.name], top)
                    else:
                        add(nearest(source), top)
            elif isinstance(node, ast.Constant) and isinstance(node.value, str):
                # a module named in a string: loaded by import_module when the code runs
                name = node.value
                if name.startswith(".") and is_pkg:
                    name = m + name
                if name in modules and name.split(".")[0] == package and "." in name:
                    add(name, False)
        if is_pkg:
            for target in lazy[m].values():
                add(target, False)
        graph[m] = arrows
    return graph


def external_imports(root: Path = ROOT, package: str = "meshviz") -> dict[str, set[str]]:
    """{module: top-level names of the non-meshviz packages it imports at module level}."""
    out = {}
    for m, (path, _) in _modules(root, package).items():
        names = set()
        for node, top in _walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not top:
                continue
            if isinstance(node, ast.Import):
                names.update(a.name.split(".")[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                names.add(node.module.split(".")[0])
        out[m] = names - {package}
    return out


def cycles(graph: dict[str, set[str] | dict[str, bool]]) -> list[list[str]]:
    """One circle (a list of modules, the first repeated at the end) per strongly connected
    component of more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components = []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                components.append(set(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(_circle(graph, comp, min(comp)) for comp in components)


def _circle(graph, comp: set[str], start: str) -> list[str]:
    """The shortest circle from ``start`` back to it inside ``comp`` (breadth first)."""
    prev, frontier = {start: None}, [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph.get(v, ())):
                if w == start:
                    path = [v]
                    while prev[path[-1]] is not None:
                        path.append(prev[path[-1]])
                    return [*reversed(path), start]
                if w in comp and w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"{start} is in no circle of {sorted(comp)}")


def _in(module: str, packages) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


@pytest.fixture(scope="module")
def graph():
    return import_graph()


def test_the_graph_sees_the_house(graph):
    # the builder finds what is there: a plain, a relative, a deferred and a lazy arrow
    assert len(graph) > 100
    assert graph["meshviz.core.meshing.passes"]["meshviz.core.meshing.coastfit"] is True
    assert graph["meshviz.core.meshing.tiling.run"]["meshviz.core.meshing.isobath"] is False  # inside a function
    assert graph["meshviz.cli.cmd_gui"]["meshviz.ui.launch"] is False
    assert "meshviz.core.pipeline" in graph["meshviz.core"]  # `run` through _EXPORTS
    assert "meshviz.core.io.ugrid" in graph["meshviz.core.io"]  # the registry's module string


def test_no_circles(graph):
    scope = {m: {w for w in ws if _in(w, CYCLE_FREE)} for m, ws in graph.items() if _in(m, CYCLE_FREE)}
    found = cycles(scope)
    assert not found, "import circles: " + "; ".join(" → ".join(c) for c in found)


def test_the_core_imports_neither_cli_nor_ui(graph):
    bad = sorted(f"{m} → {w}" for m, ws in graph.items() if _in(m, ("meshviz.core",))
                 for w in ws if _in(w, ("meshviz.ui", "meshviz.cli")))
    assert not bad, "the core reaches up: " + ", ".join(bad)


def test_the_cli_loads_the_ui_only_inside_a_function(graph):
    bad = sorted(f"{m} → {w}" for m, ws in graph.items() if _in(m, ("meshviz.cli",))
                 for w, top in ws.items() if top and _in(w, ("meshviz.ui",)))
    assert not bad, "meshviz.cli imports the GUI at import time: " + ", ".join(bad)


def test_the_core_loads_no_gui_or_dask_at_import_time():
    bad = sorted(f"{m}: {', '.join(sorted(names & set(GUI_AND_DASK)))}"
                 for m, names in external_imports().items()
                 if _in(m, ("meshviz.core",)) and names & set(GUI_AND_DASK))
    assert not bad, "imported at module level by the core: " + "; ".join(bad)


# -- the checker itself, on hand-made cases -------------------------------------------------------

def test_cycles_on_hand_made_graphs():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": set(), "d": {"a", "c"}}) == []
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c", "a"]]
    two = cycles({"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c", "a"}})
    assert two == [["a", "b", "a"], ["c", "d", "e", "c"]]
    # a component with a chord: the shortest circle through its smallest module
    assert cycles({"a": {"b", "c"}, "b": {"c"}, "c": {"a"}}) == [["a", "c", "a"]]


def test_import_graph_on_a_hand_made_package(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text(
        "from importlib import import_module\n"
        "_EXPORTS = {'run': 'sub.b'}\n"
        "def __getattr__(name):\n    return import_module('.' + _EXPORTS[name], __name__)\n")
    (pkg / "a.py").write_text(
        "from typing import TYPE_CHECKING\nimport dask\nfrom .sub import b\n"
        "if TYPE_CHECKING:\n    from . import c\n"
        "def f():\n    import pkg.c\n    import vtk\n    return pkg.c\n")
    (pkg / "c.py").write_text("from pkg import run\nREG = 'pkg.a'\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("from ..a import f\nfrom . import d\n")
    (pkg / "sub" / "d.py").write_text("")
    g = import_graph(tmp_path, "pkg")
    assert g["pkg"] == {"pkg.sub.b": False}
    assert g["pkg.a"] == {"pkg.sub.b": True, "pkg.c": False}  # not c under TYPE_CHECKING
    assert g["pkg.c"] == {"pkg.sub.b": True, "pkg.a": False}
    assert g["pkg.sub.b"] == {"pkg.a": True, "pkg.sub.d": True}
    # a, c and sub.b are one component (a → c → a, a → sub.b → a): one circle, the shortest
    assert cycles(g) == [["pkg.a", "pkg.c", "pkg.a"]]
    assert external_imports(tmp_path, "pkg")["pkg.a"] == {"typing", "dask"}  # not vtk


# -- the core's street plan -------------------------------------------------------------------------

#: Who may import whom inside meshviz.core: a module imports only modules of its own stage or of
#: a stage listed before it (the order of arrows, which is not the pipeline's order: the
#: optimiser uses the gauges, the readers project with geo, the writers know only a Mesh).
STAGES = (
    ("base", ("errors", "params", "progress", "mesh", "executor")),
    ("geo", ("geo",)),
    ("io", ("io",)),
    ("inputs", ("inputs",)),
    ("metric", ("metric",)),
    ("gauges", ("gauges",)),
    ("meshing", ("meshing",)),
    ("runs", ("pipeline", "remesh", "region", "extrude", "outputs")),
    ("package", ("",)),
)
#: The core's top level holds at most this many modules (``__init__`` not counted).
TOP_LEVEL_LIMIT = 10


def stage_of(module: str) -> int | None:
    """Index in :data:`STAGES` of a meshviz.core module, None outside the core."""
    if not _in(module, ("meshviz.core",)):
        return None
    head = module.split(".")[2] if module.count(".") >= 2 else ""
    for k, (_, names) in enumerate(STAGES):
        if head in names:
            return k
    raise AssertionError(f"{module} belongs to no stage of the core (add it to STAGES)")


def test_every_core_module_has_a_stage(graph):
    for m in graph:
        stage_of(m)


def test_the_core_imports_only_downwards(graph):
    bad = sorted(f"{m} ({STAGES[stage_of(m)][0]}) → {w} ({STAGES[stage_of(w)][0]})"
                 for m, ws in graph.items() if stage_of(m) is not None
                 for w in ws if stage_of(w) is not None and stage_of(w) > stage_of(m))
    assert not bad, "arrows back up the core's stages: " + "; ".join(bad)


def test_the_core_top_level_is_small():
    top = sorted(p.stem for p in (ROOT / "meshviz" / "core").glob("*.py") if p.stem != "__init__")
    assert len(top) <= TOP_LEVEL_LIMIT, f"{len(top)} modules at meshviz/core/: {', '.join(top)}"
    subpackages = {p.parent.name for p in (ROOT / "meshviz" / "core").glob("*/__init__.py")}
    assert subpackages == {"inputs", "geo", "metric", "meshing", "gauges", "io"}


def test_stage_check_on_a_hand_made_arrow():
    # the check itself: an arrow from geo up to meshing is found, one down to base is not
    assert stage_of("meshviz.core.geo.sea") < stage_of("meshviz.core.meshing.passes")
    assert stage_of("meshviz.core.errors") < stage_of("meshviz.core.geo.sea")
    assert stage_of("meshviz.core") == len(STAGES) - 1
    assert stage_of("meshviz.ui.app") is None
    with pytest.raises(AssertionError):
        stage_of("meshviz.core.somewhere_new")
