"""``vbench ros2 sim``: a simulated stereo head as real ROS 2 nodes on this machine.

Two processes, as on a robot: the joint controller (:mod:`vbench_ros2.sim_controller`,
like ros2_control's forward_command_controller with speed limits, publishing
``/joint_states``) and the cameras (:mod:`vbench_ros2.sim_cameras`, a vbench backend
rendering both eyes at the joint states). Confined: its own domain id, discovery on
localhost only. It refuses to start when the domain already has a head, prints
``ready`` once every topic is matched, and stops everything on SIGINT or SIGTERM (its
children are in its process group and die with it).
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from vbench.api import VbenchError
from vbench_robotkit.processes import Child, Supervisor, wait_until
from vbench_ros2 import ros_env
from vbench_ros2.images import SIM_ENCODINGS
from vbench_ros2.params import COMMAND_TOPICS
from vbench_ros2.stimulus import REQUEST

LEFT_TOPIC, RIGHT_TOPIC = "/stereo/left/image_raw", "/stereo/right/image_raw"
JOINT_STATES = "/joint_states"
JOINTS = ("left_eye_pan_joint", "right_eye_pan_joint")
STIMULUS_TOPIC = "/vbench/stimulus"
DEFAULT_DOMAIN = 42  # 0-101: their ports stay below Linux's ephemeral range


@dataclass(frozen=True)
class SimOptions:
    """What ``vbench ros2 sim`` runs."""

    domain_id: int = DEFAULT_DOMAIN
    backend: str = "planar"
    backend_params: dict[str, Any] = field(default_factory=dict)
    fps: float = 100.0
    speed_deg_s: float = 100.0
    rate_hz: float = 250.0
    encoding: str = "rgb8"
    discovery_s: float = 3.0
    startup_timeout_s: float = 60.0

    def __post_init__(self) -> None:
        if self.encoding not in SIM_ENCODINGS:
            raise SimError(f"--encoding {self.encoding!r}: one of {', '.join(SIM_ENCODINGS)}")


class SimError(VbenchError):
    """The simulated head could not start."""

    exit_code = 1


def run(options: SimOptions, say: Callable[[str], None]) -> int:
    """Start the head's nodes, print ``ready``, wait for a signal; return the exit code."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(options.domain_id),
               ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1")
    ros = ros_env.load()
    context = ros_env.open_context(options.domain_id, localhost_only=True)
    watcher = ros.node.Node(f"vbench_sim_watch_{os.getpid()}", context=context)
    try:
        with Supervisor("vbench-ros2-sim-") as supervisor:
            logs, children = supervisor.logs, supervisor.children
            say(f"ROS domain {options.domain_id}, discovery on localhost only; logs in {logs}")
            _refuse_a_second_head(watcher, options)
            # both at once (the cameras' start-up, a JIT compilation, is the longer)
            children.append(_start(
                "controller", [sys.executable, "-m", "vbench_ros2.sim_controller", "--domain-id",
                               str(options.domain_id), "--joints", ",".join(JOINTS), "--speed",
                               str(options.speed_deg_s), "--rate", str(options.rate_hz)],
                env, logs, f"joints {', '.join(JOINTS)} on {JOINT_STATES}, commands on "
                           f"{', '.join(COMMAND_TOPICS.values())}"))
            children.append(_start(
                "cameras", [sys.executable, "-m", "vbench_ros2.sim_cameras", "--domain-id",
                            str(options.domain_id), "--backend", options.backend,
                            "--backend-params", json.dumps(options.backend_params), "--fps",
                            str(options.fps), "--encoding", options.encoding],
                env, logs, f"{options.backend} rendering {LEFT_TOPIC}, {RIGHT_TOPIC} "
                           f"({options.encoding}); stimulus {STIMULUS_TOPIC}/*"))
            wait_until(lambda: watcher.count_publishers(JOINT_STATES) > 0
                       and all(watcher.count_subscribers(topic) > 0
                               for topic in COMMAND_TOPICS.values()),
                       children[0], f"topics {JOINT_STATES}, commands", options.startup_timeout_s)
            wait_until(lambda: all(watcher.count_publishers(topic) > 0
                                   for topic in (LEFT_TOPIC, RIGHT_TOPIC))
                       and watcher.count_subscribers(f"{STIMULUS_TOPIC}/{REQUEST}") > 0,
                       children[-1], f"topics {LEFT_TOPIC}, {RIGHT_TOPIC}",
                       options.startup_timeout_s)
            # a head discovered late, or started meanwhile: look for discovery's time again
            _refuse_a_second_head(watcher, options, own=1)
            print("ready", flush=True)
            return supervisor.watch(say)
    except RuntimeError as exc:
        raise SimError(str(exc)) from None
    finally:
        context.try_shutdown()


def _refuse_a_second_head(watcher: Any, options: SimOptions, own: int = 0,
                          wait_s: float | None = None) -> None:
    """RuntimeError if the domain has the head's topics from others than its ``own``
    publishers (one each once started), looked at for ``wait_s`` (discovery's time)."""
    deadline = time.monotonic() + (options.discovery_s if wait_s is None else wait_s)
    topics = (JOINT_STATES, LEFT_TOPIC, RIGHT_TOPIC)
    while True:
        taken = {topic: watcher.count_publishers(topic) - own for topic in topics}
        taken = {topic: count for topic, count in taken.items() if count > 0}
        if taken:
            named = ", ".join(f"{topic} ({count} publisher{'s' * (count > 1)})"
                              for topic, count in taken.items())
            raise RuntimeError(f"another head already runs on ROS domain "
                               f"{options.domain_id}: {named}; stop it or pick another "
                               f"--domain-id (one killed a moment ago stays until its "
                               f"lease ends, ~20 s)")
        if time.monotonic() >= deadline:
            return
        time.sleep(0.1)


def _start(name: str, argv: list[str], env: dict[str, str], logs: Path, what: str) -> Child:
    child = Child(name, argv, env, logs / f"{name}.log")
    print(f"started {name} pid {child.pid}: {what}", flush=True)
    return child
