"""The one place where vbench_icub reaches past :mod:`vbench.api` into the core.

The simulated iCub (``vbench icub sim``) renders its cameras with another registered
backend (planar by default), which only the core's plugin registry can build. Plugins
are meant to import only :mod:`vbench` and :mod:`vbench.api`: this module keeps that
exception small and in one spot, imported by the simulator's camera process only.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from vbench.api import Backend, BackendContext, ComponentError


def build_backend(name: str, params: Mapping[str, Any]) -> Backend:
    """The registered backend ``name`` built with ``params`` (its own validation)."""
    from vbench.plugins import default_registry  # core internals: see the module docstring

    if name == "icub":
        raise ComponentError("the simulated iCub cannot render its cameras with the icub "
                             "backend itself: pick a simulator (e.g. planar)")
    spec = default_registry().get("backend", name)
    seed = np.random.SeedSequence(0)
    backend = spec.build(spec.parse(params, f"{name} params"), BackendContext(
        np.random.default_rng(seed), seed))
    if not isinstance(backend, Backend):
        raise ComponentError(f"backend {name} built a {type(backend).__name__}")
    return backend
