"""Parameters of the ``ros2`` backend."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from vbench.api import Params
from vbench_ros2.ros_env import DOMAIN_ID_MAX

#: The controllers' topics by command mode (ros2_control's names under the controller's).
COMMAND_TOPICS = {"forward": "/eye_position_controller/commands",
                  "trajectory": "/eye_trajectory_controller/joint_trajectory"}


class Ros2Params(Params):
    """Where the head's topics are, how its eyes are commanded, and the safety limits."""

    domain_id: int | None = Field(None, ge=0, le=DOMAIN_ID_MAX,
                                  description="ROS domain id (default $ROS_DOMAIN_ID, else 0)")
    localhost_only: bool = Field(False, description="discover peers on this machine only "
                                                    "(vbench ros2 sim: true)")
    left_image_topic: str = Field("/stereo/left/image_raw",
                                  description="left camera, sensor_msgs/Image")
    right_image_topic: str = Field("/stereo/right/image_raw",
                                   description="right camera, sensor_msgs/Image")
    joint_states_topic: str = Field("/joint_states", description="sensor_msgs/JointState")
    qos: Literal["sensor_data", "reliable", "system_default"] = Field(
        "sensor_data", description="QoS of the image and joint state subscriptions")
    command: Literal["forward", "trajectory"] = Field(
        "forward", description="std_msgs/Float64MultiArray to a forward_command_controller, "
        "or trajectory_msgs/JointTrajectory to a joint_trajectory_controller")
    command_topic: str = Field("", description="the controller's command topic (default "
                               "/eye_position_controller/commands, or "
                               "/eye_trajectory_controller/joint_trajectory)")
    left_eye_joint: str = Field("left_eye_pan_joint", description="the left eye's pan joint")
    right_eye_joint: str = Field("right_eye_pan_joint", description="the right eye's pan joint")
    controller_joints: list[str] = Field(
        default_factory=list, description="the controller's joints in its order (default: "
        "left and right eye); the others are held where they are at the start")
    pan_sign: Literal[1, -1] = Field(1, description="1: a positive pan turns an eye to its "
                                     "left (REP 103, z up); -1: to its right")
    version_deg: float = Field(0.0, ge=-45.0, le=45.0, description="version held, deg")
    eye_min_deg: float = Field(-30.0, ge=-90.0, le=90.0,
                               description="lowest pan position of either eye joint, deg")
    eye_max_deg: float = Field(30.0, ge=-90.0, le=90.0,
                               description="highest pan position of either eye joint, deg")
    vergence_min_deg: float = Field(0.0, ge=0.0, le=90.0,
                                    description="lowest vergence commanded (with the joints')")
    vergence_max_deg: float = Field(20.0, ge=0.0, le=90.0,
                                    description="highest vergence commanded (with the joints')")
    speed_deg_s: float = Field(50.0, gt=0, le=500.0,
                               description="highest speed of each eye joint, deg/s")
    max_step_deg: float = Field(20.0, gt=0, description="largest vergence change of one command")
    command_rate_hz: float = Field(200.0, ge=10.0, le=1000.0,
                                   description="forward: rate of the intermediate commands "
                                   "that keep the speed under speed_deg_s")
    position_tolerance_deg: float = Field(0.01, gt=0, le=2.0,
                                          description="a joint this close to its target is "
                                          "there (motion done)")
    settle_s: float = Field(0.0, ge=0.0, le=10.0, description="extra wait after the motion, s")
    stamp_tolerance_s: float = Field(0.005, ge=0.0, le=1.0,
                                     description="largest gap between a stereo pair's stamps, s")
    timeout_s: float = Field(2.0, gt=0, le=60.0,
                             description="watchdog: images or joint states this stale (or a "
                                         "motion this much longer than expected) stop the "
                                         "run, s")
    discovery_timeout_s: float = Field(10.0, gt=0, le=120.0,
                                       description="at the start: how long to wait for the "
                                       "head's topics to be discovered, s")
    stimulus: Literal["topic", "fixed", "operator"] = Field(
        "topic", description="who shows the stimulus: vbench ros2 sim's stimulus topics, a "
        "fixed scene at depth_m, or an operator asked on the terminal")
    stimulus_topic: str = Field("/vbench/stimulus",
                                description="the sim's stimulus topics (NAME/request, "
                                            "NAME/shown)")
    depth_m: float | None = Field(None, gt=0, le=100.0,
                                  description="stimulus = 'fixed': the scene's measured depth, m")
    width: int = Field(320, ge=16, le=4096, description="camera image width, px")
    height: int = Field(240, ge=16, le=4096, description="camera image height, px")
    focal_px: float = Field(257.0, gt=0, description="camera focal length, px")
    baseline_m: float = Field(0.068, gt=0, le=1.0, description="interocular distance, m")

    @model_validator(mode="after")
    def _check(self) -> Ros2Params:
        if self.vergence_min_deg >= self.vergence_max_deg:
            raise ValueError("vergence_min_deg must be below vergence_max_deg")
        if self.eye_min_deg >= self.eye_max_deg:
            raise ValueError("eye_min_deg must be below eye_max_deg")
        if self.left_eye_joint == self.right_eye_joint:
            raise ValueError("left_eye_joint and right_eye_joint must differ")
        if (self.stimulus == "fixed") != (self.depth_m is not None):
            raise ValueError("depth_m is the fixed scene's depth: set it exactly when "
                             "stimulus = 'fixed'")
        joints = self.joints()
        if len(set(joints)) != len(joints):
            raise ValueError(f"controller_joints names a joint twice: {joints}")
        if not {self.left_eye_joint, self.right_eye_joint} <= set(joints):
            raise ValueError("controller_joints must hold left_eye_joint and right_eye_joint")
        return self

    def joints(self) -> list[str]:
        """The controller's joints in its order."""
        return list(self.controller_joints) or [self.left_eye_joint, self.right_eye_joint]

    def topic_of_commands(self) -> str:
        return self.command_topic or COMMAND_TOPICS[self.command]
