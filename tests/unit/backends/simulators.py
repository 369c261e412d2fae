"""The simulator backends, built through the registry as a scenario builds them.

(Not a conftest.py: a second ``conftest`` module would shadow tests/conftest.py.)
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from vbench._host.plugins import Registry
from vbench._host.textures import texture_resolver
from vbench.api import Backend, BackendContext

SIMULATORS = ("mujoco", "pybullet")


def build(registry: Registry, name: str, **params: object) -> Backend:
    spec = registry.get("backend", name)
    seed = np.random.SeedSequence(0)
    backend: Backend = spec.factory(spec.validate(dict(params)),
                                    BackendContext(np.random.default_rng(seed), seed,
                                                   textures=texture_resolver(registry)))
    return backend


def simulator_fixture(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    """Body of the module-scoped ``simulator`` fixture of the test modules."""
    backend = build(registry, request.param)
    yield backend
    backend.close()
