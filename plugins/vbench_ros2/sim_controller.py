"""The simulated head's joints: a controller that behaves like forward_command_controller.

Run by ``vbench ros2 sim`` as ``python -m vbench_ros2.sim_controller``. It takes
std_msgs/Float64MultiArray position commands (rad, in the order of its joints) on the
forward topic and trajectory_msgs/JointTrajectory on the trajectory topic (the last
point's positions, reached at its time_from_start; an empty trajectory holds), moves
each joint toward its target at no more than the speed limit, clips targets to the
joint limits, and publishes sensor_msgs/JointState (stamped, system clock) every
``1 / rate`` s. A command of the wrong length is ignored with a warning, as
ros2_control does.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from typing import Any

from vbench_ros2 import ros_env


class JointController:
    """Positions, targets and speeds of the head's joints (rad, rad/s)."""

    def __init__(self, names: list[str], speed_rad_s: float, limit_rad: float) -> None:
        self.names = names
        self.positions = [0.0] * len(names)
        self.targets = [0.0] * len(names)
        self.speeds = [speed_rad_s] * len(names)
        self.speed_limit, self.limit = speed_rad_s, limit_rad

    def command(self, targets: Sequence[float], speeds: Sequence[float] | None = None) -> None:
        self.targets = [min(max(float(value), -self.limit), self.limit) for value in targets]
        self.speeds = ([self.speed_limit] * len(self.names) if speeds is None else
                       [min(speed, self.speed_limit) if self.speed_limit > 0 else speed
                        for speed in speeds])

    def hold(self) -> None:
        self.targets = list(self.positions)

    def advance(self, dt_s: float) -> None:
        for index, (position, target) in enumerate(zip(self.positions, self.targets,
                                                       strict=True)):
            speed = self.speeds[index]
            reach = math.inf if speed <= 0 else speed * dt_s
            gap = target - position
            self.positions[index] = target if abs(gap) <= reach else \
                position + math.copysign(reach, gap)


class ControllerNode:
    def __init__(self, ros: ros_env.Ros, context: Any, args: argparse.Namespace) -> None:
        self.ros = ros
        self.joints = JointController(args.joints.split(","), math.radians(args.speed),
                                      math.radians(args.limit))
        self.node = ros.node.Node("vbench_sim_controller", context=context)
        self.state = self.node.create_publisher(ros.JointState, args.joint_states_topic, 10)
        self.node.create_subscription(ros.Float64MultiArray, args.forward_topic,
                                      self._on_forward, 10)
        self.node.create_subscription(ros.JointTrajectory, args.trajectory_topic,
                                      self._on_trajectory, 10)
        self._last = time.monotonic()
        self.node.create_timer(1.0 / args.rate, self._tick)

    def _on_forward(self, message: Any) -> None:
        values = list(message.data)
        if len(values) != len(self.joints.names):
            self.node.get_logger().warning(f"a command of {len(values)} values for "
                                           f"{len(self.joints.names)} joints: ignored")
            return
        self.joints.command(values)

    def _on_trajectory(self, message: Any) -> None:
        if not message.points:
            self.joints.hold()
            return
        point = message.points[-1]
        order = {str(name): index for index, name in enumerate(message.joint_names)}
        if set(order) != set(self.joints.names):
            self.node.get_logger().warning(f"a trajectory for joints {sorted(order)}: ignored")
            return
        duration = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9
        targets = [float(point.positions[order[name]]) for name in self.joints.names]
        speeds = [abs(target - position) / duration if duration > 0 else math.inf
                  for target, position in zip(targets, self.joints.positions, strict=True)]
        self.joints.command(targets, speeds)

    def _tick(self) -> None:
        now = time.monotonic()
        self.joints.advance(now - self._last)
        self._last = now
        message = self.ros.JointState()
        ros_env.set_stamp(message.header, time.time())
        message.name = list(self.joints.names)
        message.position = list(self.joints.positions)
        self.state.publish(message)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vbench_ros2.sim_controller")
    parser.add_argument("--domain-id", type=int, required=True)
    parser.add_argument("--joints", default="left_eye_pan_joint,right_eye_pan_joint")
    parser.add_argument("--speed", type=float, default=100.0, help="deg/s; 0: jumps")
    parser.add_argument("--limit", type=float, default=30.0, help="|position| limit, deg")
    parser.add_argument("--rate", type=float, default=500.0, help="joint states per second")
    parser.add_argument("--joint-states-topic", default="/joint_states")
    parser.add_argument("--forward-topic", default="/eye_position_controller/commands")
    parser.add_argument("--trajectory-topic",
                        default="/eye_trajectory_controller/joint_trajectory")
    args = parser.parse_args(argv)
    ros = ros_env.load()
    context = ros_env.open_context(args.domain_id, localhost_only=True)
    controller = ControllerNode(ros, context, args)
    ros_env.spin_until_signal(context, controller.node)
    return 0


if __name__ == "__main__":
    sys.exit(main())
