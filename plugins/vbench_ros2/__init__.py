"""A stereo head over ROS 2: the ``ros2`` backend and ``vbench ros2 sim``.

Importing this module loads no ROS: rclpy is imported when a backend or the simulator
starts (:mod:`vbench_ros2.ros_env`; the ``[ros2]`` extra installs it from PyPI).
"""

from __future__ import annotations

import click

from vbench import hookimpl
from vbench.api import BackendRegistrar


@hookimpl
def vbench_register_commands(cli: click.Group) -> None:
    from vbench_ros2.commands import ros2

    cli.add_command(ros2)


@hookimpl
def vbench_register_backends(register: BackendRegistrar) -> None:
    from vbench_ros2.backend import Ros2Backend
    from vbench_ros2.params import Ros2Params

    register("ros2", Ros2Backend.create, params=Ros2Params,
             description="a stereo head over ROS 2 (real, or `vbench ros2 sim`): two "
                         "sensor_msgs/Image topics, joint states, ros2_control commands")
