"""The eye joints through ros2_control: commands at a capped speed, joint states watched.

``forward``: std_msgs/Float64MultiArray of every controller joint's position (rad, in
the controller's order) to a forward_command_controller, which passes them straight
to the hardware: the speed cap is kept here, by intermediate commands at
``command_rate_hz``. ``trajectory``: one trajectory_msgs/JointTrajectory point reached
at ``time_from_start`` = distance / speed. Every failure is a ComponentError naming the
topic; stopping holds the joints where they are.
"""

from __future__ import annotations

import math
import time

from vbench.api import ComponentError
from vbench.eye_safety import motion_timeout_s
from vbench_ros2.link import HeadLink, JointReading
from vbench_ros2.params import Ros2Params


class Ros2Head:
    """Moves the controller's joints; knows their latest reading."""

    def __init__(self, link: HeadLink, params: Ros2Params) -> None:
        self.link, self.params = link, params
        self.joints = params.joints()
        self.sent_s = 0.0  # system time of the last command
        self.commanded: dict[str, float] | None = None

    # --- readings -----------------------------------------------------------------------

    def reading(self, newer_than_s: float = -math.inf, timeout_s: float | None = None
                ) -> JointReading:
        """A joint state stamped after ``newer_than_s`` holding every joint, or ComponentError."""
        p = self.params
        wait_s = p.timeout_s if timeout_s is None else timeout_s

        def fresh() -> bool:
            joints = self.link.joints
            return joints is not None and joints.stamp_s > newer_than_s
        if not self.link.wait(fresh, wait_s):
            raise ComponentError(self._stale(wait_s))
        reading = self.link.joints
        assert reading is not None
        missing = [name for name in self.joints if name not in reading.positions_deg]
        if missing:
            raise ComponentError(f"joint states {p.joint_states_topic} have no joint "
                                 f"{', '.join(missing)} (they name "
                                 f"{', '.join(sorted(reading.positions_deg)) or 'none'})")
        return reading

    def _stale(self, waited_s: float) -> str:
        topic, joints = self.params.joint_states_topic, self.link.joints
        if joints is None:
            return f"joint states {topic}: none came in {waited_s:.2f} s"
        age = time.monotonic() - joints.received_s
        return (f"joint states {topic} are stale: none newer for {waited_s:.2f} s (the last "
                f"one came {age:.2f} s ago)")

    # --- commands -------------------------------------------------------------------------

    def move(self, targets_deg: dict[str, float], start: JointReading) -> None:
        """Command the joints to ``targets_deg`` (the others held as in ``start``)."""
        p = self.params
        goal = {name: targets_deg.get(name, start.positions_deg[name]) for name in self.joints}
        origin = self.commanded or {name: start.positions_deg[name] for name in self.joints}
        distance = max(abs(goal[name] - origin[name]) for name in self.joints)
        if p.command == "trajectory":
            self._send_trajectory(goal, distance / p.speed_deg_s)
        else:
            steps = max(1, math.ceil(distance / (p.speed_deg_s / p.command_rate_hz)))
            period = 1.0 / p.command_rate_hz
            for index in range(1, steps + 1):
                share = index / steps
                self._send_positions({name: origin[name] + (goal[name] - origin[name]) * share
                                      for name in self.joints})
                if index < steps:
                    time.sleep(period)
                    self._check_streaming()
        self.commanded = goal

    def _check_streaming(self) -> None:
        joints = self.link.joints
        if joints is None or time.monotonic() - joints.received_s > self.params.timeout_s:
            raise ComponentError(self._stale(self.params.timeout_s))

    def _send_positions(self, positions_deg: dict[str, float]) -> None:
        message = self.link.ros.Float64MultiArray()
        message.data = [math.radians(positions_deg[name]) for name in self.joints]
        self.link.commands.publish(message)
        self.sent_s = time.time()

    def _send_trajectory(self, positions_deg: dict[str, float] | None, duration_s: float) -> None:
        ros = self.link.ros
        message = ros.JointTrajectory()
        message.joint_names = list(self.joints)
        if positions_deg is not None:
            point = ros.JointTrajectoryPoint()
            point.positions = [math.radians(positions_deg[name]) for name in self.joints]
            nanoseconds = math.ceil(duration_s * 1e9)
            point.time_from_start.sec, point.time_from_start.nanosec = divmod(
                nanoseconds, 1_000_000_000)
            message.points = [point]
        self.link.commands.publish(message)
        self.sent_s = time.time()

    def wait_reached(self, targets_deg: dict[str, float], distance_deg: float) -> JointReading:
        """The first joint state after the last command with the targets reached."""
        p = self.params
        timeout_s = motion_timeout_s(distance_deg, p.speed_deg_s, p.timeout_s)
        deadline = time.monotonic() + timeout_s
        after = self.sent_s
        while True:
            reading = self.reading(after)
            off = max(abs(reading.positions_deg[name] - target)
                      for name, target in targets_deg.items())
            if off <= p.position_tolerance_deg:
                return reading
            if time.monotonic() > deadline:
                raise ComponentError(f"joints {', '.join(targets_deg)} still {off:.3f} deg "
                                     f"from their targets {timeout_s:.2f} s after the command "
                                     f"(joint states {p.joint_states_topic}, commands "
                                     f"{self.link.command_topic})")
            after = reading.stamp_s

    def hold(self) -> None:
        """Stop where the joints are: their last reading commanded (forward), or an empty
        trajectory (a joint_trajectory_controller holds its position)."""
        if self.params.command == "trajectory":
            self._send_trajectory(None, 0.0)
        elif self.link.joints is not None:
            positions = self.link.joints.positions_deg
            if all(name in positions for name in self.joints):
                self._send_positions({name: positions[name] for name in self.joints})
        self.commanded = None
        self.link.flush_commands()
