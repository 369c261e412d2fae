"""The ``vbench ros2`` command group: run a simulated stereo head on ROS 2."""

from __future__ import annotations

import click

from vbench_robotkit.cli import parse_param
from vbench_ros2 import sim
from vbench_ros2.images import SIM_ENCODINGS
from vbench_ros2.ros_env import DOMAIN_ID_MAX


def _say(message: str) -> None:
    click.echo(message, err=True)


@click.group("ros2")
def ros2() -> None:
    """A stereo head over ROS 2: run a simulated one."""


@ros2.command("sim")
@click.option("--domain-id", type=click.IntRange(0, DOMAIN_ID_MAX), default=sim.DEFAULT_DOMAIN,
              show_default=True, help="ROS domain id of the head's nodes.")
@click.option("--backend", default="planar", show_default=True,
              help="The vbench backend that renders the cameras.")
@click.option("--backend-param", "backend_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of that backend (VALUE as JSON, else a string); repeatable.")
@click.option("--fps", type=click.FloatRange(min=1.0, max=500.0), default=100.0,
              show_default=True, help="Highest camera frame rate.")
@click.option("--speed", "speed_deg_s", type=click.FloatRange(min=0.0), default=100.0,
              show_default=True, help="Speed limit of every joint, deg/s (0: jumps).")
@click.option("--rate", "rate_hz", type=click.FloatRange(min=10.0, max=2000.0),
              default=250.0, show_default=True, help="Joint states published per second.")
@click.option("--encoding", type=click.Choice(sorted(SIM_ENCODINGS)), default="rgb8",
              show_default=True, help="Image encoding (rgba8: to see a client refuse it).")
def sim_command(domain_id: int, backend: str, backend_params: tuple[str, ...], fps: float,
                speed_deg_s: float, rate_hz: float, encoding: str) -> None:
    """Run a simulated stereo head on ROS 2 (this machine only); `ready` once up.

    Starts the joint controller and the cameras as ROS 2 nodes on DOMAIN_ID with
    discovery on localhost only; stops them on Ctrl-C or SIGTERM.
    """
    options = sim.SimOptions(domain_id=domain_id, backend=backend,
                             backend_params=dict(parse_param(p) for p in backend_params),
                             fps=fps, speed_deg_s=speed_deg_s, rate_hz=rate_hz,
                             encoding=encoding)
    code = sim.run(options, _say)
    if code:
        raise click.exceptions.Exit(code)
