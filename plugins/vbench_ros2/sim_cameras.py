"""The simulated head's cameras: a vbench backend renders both eyes at the joint states.

Run by ``vbench ros2 sim`` as ``python -m vbench_ros2.sim_cameras``. For each new joint
state (at most ``fps`` a second) it publishes a stereo pair stamped with that joint
state's stamp: a frame stamped t shows the eyes as they were at t. It renders anew only
when the vergence or the stimulus changed (else it sends the same pixels, restamped).
It serves the stimulus topics (:mod:`vbench_ros2.stimulus`) too.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from vbench.api import Backend, ComponentError, Texture
from vbench.components import build_backend
from vbench_ros2 import ros_env
from vbench_ros2.eyes import EyeSplit
from vbench_ros2.images import SIM_ENCODINGS, gray_message
from vbench_ros2.stimulus import (
    REPLY_DEPTH,
    REQUEST,
    SHOWN,
    StimulusReply,
    StimulusRequest,
    texture_of,
)


class CameraNode:
    def __init__(self, ros: ros_env.Ros, context: Any, backend: Backend,
                 args: argparse.Namespace) -> None:
        self.ros, self.backend, self.args = ros, backend, args
        self.node = ros.node.Node("vbench_sim_cameras", context=context)
        sensor = ros.qos.qos_profile_sensor_data
        self.publishers = {"left": self.node.create_publisher(ros.Image, args.left_topic, sensor),
                           "right": self.node.create_publisher(ros.Image, args.right_topic,
                                                               sensor)}
        self.left_joint, self.right_joint = args.left_joint, args.right_joint
        self.split = EyeSplit()
        reliable = ros.qos.QoSProfile(depth=REPLY_DEPTH)
        self.replies = self.node.create_publisher(ros.String, f"{args.stimulus_topic}/{SHOWN}",
                                                  reliable)
        self.node.create_subscription(ros.Image, f"{args.stimulus_topic}/{REQUEST}",
                                      self._on_request, reliable)
        self.node.create_subscription(ros.JointState, args.joint_states_topic, self._on_joints,
                                      10)
        self.textures: dict[str, Texture] = {}
        self.since_s: float | None = None
        self.period = 1.0 / args.fps
        self.last_stamp, self.last_publish = -1.0, -math.inf
        self.rendered: tuple[float, int] | None = None  # (vergence, stimulus count)
        self.messages: dict[str, Any] = {}
        self.shown_count = 0
        self.warned: set[str] = set()
        camera = backend.camera
        blank = np.full((camera.height, camera.width), 0.5, dtype=np.float32)
        self._encode({"left": blank, "right": blank})

    def _on_request(self, message: Any) -> None:
        try:
            request, pixels = StimulusRequest.parse(message)
        except (ValueError, KeyError) as exc:
            self._warn("request", f"a stimulus request that cannot be read: {exc}")
            return
        try:
            if pixels is not None:
                self.textures[request.key] = texture_of(request.key, pixels)
            texture = self.textures.get(request.key)
            if texture is None:
                reply = StimulusReply(request.id, request.key, "unknown")
            else:
                self.backend.set_stimulus(texture, request.depth_m)
                self.shown_count += 1
                self.since_s = time.time()
                reply = StimulusReply(request.id, request.key, "shown",
                                      self.backend.depth_m, self.since_s)
        except Exception as exc:  # a bad request must not stop the cameras
            reply = StimulusReply(request.id, request.key, "fail",
                                  message=f"{type(exc).__name__}: {exc}")
        out = self.ros.String()
        out.data = reply.to_json()
        self.replies.publish(out)

    def _on_joints(self, message: Any) -> None:
        stamp = ros_env.stamp_seconds(message.header.stamp)
        now = time.monotonic()
        if stamp <= self.last_stamp or now - self.last_publish < self.period:
            return
        if self.since_s is not None and stamp < self.since_s:
            return  # it would show the new stimulus with a stamp before it was shown
        positions = dict(zip(message.name, message.position, strict=False))
        if self.left_joint not in positions or self.right_joint not in positions:
            self._warn("joints", f"joint states without {self.left_joint} and "
                       f"{self.right_joint}")
            return
        vergence = self.split.vergence(math.degrees(positions[self.left_joint]),
                                       math.degrees(positions[self.right_joint]))
        self._render(vergence)
        for eye, publisher in self.publishers.items():
            message = self.messages[eye]
            ros_env.set_stamp(message.header, stamp)
            publisher.publish(message)
        self.last_stamp, self.last_publish = stamp, now

    def _render(self, vergence: float) -> None:
        if self.shown_count == 0 or self.rendered == (vergence, self.shown_count):
            return
        low, high = self.backend.vergence_limits
        if not low <= vergence <= high:
            self._warn("limits", f"the eyes' vergence {vergence:.2f} is outside what the "
                       f"renderer shows ({low}, {high}): rendering it clipped")
        self.backend.set_vergence(vergence)
        sensor = self.backend.camera.sensor
        self._encode({eye: self.backend.render(eye, sensor) for eye in ("left", "right")})
        self.rendered = (vergence, self.shown_count)

    def _encode(self, images: dict[str, np.ndarray]) -> None:
        """The messages sent until the next render (only their stamps change)."""
        self.messages = {eye: gray_message(self.ros, image, self.args.encoding, 0.0,
                                           f"{eye}_camera") for eye, image in images.items()}

    def _warn(self, key: str, message: str) -> None:
        if key not in self.warned:
            self.warned.add(key)
            print(f"vbench ros2 cameras: {message}", file=sys.stderr, flush=True)


def build_renderer(name: str, params: dict[str, Any], limit_deg: float) -> Backend:
    """The backend ``name``, showing the vergences the eye joints allow where it can."""
    try:
        return build_backend(name, {"vergence_min_deg": 0.0,
                                    "vergence_max_deg": 2.0 * limit_deg, **params})
    except ComponentError:
        return build_backend(name, params)


def warm_up(backend: Backend) -> None:
    """Render once, so that the first stimulus does not wait for a JIT compilation."""
    noise = np.random.default_rng(0).random((64, 64)).astype(np.float32)
    backend.set_stimulus(Texture("warm-up", noise), 1.0)
    for eye in ("left", "right"):
        backend.render(eye, backend.camera.sensor)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vbench_ros2.sim_cameras")
    parser.add_argument("--domain-id", type=int, required=True)
    parser.add_argument("--backend", default="planar")
    parser.add_argument("--backend-params", default="{}", help="JSON object")
    parser.add_argument("--fps", type=float, default=100.0)
    parser.add_argument("--encoding", choices=sorted(SIM_ENCODINGS), default="rgb8")
    parser.add_argument("--limit", type=float, default=30.0, help="the eye joints' limit, deg")
    parser.add_argument("--left-topic", default="/stereo/left/image_raw")
    parser.add_argument("--right-topic", default="/stereo/right/image_raw")
    parser.add_argument("--joint-states-topic", default="/joint_states")
    parser.add_argument("--left-joint", default="left_eye_pan_joint")
    parser.add_argument("--right-joint", default="right_eye_pan_joint")
    parser.add_argument("--stimulus-topic", default="/vbench/stimulus")
    args = parser.parse_args(argv)
    if args.backend == "ros2":
        parser.error("the simulated head cannot render its cameras with the ros2 backend "
                     "itself: pick a simulator (e.g. planar)")
    backend = build_renderer(args.backend, json.loads(args.backend_params), args.limit)
    warm_up(backend)
    ros = ros_env.load()
    context = ros_env.open_context(args.domain_id, localhost_only=True)
    cameras = CameraNode(ros, context, backend, args)
    try:
        ros_env.spin_until_signal(context, cameras.node)
    finally:
        backend.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
