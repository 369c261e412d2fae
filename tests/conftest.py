"""Fixtures shared by the test suite."""

from __future__ import annotations

import pytest
from support import REPO, SCENARIOS

from vbench.api import TextureSet
from vbench.plugins import Registry, default_registry

__all__ = ["REPO", "SCENARIOS"]


@pytest.fixture(scope="session")
def registry() -> Registry:
    return default_registry()


@pytest.fixture(scope="session")
def natural(registry: Registry) -> TextureSet:
    from vbench.textures import load_texture_set

    return load_texture_set(registry, "natural")


@pytest.fixture(scope="session")
def holdout(registry: Registry) -> TextureSet:
    from vbench.textures import load_texture_set

    return load_texture_set(registry, "natural-holdout")
