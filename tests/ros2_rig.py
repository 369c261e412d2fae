"""The test rig of the ROS 2 plugin: sims on domains of their own, a watching node.

Real DDS (Fast DDS through rclpy) on loopback: every sim and every client here runs
with discovery on localhost only, each sim on a domain id of its own, picked from this
pytest process's pid so that two test runs on one machine do not meet. Every process
started here is in a group of its own and is killed at teardown.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import threading
import time
from dataclasses import dataclass
from typing import Any

import pytest
from process_rig import Loopback, Processes, Sim, start_sim

rclpy = pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from vbench_ros2 import ros_env  # noqa: E402 - after the skip

SIM_ARGS = ("--fps", "100", "--speed", "100")
_domains = itertools.count()


def next_domain() -> int:
    """A domain id (10-99, whose ports stay below the ephemeral range) new to this process."""
    return 10 + (os.getpid() * 7 + next(_domains)) % 90


@dataclass
class HeadSim:
    """A running ``vbench ros2 sim`` and its domain."""

    domain_id: int
    sim: Sim

    def params(self, **extra: Any) -> dict[str, Any]:
        """The ros2 backend's parameters for this sim. The sim lands on its targets exactly,
        so a reading counts as reached only there: one taken mid-motion, within the default
        0.01 deg, would make the measured vergence depend on the machine's load."""
        return {"domain_id": self.domain_id, "localhost_only": True, "speed_deg_s": 100.0,
                "position_tolerance_deg": 1e-6, **extra}


def start_head(processes: Processes, *args: str, domain_id: int | None = None,
               name: str = "sim") -> HeadSim:
    domain = next_domain() if domain_id is None else domain_id
    sim = start_sim(processes, "--domain-id", str(domain), *SIM_ARGS, *args,
                    command=("ros2", "sim"), name=name)
    return HeadSim(domain, sim)


def processes(logs: Any) -> Processes:
    return Processes(Loopback(), dict(os.environ, PYTHONUNBUFFERED="1"), logs)


class Watcher:
    """A node of the test's own: the joint states and the commands it sees on a domain."""

    _count = itertools.count()

    def __init__(self, domain_id: int, command_topic: str = "/eye_position_controller/commands"
                 ) -> None:
        ros = ros_env.load()
        self.context = ros_env.open_context(domain_id, localhost_only=True)
        self.node = ros.node.Node(f"test_watcher_{os.getpid()}_{next(self._count)}",
                                  context=self.context)
        self.lock = threading.Lock()
        self.joints: dict[str, float] = {}
        self.commands: list[list[float]] = []
        self.node.create_subscription(ros.JointState, "/joint_states", self._on_joints, 10)
        kind = ros.JointTrajectory if "trajectory" in command_topic else ros.Float64MultiArray
        self.node.create_subscription(kind, command_topic, self._on_command, 100)
        self.trajectories: list[Any] = []
        self.executor = ros.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()
        deadline = time.monotonic() + 20.0
        while not self.joints:  # discovered the head, and it streams
            if time.monotonic() > deadline:
                self.close()
                raise AssertionError(f"the watcher saw no joint states on domain {domain_id}")
            time.sleep(0.02)

    def _spin(self) -> None:
        with contextlib.suppress(Exception):
            self.executor.spin()

    def _on_joints(self, message: Any) -> None:
        with self.lock:
            self.joints = {str(name): math.degrees(value)
                           for name, value in zip(message.name, message.position, strict=False)}

    def _on_command(self, message: Any) -> None:
        with self.lock:
            if hasattr(message, "points"):
                self.trajectories.append(message)
            else:
                self.commands.append([math.degrees(value) for value in message.data])

    def vergence(self) -> float:
        """right - left pan (REP 103), deg; nan before the first joint state."""
        with self.lock:
            if not self.joints:
                return math.nan
            return self.joints["right_eye_pan_joint"] - self.joints["left_eye_pan_joint"]

    def close(self) -> None:
        ros_env.close_executor(self.executor, self.context)
        self.thread.join(2.0)
