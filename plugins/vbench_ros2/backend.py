"""The ``ros2`` backend: vergence control of a stereo head over ROS 2.

Each :meth:`Ros2Backend.set_vergence` splits the vergence onto the two eye pan joints
(version held), sends it through the ros2_control controller at a capped speed, waits
for a joint state with the joints there, then takes the first stereo pair whose two
stamps are after that reading and close together; the vergence it reports is the
joint states'. Safety as the ``icub`` backend's (:mod:`vbench.eye_safety`): limits,
step and speed caps, a watchdog on stale images and joint states (ComponentError naming
the topic, then no further motion), Ctrl-C holds the eyes where they are.
"""

from __future__ import annotations

import sys

import numpy as np

from vbench.api import CameraModel, ComponentError
from vbench.eye_safety import Watchdog, capped_target, overlap_limits
from vbench.robot_backend import RobotBackend, StimulusProvider
from vbench_robotkit.stimuli import FixedStimulus, OperatorStimulus
from vbench_ros2.cameras import pair_after
from vbench_ros2.exclusive import HeadLock
from vbench_ros2.eyes import EyeSplit
from vbench_ros2.head import Ros2Head
from vbench_ros2.link import HeadLink, JointReading
from vbench_ros2.params import Ros2Params
from vbench_ros2.providers import TopicStimulus


class Ros2Backend(RobotBackend[Ros2Params]):
    """A stereo head's eyes and cameras over ROS 2 (``vbench ros2 sim`` simulates one)."""

    def __init__(self, params: Ros2Params) -> None:
        super().__init__(params)
        p = params
        self.camera = CameraModel(p.width, p.height, p.focal_px, p.baseline_m)
        self.split = EyeSplit(p.pan_sign, p.version_deg)
        self._link: HeadLink | None = None
        self._lock: HeadLock | None = None
        self._stimulus: StimulusProvider | None = None
        self._watchdog = Watchdog("ros2", "eyes", self._hold)
        self._reached: JointReading | None = None
        try:
            self._link = link = HeadLink(p)
            self._lock = HeadLock(link.domain_id, link.command_topic)
            self.vergence_limits = overlap_limits(
                self.split.vergence_range(p.eye_min_deg, p.eye_max_deg),
                (p.vergence_min_deg, p.vergence_max_deg),
                f"eye joints {p.left_eye_joint}, {p.right_eye_joint}")
            self._discover(link)
            self.head = Ros2Head(link, p)
            start = self.head.reading(timeout_s=p.discovery_timeout_s)
            self._stimulus = self._open_stimulus(link)
            self._vergence = self._measured(start)
            self._watchdog.moving = True
            self._go(capped_target(self._vergence, self._vergence, p.max_step_deg,
                                   self.vergence_limits), start)  # version to where it is held
            self._watchdog.moving = False
        except BaseException:
            self.close()
            raise

    def _discover(self, link: HeadLink) -> None:
        """Wait for a publisher on each of the head's topics and a controller; one each."""
        p = self.params
        wanted = [p.left_image_topic, p.right_image_topic, p.joint_states_topic]

        def found() -> bool:
            return (all(link.publishers(topic) > 0 for topic in wanted)
                    and link.subscribers(link.command_topic) > 0)
        if not link.wait(found, p.discovery_timeout_s):
            missing = [f"no publisher on {topic}" for topic in wanted
                       if link.publishers(topic) == 0]
            if link.subscribers(link.command_topic) == 0:
                missing.append(f"no controller listens on {link.command_topic}")
            raise ComponentError(f"{'; '.join(missing)} after {p.discovery_timeout_s:.0f} s "
                                 f"({link.describe()}; is the head, or `vbench ros2 sim`, "
                                 f"running on that domain?)")
        link.require_one_publisher(wanted)

    def _open_stimulus(self, link: HeadLink) -> StimulusProvider:
        p = self.params
        if p.stimulus == "fixed":
            assert p.depth_m is not None  # checked by Ros2Params
            return FixedStimulus(p.depth_m)
        if p.stimulus == "operator":
            return OperatorStimulus(sys.stdin, sys.stderr)
        return TopicStimulus(link, p.stimulus_topic, p.timeout_s)

    def _measured(self, reading: JointReading) -> float:
        positions = reading.positions_deg
        return self.split.vergence(positions[self.params.left_eye_joint],
                                   positions[self.params.right_eye_joint])

    # --- the Backend contract --------------------------------------------------------

    def _before_show(self) -> None:
        """The head's topics have one publisher each still."""
        assert self._link is not None
        p = self.params
        self._link.require_one_publisher([p.left_image_topic, p.right_image_topic,
                                          p.joint_states_topic])

    def _move(self, target_deg: float) -> float:
        """To ``target_deg``; the stamp of the joint state that shows it reached."""
        self._reached = self._go(target_deg, self.head.reading())
        self._watchdog.moving = False
        return self._reached.stamp_s

    def _measured_vergence(self, after_s: float) -> float:
        assert self._reached is not None
        return self._measured(self._reached)

    def _go(self, vergence_deg: float, start: JointReading) -> JointReading:
        """Move to ``vergence_deg`` from ``start``; the reading that shows it reached."""
        p = self.params
        left, right = self.split.pans(vergence_deg)
        targets = {p.left_eye_joint: left, p.right_eye_joint: right}
        distance = max(abs(targets[name] - start.positions_deg[name]) for name in targets)
        self.head.move(targets, start)
        return self.head.wait_reached(targets, distance)

    def _take_pair(self) -> tuple[np.ndarray, np.ndarray]:
        assert self._link is not None
        p = self.params
        return pair_after(self._link, self._frames_after, p.stamp_tolerance_s, p.timeout_s,
                          p.width, p.height)

    # --- watchdog and shutdown -------------------------------------------------------

    def _hold(self) -> None:
        """The eyes held where they are (no new target)."""
        if self._link is not None:
            self.head.hold()

    def _release(self) -> None:
        """Leave the ROS graph; release the head's lock."""
        if self._link is not None:
            self._link.close()
            self._link = None
        if self._lock is not None:
            self._lock.release()
            self._lock = None
