"""The intrinsically motivated coder of Lonini et al. 2013 (active efficient coding)."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import ControllerRegistrar
from vbench_aec.controller import AEC
from vbench_aec.params import AECParams

__all__ = ["AEC", "AECParams"]


@hookimpl
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    register("aec", AEC.from_params, params=AECParams,
             description="sparse coding + natural actor-critic, rewarded by its own "
                         "reconstruction error (the paper's model)")
