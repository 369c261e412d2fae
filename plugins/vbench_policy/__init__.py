"""The ``policy`` controller: scores any policy over vbench's Gymnasium observation
(a function, or a saved Stable-Baselines3 model) through vbench's protocol."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import ControllerRegistrar
from vbench_policy.controller import PolicyController
from vbench_policy.params import PolicyParams

__all__ = ["PolicyController", "PolicyParams"]


@hookimpl
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    register("policy", PolicyController.from_params, params=PolicyParams,
             description="a policy of vbench.gym's observation: 'module:function' or a "
                         "saved Stable-Baselines3 model")
