"""The planar backend: an exact analytic renderer of a textured plane and two verging eyes."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import BackendRegistrar
from vbench_planar.backend import PlanarBackend, PlanarParams

__all__ = ["PlanarBackend", "PlanarParams"]


@hookimpl
def vbench_register_backends(register: BackendRegistrar) -> None:
    register("planar", PlanarBackend.create, params=PlanarParams,
             description="exact plane-induced homography renderer (fast, no GL)")
