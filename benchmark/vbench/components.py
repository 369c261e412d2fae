"""Other plugins' components, for a plugin that builds on them (public).

A plugin that drives one component with another, such as a simulated robot that renders
its cameras with a registered simulator backend, builds it here by registered name, with
the same validation and contexts as a scenario would give it.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vbench._host.plugins import default_registry
from vbench._host.textures import load_texture_set, texture_resolver
from vbench.api import Backend, BackendContext, TextureSet
from vbench.errors import ComponentError

__all__ = ["build_backend", "texture_set"]


def build_backend(name: str, params: Mapping[str, Any] | None = None, *, seed: int = 0,
                  seed_index: int = 0) -> Backend:
    """The installed backend ``name``, its ``params`` validated by its own model."""
    registry = default_registry()
    spec = registry.get("backend", name)
    sequence = np.random.SeedSequence(seed, spawn_key=(seed_index,))
    backend = spec.build(spec.parse(params or {}, f"backend {name}: params"),
                         BackendContext(np.random.default_rng(sequence), sequence, seed_index,
                                        texture_resolver(registry)))
    if not isinstance(backend, Backend):
        raise ComponentError(f"backend '{name}' built a {type(backend).__name__}, not a "
                             f"Backend")
    return backend


def texture_set(reference: str | Mapping[str, Any]) -> TextureSet:
    """A texture set as a scenario names it: ``"natural"``, ``"folder:/data"`` or a table."""
    return load_texture_set(default_registry(), reference)
