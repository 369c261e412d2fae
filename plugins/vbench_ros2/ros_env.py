"""ROS 2 for vbench: rclpy imported on first use, and contexts confined as asked.

rclpy and the message packages come from PyPI (the ``[ros2]`` extra: ``ros-rclpy`` with
Fast DDS through ``ros-rmw-fastrtps-cpp``); no ROS installation is needed. Each backend
or sim node gets a context of its own on one domain id; ``localhost_only`` keeps its
discovery on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``).
"""

from __future__ import annotations

import contextlib
import importlib
import os
import signal
import threading
from dataclasses import dataclass
from types import FrameType
from typing import Any

from vbench.api import ComponentError

EXTRA = "pip install 'vbench[ros2]'"
DOMAIN_ID_MAX = 232  # the highest id whose ports Fast DDS can map


@dataclass(frozen=True)
class Ros:
    """The rclpy modules and message classes vbench uses (typed loosely: rclpy's own)."""

    rclpy: Any
    node: Any
    qos: Any
    executors: Any
    signals: Any
    Image: Any
    JointState: Any
    Float64MultiArray: Any
    String: Any
    JointTrajectory: Any
    JointTrajectoryPoint: Any


_loaded: Ros | None = None


def load() -> Ros:
    """rclpy and the messages, or a ComponentError naming the ``[ros2]`` extra."""
    global _loaded
    if _loaded is None:
        try:
            modules = {name: importlib.import_module(name) for name in (
                "rclpy", "rclpy.duration", "rclpy.node", "rclpy.qos", "rclpy.executors",
                "rclpy.signals",
                "sensor_msgs.msg", "std_msgs.msg", "trajectory_msgs.msg")}
        except ImportError as exc:
            raise ComponentError(f"ROS 2 (rclpy) is not installed ({exc}): {EXTRA}") from None
        sensor, std = modules["sensor_msgs.msg"], modules["std_msgs.msg"]
        trajectory = modules["trajectory_msgs.msg"]
        _loaded = Ros(modules["rclpy"], modules["rclpy.node"], modules["rclpy.qos"],
                      modules["rclpy.executors"], modules["rclpy.signals"], sensor.Image,
                      sensor.JointState, std.Float64MultiArray, std.String,
                      trajectory.JointTrajectory, trajectory.JointTrajectoryPoint)
    return _loaded


def available() -> bool:
    """Whether rclpy imports (for skipping tests)."""
    try:
        load()
    except ComponentError:
        return False
    return True


def resolve_domain(domain_id: int | None) -> int:
    """``domain_id``, else ``$ROS_DOMAIN_ID``, else 0."""
    if domain_id is not None:
        return domain_id
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    if not text.isdigit() or int(text) > DOMAIN_ID_MAX:
        raise ComponentError(f"ROS_DOMAIN_ID={text!r} is not a domain id (0-{DOMAIN_ID_MAX})")
    return int(text)


def open_context(domain_id: int, localhost_only: bool) -> Any:
    """A started rclpy context on ``domain_id``; Ctrl-C is left to Python (no rclpy handler)."""
    ros = load()
    if localhost_only:
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = ros.rclpy.Context()
    ros.rclpy.init(context=context, domain_id=domain_id,
                   signal_handler_options=ros.signals.SignalHandlerOptions.NO)
    return context


def stamp_seconds(stamp: Any) -> float:
    """A ``builtin_interfaces/Time`` in seconds."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def set_stamp(header: Any, seconds: float) -> None:
    """Write ``seconds`` (system clock) into a message header's stamp."""
    nanoseconds = round(seconds * 1e9)
    header.stamp.sec, header.stamp.nanosec = divmod(nanoseconds, 1_000_000_000)


def spin_until_signal(context: Any, node: Any) -> None:
    """Spin ``node`` until SIGINT or SIGTERM (the sim's child processes), then leave cleanly."""
    executor = load().executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    stop = threading.Event()

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    try:
        while not stop.is_set() and context.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        close_executor(executor, context)


def close_executor(executor: Any, context: Any) -> None:
    """Stop ``executor``, then shut ``context`` down (in that order: the executor's guard
    conditions belong to the context)."""
    if executor is not None:
        with contextlib.suppress(Exception):
            executor.shutdown(timeout_sec=1.0)
    if context.ok():
        context.try_shutdown()
