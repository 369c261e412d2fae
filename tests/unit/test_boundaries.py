"""The architecture's boundary: the core imports no plugin; plugins use only the public API."""

from __future__ import annotations

import ast
from pathlib import Path

from support import REPO

CORE = REPO / "benchmark" / "vbench"
PLUGINS = sorted((REPO / "plugins").glob("vbench_*"))
#: What a plugin may import of the core: the contracts, their helpers and the test kit.
PUBLIC = {"vbench", "vbench.api", "vbench.scene", "vbench.imaging", "vbench.geometry",
          "vbench.testing", "vbench.components", "vbench.deferred", "vbench.eye_safety",
          "vbench.robot_backend", "vbench.observation_layout"}
#: Packages of plugins/ that register nothing: libraries several plugins share (the iCub
#: head's eye chain and the simulated-head backend base, which planar, mujoco and pybullet
#: build on; the robots' stimuli, sim processes and command-line parsing, icub's and ros2's).
SHARED = {"vbench_headmodel", "vbench_robotkit"}
#: A plugin that builds on another's modules, by name (none: what two share is in SHARED).
BUILDS_ON: dict[str, set[str]] = {}


def imported_modules(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_the_core_imports_no_plugin() -> None:
    for path in CORE.rglob("*.py"):
        offenders = {m for m in imported_modules(path) if m.split(".")[0].startswith("vbench_")}
        assert not offenders, f"{path.relative_to(REPO)} imports {offenders}"


def test_plugins_import_only_the_public_api_of_the_core() -> None:
    assert PLUGINS
    for plugin in PLUGINS:
        for path in plugin.rglob("*.py"):
            for module in imported_modules(path):
                root = module.split(".")[0]
                if root == "vbench":
                    assert module in PUBLIC, f"{path.relative_to(REPO)} imports {module}"
                elif root.startswith("vbench_"):
                    assert root in (plugin.name, *SHARED) or module in BUILDS_ON.get(
                        plugin.name, ()), f"{path.relative_to(REPO)} imports {module}"


#: Public modules a plugin has no need of, beside PUBLIC: the error types (which vbench.api
#: re-exports), the pinned numerics, the hook specifications, the Gymnasium environment.
PUBLIC_FOR_USERS = {"vbench.errors", "vbench.numerics", "vbench.hookspecs", "vbench.gym"}


def test_what_is_not_public_is_marked_internal() -> None:
    """Every top-level module or package of the core is public or starts with ``_``."""
    top = {f"vbench.{path.stem if path.suffix else path.name}" for path in CORE.iterdir()
           if (path.suffix == ".py" or (path / "__init__.py").exists())
           and path.name not in {"__init__.py", "__main__.py"}}
    unmarked = {name for name in top if not name.split(".")[1].startswith("_")}
    assert unmarked == (PUBLIC | PUBLIC_FOR_USERS) - {"vbench"}
    assert {name for name in top if name.split(".")[1].startswith("_")} == {
        "vbench._host", "vbench._engine", "vbench._reporting", "vbench._shipping", "vbench._cli"}
