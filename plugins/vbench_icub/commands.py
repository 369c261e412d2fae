"""The ``vbench icub`` command group: build YARP, show where it is, run a simulated iCub."""

from __future__ import annotations

import click

from vbench_icub import install, sim, stimulus, yarp_env
from vbench_robotkit.cli import parse_param


def _say(message: str) -> None:
    click.echo(message, err=True)


@click.group("icub")
def icub() -> None:
    """The iCub over YARP: build vbench's YARP, run a simulated iCub."""


@icub.command("install-yarp")
@click.option("--force", is_flag=True, help="Rebuild even if a finished build is cached.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Parallel compile jobs (default: the number of CPUs).")
@click.option("--keep-build", is_flag=True, help="Keep the build folder (sources, objects).")
def install_yarp(force: bool, jobs: int | None, keep_build: bool) -> None:
    """Build YARP 3.5.0 with the devices vbench needs into the per-user cache.

    Reuses the cached build when the recipe has not changed. Installs the missing
    Debian build packages when run as root.
    """
    prefix = install.install(_say, force=force, jobs=jobs, keep_build=keep_build)
    click.echo(str(prefix))


@icub.command("yarp-env")
@click.option("--shell", "shell", is_flag=True, help="Print `export` lines for a shell.")
def yarp_env_command(shell: bool) -> None:
    """Print where vbench's YARP is (or, with --shell, the variables to use it by hand)."""
    prefix = yarp_env.require_prefix()
    if not shell:
        click.echo(str(prefix))
        return
    env = yarp_env.subprocess_env({}, prefix)
    for name in ("PATH", "LD_LIBRARY_PATH", "PYTHONPATH", "YARP_DATA_DIRS"):
        click.echo(f"export {name}={env[name]}:${name}")


@icub.command("sim")
@click.option("--backend", default="planar", show_default=True,
              help="The vbench backend that renders the cameras.")
@click.option("--backend-param", "backend_params", multiple=True, metavar="KEY=VALUE",
              help="A parameter of that backend (VALUE as JSON, else a string); repeatable.")
@click.option("--robot", default="/icubSim", show_default=True,
              help="Port prefix: the head is ROBOT/head, the cameras ROBOT/cam/left, /right.")
@click.option("--fps", type=click.FloatRange(min=1.0, max=500.0), default=100.0,
              show_default=True, help="Highest camera frame rate.")
@click.option("--speed", "speed_deg_s", type=click.FloatRange(min=0.0), default=50.0,
              show_default=True, help="Reference speed of every joint, deg/s (0: jumps).")
@click.option("--stimulus-port", default=stimulus.DEFAULT_PORT, show_default=True,
              help="The RPC port that shows a texture at a depth.")
@click.option("--server-port", type=click.IntRange(1, 65535), default=10000, show_default=True,
              help="Port of the name server started on 127.0.0.1 when none answers.")
def sim_command(backend: str, backend_params: tuple[str, ...], robot: str, fps: float,
                speed_deg_s: float, stimulus_port: str, server_port: int) -> None:
    """Run a simulated iCub on YARP: head, cameras and stimulus; `ready` once up.

    Starts a name server (127.0.0.1) unless one answers, the head's yarpdev and the
    camera process; stops them all on Ctrl-C or SIGTERM.
    """
    options = sim.SimOptions(robot=robot.rstrip("/"), backend=backend,
                             backend_params=dict(parse_param(p) for p in backend_params),
                             fps=fps, speed_deg_s=speed_deg_s, stimulus_port=stimulus_port,
                             server_port=server_port)
    code = sim.run(options, _say)
    if code:
        raise click.exceptions.Exit(code)
