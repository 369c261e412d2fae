"""``vbench icub sim``: a simulated iCub on a real YARP network.

It starts (in order) a name server unless one answers, ``yarpdev`` serving the head
(:file:`config/head.ini`: controlBoard_nws_yarp over the patched fakeMotionControl, 6
joints with the iCub's names and limits) as ``<robot>/head``, and the camera process
(:mod:`vbench_icub.cameras`) that renders ``<robot>/cam/left`` and ``/right`` with a
vbench backend and serves the stimulus port. It prints ``ready`` once every port
answers, and stops everything on SIGINT or SIGTERM. The logs of its parts are kept
(in the folder it names) when something went wrong.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vbench.api import VbenchError
from vbench_icub import stimulus, yarp_env
from vbench_icub.head import Head
from vbench_icub.network import LOCAL_HOSTS, configured_server
from vbench_robotkit.processes import Child, Supervisor, wait_until

HEAD_CONFIG = Path(__file__).resolve().parent / "config" / "head.ini"
JOINTS = 6


@dataclass(frozen=True)
class SimOptions:
    """What ``vbench icub sim`` runs."""

    robot: str = "/icubSim"
    backend: str = "planar"
    backend_params: dict[str, Any] = field(default_factory=dict)
    fps: float = 100.0
    speed_deg_s: float = 50.0
    stimulus_port: str = stimulus.DEFAULT_PORT
    server_ip: str = "127.0.0.1"
    server_port: int = 10000
    startup_timeout_s: float = 60.0


class SimError(VbenchError):
    """The simulated iCub could not start."""


def run(options: SimOptions, say: Callable[[str], None]) -> int:
    """Start the simulated iCub, print ``ready``, wait for a signal; return the exit code."""
    prefix = yarp_env.require_prefix()
    env = yarp_env.subprocess_env(prefix=prefix)
    yarp = yarp_env.import_yarp()
    yarp.Network.init()
    try:
        with Supervisor("vbench-icub-sim-") as supervisor:
            logs, children = supervisor.logs, supervisor.children
            say(f"logs in {logs}")
            server = configured_server(yarp)
            if server is None or not yarp.Network.checkNetwork(1.0):
                children.append(_start_name_server(yarp, server, options, prefix, env, logs,
                                                   say))
            children.append(_start_head(yarp, options, prefix, env, logs, say))
            children.append(_start_cameras(yarp, options, env, logs, say))
            print("ready", flush=True)
            return supervisor.watch(say)
    except RuntimeError as exc:
        raise SimError(str(exc)) from None
    finally:
        yarp.Network.fini()


def _announce(child: Child, what: str, say: Callable[[str], None]) -> None:
    print(f"started {child.name} pid {child.pid}: {what}", flush=True)
    say(f"{child.name}: log {child.log}")


def _start_name_server(yarp: Any, server: tuple[str, int] | None, options: SimOptions,
                       prefix: Path, env: dict[str, str], logs: Path,
                       say: Callable[[str], None]) -> Child:
    """yarpserver on loopback: where the configuration says, else configured first."""
    if server is None:
        ip, port = options.server_ip, options.server_port
        say(f"no YARP name server is configured: `yarp conf {ip} {port}`")
        subprocess.run([yarp_env.executable("yarp", prefix), "conf", ip, str(port)], env=env,
                       check=True, stdout=subprocess.DEVNULL)
        yarp.Network.fini()  # read the new configuration
        yarp.Network.init()
    else:
        ip, port = server
        if ip not in LOCAL_HOSTS:
            raise RuntimeError(f"the configured YARP name server {ip}:{port} does not answer, "
                               f"and it is not on this machine's loopback: start it, or "
                               f"`yarp conf {options.server_ip} {options.server_port}`")
        say(f"the YARP name server {ip}:{port} does not answer: starting it")
    child = Child("yarpserver", [yarp_env.executable("yarpserver", prefix), "--ip", ip,
                                 "--socket", str(port)], env, logs / "yarpserver.log")
    _announce(child, f"name server {ip}:{port}", say)
    wait_until(lambda: bool(yarp.Network.checkNetwork(0.5)), child, "name server",
               options.startup_timeout_s)
    return child


def _start_head(yarp: Any, options: SimOptions, prefix: Path, env: dict[str, str],
                logs: Path, say: Callable[[str], None]) -> Child:
    name = f"{options.robot}/head"
    if yarp.Network.exists(f"{name}/rpc:i", True):
        raise RuntimeError(f"a head {name} already runs on this YARP network")
    child = Child("head", [yarp_env.executable("yarpdev", prefix), "--from", str(HEAD_CONFIG),
                           "--name", name], env, logs / "head.log")
    _announce(child, f"yarpdev {name}", say)
    ports = [f"{name}/{port}" for port in ("rpc:i", "command:i", "state:o", "stateExt:o")]
    wait_until(lambda: all(yarp.Network.exists(port, True) for port in ports), child,
               f"ports {', '.join(ports)}", options.startup_timeout_s)
    head = Head(yarp, name, f"/vbench/sim{options.robot}/setup/head")
    try:
        for joint in range(JOINTS):
            head.set_speed(joint, options.speed_deg_s)
    finally:
        head.close()
    return child


def _start_cameras(yarp: Any, options: SimOptions, env: dict[str, str], logs: Path,
                   say: Callable[[str], None]) -> Child:
    argv = [sys.executable, "-m", "vbench_icub.cameras", "--robot", options.robot,
            "--backend", options.backend, "--backend-params", json.dumps(options.backend_params),
            "--fps", str(options.fps), "--stimulus-port", options.stimulus_port]
    child = Child("cameras", argv, env, logs / "cameras.log")
    ports = [f"{options.robot}/cam/left", f"{options.robot}/cam/right", options.stimulus_port]
    _announce(child, f"{options.backend} rendering {', '.join(ports)}", say)
    wait_until(lambda: all(yarp.Network.exists(port, True) for port in ports), child,
               f"ports {', '.join(ports)}", options.startup_timeout_s)
    return child
