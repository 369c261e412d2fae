"""The mujoco backend: vbench's iCub eye-chain model and a textured plane, rendered by MuJoCo.

Install with ``pip install 'vbench[mujoco]'``; headless rendering uses EGL (Debian:
``apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1``). mujoco is imported
only when a backend is built, so the plugin registers without it and the backend's
construction says what to install.
"""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import BackendRegistrar
from vbench_mujoco.backend import MujocoBackend, MujocoParams

__all__ = ["MujocoBackend", "MujocoParams"]


@hookimpl
def vbench_register_backends(register: BackendRegistrar) -> None:
    register("mujoco", MujocoBackend.create, params=MujocoParams,
             description="MuJoCo OpenGL renderer of vbench's iCub eye-chain model (EGL)")
