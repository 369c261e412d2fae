"""The backend's ROS 2 node: the head's image and joint state topics, its command topic.

A node in a context of its own, spun by an executor in a background thread. Callbacks
only keep the latest message of each topic (with its stamp and when it came); the
backend's thread waits on them with :meth:`HeadLink.wait`. Every error names a topic.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from vbench.api import ComponentError
from vbench_ros2 import ros_env
from vbench_ros2.params import Ros2Params
from vbench_ros2.stimulus import REPLY_DEPTH, REQUEST, SHOWN, StimulusReply

_instances = itertools.count()


@dataclass(frozen=True)
class Frame:
    message: Any  # sensor_msgs/Image, decoded when paired
    stamp_s: float
    received_s: float  # time.monotonic()


@dataclass(frozen=True)
class JointReading:
    positions_deg: dict[str, float]
    stamp_s: float
    received_s: float


def qos_profile(ros: ros_env.Ros, name: str) -> Any:
    """The named subscription profile (sensor_data: best effort, the last 5)."""
    return {"sensor_data": ros.qos.qos_profile_sensor_data,
            "reliable": ros.qos.QoSProfile(depth=10),
            "system_default": ros.qos.qos_profile_system_default}[name]


class HeadLink:
    """Subscriptions to both cameras and the joint states; the command publisher."""

    def __init__(self, params: Ros2Params) -> None:
        self.params = p = params
        self.ros = ros = ros_env.load()
        self.domain_id = ros_env.resolve_domain(p.domain_id)
        self.topics = {"left": p.left_image_topic, "right": p.right_image_topic}
        self.command_topic = p.topic_of_commands()
        self._condition = threading.Condition()
        self.frames: dict[str, Frame | None] = {"left": None, "right": None}
        self.joints: JointReading | None = None
        self._replies: dict[int, StimulusReply] = {}
        self._context: Any = ros_env.open_context(self.domain_id, p.localhost_only)
        self._thread: threading.Thread | None = None
        self._executor: Any = None
        try:
            self.node = ros.node.Node(f"vbench_ros2_{os.getpid()}_{next(_instances)}",
                                      context=self._context)
            qos = qos_profile(ros, p.qos)
            for eye, topic in self.topics.items():
                self.node.create_subscription(ros.Image, topic, self._on_image(eye), qos)
            self.node.create_subscription(ros.JointState, p.joint_states_topic,
                                          self._on_joints, qos)
            command_type = (ros.Float64MultiArray if p.command == "forward"
                            else ros.JointTrajectory)
            self.commands = self.node.create_publisher(command_type, self.command_topic, 10)
            reliable = ros.qos.QoSProfile(depth=REPLY_DEPTH)
            self.requests = self.node.create_publisher(
                ros.Image, f"{p.stimulus_topic}/{REQUEST}", reliable)
            self.node.create_subscription(ros.String, f"{p.stimulus_topic}/{SHOWN}",
                                          self._on_reply, reliable)
            self._executor = ros.executors.SingleThreadedExecutor(context=self._context)
            self._executor.add_node(self.node)
            self._thread = threading.Thread(target=self._spin, name="ros2-link", daemon=True)
            self._thread.start()
        except BaseException:
            self.close()
            raise

    # --- callbacks (the executor's thread) -----------------------------------------------

    def _spin(self) -> None:
        with contextlib.suppress(Exception):  # the context shut down under it: closing
            self._executor.spin()

    def _on_image(self, eye: str) -> Callable[[Any], None]:
        def store(message: Any) -> None:
            frame = Frame(message, ros_env.stamp_seconds(message.header.stamp),
                          time.monotonic())
            with self._condition:
                self.frames[eye] = frame
                self._condition.notify_all()
        return store

    def _on_joints(self, message: Any) -> None:
        positions = {str(name): math.degrees(value)
                     for name, value in zip(message.name, message.position, strict=False)}
        reading = JointReading(positions, ros_env.stamp_seconds(message.header.stamp),
                               time.monotonic())
        with self._condition:
            self.joints = reading
            self._condition.notify_all()

    def _on_reply(self, message: Any) -> None:
        reply = StimulusReply.from_json(str(message.data))
        with self._condition:
            self._replies[reply.id] = reply
            self._condition.notify_all()

    # --- the backend's thread --------------------------------------------------------------

    def wait(self, ready: Callable[[], bool], timeout_s: float) -> bool:
        """Wait until ``ready()`` (called under the lock) or ``timeout_s``; whether it was."""
        with self._condition:
            return self._condition.wait_for(ready, timeout_s)

    def take_reply(self, request_id: int) -> StimulusReply | None:
        with self._condition:
            return self._replies.pop(request_id, None)

    def has_reply(self, request_id: int) -> bool:
        return request_id in self._replies

    def publishers(self, topic: str) -> int:
        return int(self.node.count_publishers(topic))

    def subscribers(self, topic: str) -> int:
        return int(self.node.count_subscribers(topic))

    def describe(self) -> str:
        where = "this machine" if self.params.localhost_only else "the network"
        return f"ROS domain {self.domain_id} on {where}"

    def require_one_publisher(self, topics: list[str]) -> None:
        """ComponentError naming a topic with no publisher or with more than one."""
        for topic in topics:
            count = self.publishers(topic)
            if count > 1:
                raise ComponentError(f"{count} publishers on {topic} ({self.describe()}): "
                                     f"another head (a second sim?) runs on this domain; "
                                     f"its messages would be mixed in (a head killed a "
                                     f"moment ago stays until its lease ends, ~20 s)")
            if count == 0:
                raise ComponentError(f"no publisher on {topic} any more ({self.describe()})")

    def flush_commands(self, timeout_s: float = 0.5) -> None:
        """Wait (briefly) until the controller has every command sent (before leaving)."""
        duration = self.ros.rclpy.duration.Duration(seconds=timeout_s)
        self.commands.wait_for_all_acked(duration)

    def close(self) -> None:
        """Shut the context down (ends the spinning thread); safe twice."""
        if self._context is None:
            return
        try:
            ros_env.close_executor(self._executor, self._context)
        finally:
            if self._thread is not None:
                self._thread.join(2.0)
            self._context = None
