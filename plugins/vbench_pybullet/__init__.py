"""The pybullet backend: vbench's iCub eye-chain model and a textured plane, rendered by
pybullet's CPU TinyRenderer in DIRECT mode (no GL needed).

Install with ``pip install 'vbench[pybullet]'``. pybullet is imported only when a
backend is built, so the plugin registers without it and the backend's construction
says what to install.
"""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import BackendRegistrar
from vbench_pybullet.backend import PybulletBackend, PybulletParams

__all__ = ["PybulletBackend", "PybulletParams"]


@hookimpl
def vbench_register_backends(register: BackendRegistrar) -> None:
    register("pybullet", PybulletBackend.create, params=PybulletParams,
             description="pybullet TinyRenderer (CPU) of vbench's iCub eye-chain model")
