"""The iCub over YARP: vbench's YARP build, a simulated iCub and the ``icub`` backend.

Importing this module loads no YARP: the bindings are imported when a backend or the
simulator starts (see :mod:`vbench_icub.yarp_env`).
"""

from __future__ import annotations

import click

from vbench import hookimpl
from vbench.api import BackendRegistrar


@hookimpl
def vbench_register_commands(cli: click.Group) -> None:
    from vbench_icub.commands import icub

    cli.add_command(icub)


@hookimpl
def vbench_register_backends(register: BackendRegistrar) -> None:
    from vbench_icub.backend import IcubBackend
    from vbench_icub.params import IcubParams

    register("icub", IcubBackend.create, params=IcubParams,
             description="an iCub (real, or `vbench icub sim`) over YARP: head joint 5 "
                         "vergence, the two camera ports (build YARP: vbench icub install-yarp)")
