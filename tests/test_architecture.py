"""The house rules of docs/architecture.md: each module on one floor of its table, no import up a floor,
no circle of imports, no module over 450 lines."""

from __future__ import annotations

import ast
import graphlib
import re
from pathlib import Path

import gaitlab

PACKAGE = Path(gaitlab.__file__).parent
ARCHITECTURE = Path(__file__).parents[1] / "docs" / "architecture.md"
MAX_LINES = 450


def floors() -> dict[str, int]:
    """Module -> its floor, from the table of docs/architecture.md (`| 0 | ... | `schema`, ... |`)."""
    floor_of = {}
    for floor, modules in re.findall(r"^\| (\d) \|[^|]*\|([^|]*)\|$", ARCHITECTURE.read_text(), re.M):
        for module in re.findall(r"`([\w.]+)`", modules):
            floor_of["gaitlab" if module == "gaitlab" else f"gaitlab.{module}"] = int(floor)
    return floor_of


def _modules() -> dict[str, Path]:
    modules = {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def import_graph() -> dict[str, set[str]]:
    """Module -> the gaitlab modules it imports, at the top or inside a function (a deferred import
    hides a cycle from Python, not from the reader)."""
    modules = _modules()

    def owner(name: str) -> str:  # `gaitlab.config.compose` -> `gaitlab.config`
        while name not in modules:
            name = name.rpartition(".")[0]
        return name

    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("gaitlab"):
                imported = [owner(f"{node.module}.{alias.name}") for alias in node.names]
            elif isinstance(node, ast.Import):
                imported = [owner(alias.name) for alias in node.names if alias.name.startswith("gaitlab")]
            else:
                continue
            # a subpackage's module naming its own package (gaitlab.plots.curves -> gaitlab.plots) is
            # not counted: Python imports the package first anyway
            graph[name] |= {module for module in imported if module != name and not name.startswith(module + ".")}
    return graph


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert {"gaitlab.config", "gaitlab.schema", "gaitlab.cli"} <= graph.keys()
    assert "gaitlab.schema" in graph["gaitlab.config"]  # a top-level import
    assert "gaitlab.sweep" in graph["gaitlab.cli"]  # a deferred one, inside the sweep command
    graphlib.TopologicalSorter(graph).prepare()  # raises CycleError naming the circle


def test_every_module_is_on_one_floor_and_imports_none_above_it():
    graph, floor = import_graph(), floors()
    assert floor.keys() == graph.keys(), "docs/architecture.md's table must list every module once"
    assert floor["gaitlab.schema"] == 0 and floor["gaitlab.cli"] == 3
    upward = [f"{module} -> {imported}" for module, imports in graph.items() for imported in imports
              if floor[imported] > floor[module]]
    assert not upward


def test_no_module_is_over_450_lines():
    lengths = {name: len(path.read_text().splitlines()) for name, path in _modules().items()}
    assert not {name: n for name, n in lengths.items() if n > MAX_LINES}
