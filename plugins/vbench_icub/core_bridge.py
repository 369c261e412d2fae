"""The simulated iCub renders its cameras with another registered backend (planar by
default), built by name through the public :mod:`vbench.components`."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from vbench.api import Backend, ComponentError
from vbench.components import build_backend as build_registered


def build_backend(name: str, params: Mapping[str, Any]) -> Backend:
    """The registered backend ``name`` built with ``params`` (its own validation)."""
    if name == "icub":
        raise ComponentError("the simulated iCub cannot render its cameras with the icub "
                             "backend itself: pick a simulator (e.g. planar)")
    return build_registered(name, params)
