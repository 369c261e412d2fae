"""The iCub over YARP: vbench's YARP build, a simulated iCub and the ``icub`` backend.

Importing this module loads no YARP: the bindings are imported when a backend or the
simulator starts (see :mod:`vbench_icub.yarp_env`).
"""

from __future__ import annotations

import click

from vbench import hookimpl


@hookimpl
def vbench_register_commands(cli: click.Group) -> None:
    from vbench_icub.commands import icub

    cli.add_command(icub)
