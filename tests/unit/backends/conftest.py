"""The simulator backends, built through the registry as a scenario builds them."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from vbench.api import Backend, BackendContext
from vbench.plugins import Registry

SIMULATORS = ("mujoco", "pybullet")


def build(registry: Registry, name: str, **params: object) -> Backend:
    spec = registry.get("backend", name)
    seed = np.random.SeedSequence(0)
    backend: Backend = spec.factory(spec.validate(dict(params)),
                                    BackendContext(np.random.default_rng(seed), seed))
    return backend


@pytest.fixture(scope="module", params=SIMULATORS)
def simulator(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    backend = build(registry, request.param)
    yield backend
    backend.close()
