"""The intrinsically motivated coder of Lonini et al. 2013 (active efficient coding)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import click

from vbench import hookimpl
from vbench.api import ControllerRegistrar
from vbench.deferred import deferred, lazy_exports
from vbench_aec.params import AECParams

if TYPE_CHECKING:
    from vbench_aec.controller import AEC

__all__ = ["AEC", "AECParams"]
__getattr__ = lazy_exports(__name__, {"AEC": "vbench_aec.controller"})


@hookimpl
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    register("aec", deferred("vbench_aec.controller:AEC.from_params"), params=AECParams,
             description="sparse coding + natural actor-critic, rewarded by its own "
                         "reconstruction error (the paper's model)")


@hookimpl
def vbench_register_commands(cli: click.Group) -> None:
    from vbench_aec.commands import aec

    cli.add_command(aec)
