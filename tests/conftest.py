"""Fixtures shared by the test suite."""

from __future__ import annotations

from pathlib import Path

import pytest
from support import REPO, SCENARIOS, aec_start_state

from vbench._host.plugins import Registry, default_registry
from vbench.api import TextureSet

__all__ = ["REPO", "SCENARIOS"]

TESTS = Path(__file__).resolve().parent
#: Folders whose tests run real middleware, a browser or a cluster: each gets a marker,
#: so plain ``pytest`` leaves them out and ``pytest -m MARKER`` runs them (.ci/run does).
FOLDER_MARKERS = {"icub": "robot", "ros2": "robot", "site": "browser", "ray": "cluster"}


@pytest.hookimpl(tryfirst=True)  # before ``-m`` deselects
def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        try:
            folder = item.path.resolve().relative_to(TESTS).parts[0]
        except ValueError:  # a test outside tests/ (a plugin's own, run by path)
            continue
        if folder in FOLDER_MARKERS:
            item.add_marker(FOLDER_MARKERS[folder])


@pytest.fixture(scope="session")
def registry() -> Registry:
    return default_registry()


@pytest.fixture(scope="session")
def natural(registry: Registry) -> TextureSet:
    from vbench._host.textures import load_texture_set

    return load_texture_set(registry, "natural")


@pytest.fixture(scope="session")
def holdout(registry: Registry) -> TextureSet:
    from vbench._host.textures import load_texture_set

    return load_texture_set(registry, "natural-holdout")


@pytest.fixture(scope="session")
def aec_states(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The robot scenarios' AEC start state (trained once a session when there is no
    control state): a folder holding seed0/controller_state, and where it came from."""
    return aec_start_state(tmp_path_factory.mktemp("aec-start"))
