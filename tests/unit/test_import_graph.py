"""The core's import graph: no circle, and a contract that imports only low-level leaves.

Every import counts, at module level or inside a function (a lazy import is still a
dependency); a package's ``__init__`` run by importing one of its modules does not.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

from support import REPO

CORE = REPO / "benchmark"
#: The contract between the core and its plugins (vbench.api.* and the scene feature).
CONTRACT_PACKAGE, CONTRACT_MODULES = "vbench.api", {"vbench.scene"}
#: What the contract may import of the rest of the core: leaves that import no core module.
LEAVES = {"vbench.errors", "vbench.geometry", "vbench.numerics", "vbench.imaging"}


def core_modules(root: Path = CORE) -> dict[str, Path]:
    """Every module of the core by dotted name (a package by its own name)."""
    modules = {}
    for path in (root / "vbench").rglob("*.py"):
        parts = path.relative_to(root).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return modules


def _imported(node: ast.Import | ast.ImportFrom, module: str, is_package: bool
              ) -> Iterator[str]:
    """The dotted names one import statement of ``module`` may load."""
    if isinstance(node, ast.Import):
        yield from (alias.name for alias in node.names)
        return
    base = node.module or ""
    if node.level:
        package = module.split(".") if is_package else module.split(".")[:-1]
        package = package[:len(package) - (node.level - 1)]
        base = ".".join([*package, *([node.module] if node.module else [])])
    yield base
    yield from (f"{base}.{alias.name}" for alias in node.names)


def import_graph(root: Path = CORE) -> dict[str, set[str]]:
    """Which core modules each core module imports (``from pkg import mod`` imports the
    module ``pkg.mod``; ``from pkg import name`` the package)."""
    modules = core_modules(root)
    graph: dict[str, set[str]] = {}
    for module, path in modules.items():
        is_package = path.name == "__init__.py"
        targets: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.Import | ast.ImportFrom):
                continue
            names = list(_imported(node, module, is_package))
            if isinstance(node, ast.ImportFrom):
                submodules = [name for name in names[1:] if name in modules]
                names = submodules if len(submodules) == len(names) - 1 else [names[0],
                                                                              *submodules]
            targets.update(name for name in names if name in modules and name != module)
        graph[module] = targets
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(found)


def is_contract(module: str) -> bool:
    return module == CONTRACT_PACKAGE or module.startswith(f"{CONTRACT_PACKAGE}.") or \
        module in CONTRACT_MODULES


def contract_violations(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    """What each contract module imports of the core beyond the contract and the leaves."""
    violations = {}
    for module, targets in graph.items():
        beyond = {t for t in targets if not is_contract(t) and t not in LEAVES}
        if is_contract(module) and beyond:
            violations[module] = beyond
    return violations


def test_the_core_has_no_import_circle() -> None:
    graph = import_graph()
    assert len(graph) > 50 and "vbench.api" in graph
    assert cycles(graph) == [], "modules that import each other, directly or around a circle"


def test_the_contract_imports_only_itself_and_low_level_leaves() -> None:
    graph = import_graph()
    contract = sorted(m for m in graph if is_contract(m))
    assert {"vbench.api", "vbench.api.components", "vbench.scene"} <= set(contract)
    assert contract_violations(graph) == {}
    for module in ("vbench.api", "vbench.scene"):
        assert not {"vbench._host.plugins", "vbench._host.textures"} & graph[module]


def test_the_leaves_import_no_core_module() -> None:
    graph = import_graph()
    assert {leaf: graph[leaf] for leaf in LEAVES if graph[leaf]} == {}


def test_function_level_and_relative_imports_count(tmp_path: Path) -> None:
    package = tmp_path / "vbench"
    (package / "api").mkdir(parents=True)
    (package / "_host").mkdir()
    (package / "__init__.py").write_text("")
    (package / "_host" / "__init__.py").write_text("")
    (package / "_host" / "plugins.py").write_text("from vbench.api import Params\n")
    (package / "api" / "__init__.py").write_text("from .frames import Texture\n")
    (package / "api" / "frames.py").write_text(
        "def load():\n    from vbench._host.plugins import default_registry\n")
    graph = import_graph(tmp_path)
    assert graph["vbench.api"] == {"vbench.api.frames"}
    assert graph["vbench.api.frames"] == {"vbench._host.plugins"}
    assert cycles(graph) == [["vbench._host.plugins", "vbench.api", "vbench.api.frames"]]
    assert contract_violations(graph) == {"vbench.api.frames": {"vbench._host.plugins"}}
