"""The ``icub`` backend: vergence control of an iCub (real or simulated) over YARP.

Each :meth:`IcubBackend.set_vergence` commands the vergence joint, waits until the
motion is done (or a settle time), then takes the first stereo pair whose timestamps
are both after that moment and close to each other; the vergence it reports is the
encoder's. Safety: commands stay within the robot's limits and vbench's range, one
step and the speed are capped, and a watchdog stops the run (ComponentError naming the
port; no further motion) when the head or a camera falls silent.
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from typing import Any

import numpy as np

from vbench.api import CameraModel, ComponentError
from vbench.eye_safety import Watchdog, motion_timeout_s, overlap_limits
from vbench.robot_backend import RobotBackend, ShownStimulus, StimulusProvider
from vbench_icub import yarp_env
from vbench_icub.cameras_client import StereoCameras
from vbench_icub.head import Head
from vbench_icub.network import name_server_answers, require_name_server
from vbench_icub.params import IcubParams
from vbench_icub.providers import PortStimulus
from vbench_robotkit.stimuli import FixedStimulus, OperatorStimulus

_instances = itertools.count()  # local port names stay unique within a process


class IcubBackend(RobotBackend[IcubParams]):
    """An iCub's head and eyes over YARP (``vbench icub sim`` simulates one)."""

    def __init__(self, params: IcubParams) -> None:
        super().__init__(params)
        p = params
        self.camera = CameraModel(p.width, p.height, p.focal_px, p.baseline_m)
        self._yarp: Any = yarp_env.import_yarp()
        self._yarp.Network.init()
        self._head: Head | None = None
        self._cameras: StereoCameras | None = None
        self._stimulus: StimulusProvider | None = None
        self._watchdog = Watchdog("icub", "vergence joint", self._stop_vergence)
        self._server_checked = time.monotonic()
        #: this client's ports are named under it
        self.local_prefix = local = f"{p.local_prefix.rstrip('/')}/{os.getpid()}-{next(_instances)}"
        try:
            require_name_server(self._yarp, p.timeout_s)
            self._head = Head(self._yarp, p.port("head"), f"{local}/head", p.carrier,
                              p.timeout_s)
            self.vergence_limits = self._safe_limits(self._head)
            self._prepare_head(self._head)
            self._cameras = StereoCameras(
                self._yarp, {"left": p.port("left"), "right": p.port("right")}, local,
                p.carrier, p.width, p.height)
            self._stimulus = self._open_stimulus(f"{local}/stimulus:o")
            self._server_checked = time.monotonic()
            self._vergence = self._head.encoder(p.vergence_joint)[0]
        except BaseException:
            self.close()
            raise

    # --- set-up --------------------------------------------------------------------

    def _safe_limits(self, head: Head) -> tuple[float, float]:
        p = self.params
        return overlap_limits(head.limits(p.vergence_joint),
                              (p.vergence_min_deg, p.vergence_max_deg), f"head {head.port}")

    def _prepare_head(self, head: Head) -> None:
        """Eye joints at a capped speed; version and tilt moved to where they are held."""
        p = self.params
        for joint in (p.vergence_joint, p.version_joint, p.tilt_joint):
            limit = head.speed_limit(joint)
            head.set_speed(joint, min(p.speed_deg_s, limit) if limit > 0 else p.speed_deg_s)
        for joint, wanted in ((p.version_joint, p.version_deg), (p.tilt_joint, p.tilt_deg)):
            low, high = head.limits(joint)
            if not low <= wanted <= high:
                raise ComponentError(f"head {head.port}: joint {joint} cannot hold {wanted} "
                                     f"deg (limits {low}, {high})")
            start = head.encoder(joint)[0]
            head.move(joint, wanted)
            head.wait_motion_done(joint, self._motion_timeout(abs(wanted - start)))

    def _open_stimulus(self, local: str) -> StimulusProvider:
        p = self.params
        if p.stimulus == "fixed":
            assert p.depth_m is not None  # checked by IcubParams
            return FixedStimulus(p.depth_m)
        if p.stimulus == "operator":
            return OperatorStimulus(sys.stdin, sys.stderr)
        return PortStimulus(self._yarp, p.stimulus_port, local, p.timeout_s)

    def _motion_timeout(self, distance_deg: float) -> float:
        return motion_timeout_s(distance_deg, self.params.speed_deg_s, self.params.timeout_s)

    # --- the Backend contract --------------------------------------------------------

    def _before_show(self) -> None:
        self._check_name_server()

    def _shown_since(self, shown: ShownStimulus) -> float:
        """Now, on YARP's clock (the cameras' stamps'): the port has shown it by then."""
        return float(self._yarp.now())

    def _check_name_server(self) -> None:
        """The name server still answers (asked at most every ``name_server_check_s``).

        Connections made stay up without it, but nothing could reconnect (a restarted
        head, a camera): the run stops while it is safe to."""
        p = self.params
        if time.monotonic() - self._server_checked < p.name_server_check_s:
            return
        if not name_server_answers(self._yarp, p.timeout_s):
            raise ComponentError(f"the YARP name server does not answer any more (was "
                                 f"yarpserver stopped?) ({self._server_describe()})")
        self._server_checked = time.monotonic()

    def _server_describe(self) -> str:
        contact = self._yarp.Network.getNameServerContact()
        return f"{contact.getHost()}:{contact.getPort()}"

    def _move(self, target_deg: float) -> float:
        assert self._head is not None
        p = self.params
        self._head.move(p.vergence_joint, target_deg)
        if p.wait != "motion_done":
            return float(self._yarp.now())
        done = self._head.wait_motion_done(
            p.vergence_joint, self._motion_timeout(abs(target_deg - self._vergence)))
        self._watchdog.moving = False
        return done

    def _measured_vergence(self, after_s: float) -> float:
        """The encoder's reading after ``after_s`` (by then one is in: the pair is)."""
        assert self._head is not None
        p = self.params
        return self._head.wait_encoder_after(p.vergence_joint, after_s, p.timeout_s)

    def _take_pair(self) -> tuple[np.ndarray, np.ndarray]:
        assert self._cameras is not None
        p = self.params
        return self._cameras.pair_after(self._frames_after, p.stamp_tolerance_s, p.timeout_s)

    # --- watchdog and shutdown -------------------------------------------------------

    def _stop_vergence(self) -> None:
        """The board's stop (not a new target): the joint stays where it is."""
        if self._head is not None:
            self._head.stop(self.params.vergence_joint)

    def _release(self) -> None:
        """Close the cameras' ports, the control board and YARP's network."""
        if self._cameras is not None:
            self._cameras.close()
            self._cameras = None
        if self._head is not None:
            self._head.close()
            self._head = None
        if self._yarp is not None:
            self._yarp.Network.fini()
            self._yarp = None
