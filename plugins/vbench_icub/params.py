"""Parameters of the ``icub`` backend."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from vbench.api import Params


class IcubParams(Params):
    """Where the robot's ports are, its cameras, and the safety limits of every move."""

    robot: str = Field("/icubSim", description="port prefix of the robot (/icub: the real one)")
    head_port: str = Field("", description="the head's control board (default ROBOT/head)")
    left_port: str = Field("", description="left camera port (default ROBOT/cam/left)")
    right_port: str = Field("", description="right camera port (default ROBOT/cam/right)")
    stimulus: Literal["port", "fixed", "operator"] = Field(
        "port", description="who shows the stimulus: the RPC port stimulus_port (the sim), a "
        "fixed scene at depth_m (the protocol's textures and depths are ignored), or an "
        "operator asked on the terminal to place each stimulus (run with --jobs 1)")
    stimulus_port: str = Field("/vbench/stimulus:i",
                               description="RPC port that shows a texture at a depth")
    depth_m: float | None = Field(None, gt=0, le=100.0,
                                  description="stimulus = 'fixed': the scene's measured depth, m")
    name_server_check_s: float = Field(
        1.0, ge=0.0, le=60.0, description="watchdog: ask the name server at most this often "
        "whether it still answers (at a new stimulus; 0: at every one)")
    local_prefix: str = Field("/vbench/icub",
                              description="prefix of this client's ports (the pid is added)")
    carrier: str = Field("tcp", description="YARP carrier of the head and camera connections")
    width: int = Field(320, ge=16, le=4096, description="camera image width, px")
    height: int = Field(240, ge=16, le=4096, description="camera image height, px")
    focal_px: float = Field(257.0, gt=0, description="camera focal length, px")
    baseline_m: float = Field(0.068, gt=0, le=1.0, description="interocular distance, m")
    vergence_joint: int = Field(5, ge=0, description="the head's vergence joint")
    version_joint: int = Field(4, ge=0, description="the head's version joint (held)")
    tilt_joint: int = Field(3, ge=0, description="the head's eye tilt joint (held)")
    version_deg: float = Field(0.0, description="version held during a run, deg")
    tilt_deg: float = Field(0.0, description="eye tilt held during a run, deg")
    vergence_min_deg: float = Field(0.0, ge=0.0, le=90.0,
                                    description="lowest vergence commanded (with the robot's)")
    vergence_max_deg: float = Field(20.0, ge=0.0, le=90.0,
                                    description="highest vergence commanded (with the robot's)")
    speed_deg_s: float = Field(50.0, gt=0, le=500.0,
                               description="reference speed of the eye joints, deg/s (at most "
                                           "the robot's speed limit)")
    max_step_deg: float = Field(20.0, gt=0, description="largest vergence change of one command")
    wait: Literal["motion_done", "settle"] = Field(
        "motion_done", description="after a command: poll the board until the motion is done, "
        "or sleep settle_s")
    settle_s: float = Field(0.0, ge=0.0, le=10.0,
                            description="extra wait after the motion (the whole wait in settle "
                                        "mode), s")
    stamp_tolerance_s: float = Field(0.005, ge=0.0, le=1.0,
                                     description="largest gap between a stereo pair's stamps, s")
    timeout_s: float = Field(2.0, gt=0, le=60.0,
                             description="watchdog: a camera or the head silent this long (or "
                                         "a motion this much longer than expected) stops the "
                                         "run, s")

    @model_validator(mode="after")
    def _check(self) -> IcubParams:
        if self.vergence_min_deg >= self.vergence_max_deg:
            raise ValueError("vergence_min_deg must be below vergence_max_deg")
        if (self.stimulus == "fixed") != (self.depth_m is not None):
            raise ValueError("depth_m is the fixed scene's depth: set it exactly when "
                             "stimulus = 'fixed'")
        joints = {self.vergence_joint, self.version_joint, self.tilt_joint}
        if len(joints) != 3:
            raise ValueError("vergence_joint, version_joint and tilt_joint must differ")
        return self

    def port(self, which: Literal["head", "left", "right"]) -> str:
        """The robot's port of ``which`` (the parameter, or its default under ``robot``)."""
        robot = self.robot.rstrip("/")
        explicit = {"head": self.head_port, "left": self.left_port, "right": self.right_port}
        default = {"head": f"{robot}/head", "left": f"{robot}/cam/left",
                   "right": f"{robot}/cam/right"}
        return explicit[which] or default[which]
