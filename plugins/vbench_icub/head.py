"""A client of an iCub head's control board (``remote_controlboard``), failing loudly.

Every failure is a :class:`ComponentError` naming the head's port. A board that hangs
would block a call forever (remote_controlboard's RPC has no timeout): calls to the
board run in a worker thread and are given up after ``timeout_s``.
"""

from __future__ import annotations

import concurrent.futures
import time
from collections.abc import Callable
from typing import Any, TypeVar

from vbench.api import ComponentError

POLL_S = 0.001
T = TypeVar("T")


class Head:
    """Position control, encoders and limits of the control board at ``remote``."""

    def __init__(self, yarp: Any, remote: str, local: str, carrier: str = "tcp",
                 timeout_s: float = 2.0) -> None:
        self._yarp, self.port, self.timeout_s = yarp, remote, timeout_s
        options = yarp.Property()
        options.put("device", "remote_controlboard")
        options.put("remote", remote)
        options.put("local", local)
        options.put("carrier", carrier)
        self._driver = yarp.PolyDriver(options)
        if not self._driver.isValid():
            raise ComponentError(f"head {remote}: cannot open remote_controlboard (is the "
                                 f"robot's yarpdev running? `yarp name list` shows its ports)")
        self._position = self._driver.viewIPositionControl()
        self._encoders = self._driver.viewIEncodersTimed()
        self._limits = self._driver.viewIControlLimits()
        self._axis_info = self._driver.viewIAxisInfo()
        self.axes = int(self._position.getAxes())
        self._value, self._stamp = yarp.DVector(1), yarp.DVector(1)
        self._worker = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="head")
        self._stuck = False

    def _call(self, what: str, function: Callable[..., T], *args: Any) -> T:
        """``function(*args)`` on the board, or ComponentError after ``timeout_s``."""
        if self._stuck:
            raise ComponentError(f"head {self.port}: stopped answering earlier")
        future = self._worker.submit(function, *args)
        try:
            return future.result(self.timeout_s)
        except concurrent.futures.TimeoutError:
            self._stuck = True
            raise ComponentError(f"head {self.port}: does not answer ({what} took more than "
                                 f"{self.timeout_s:.2f} s)") from None

    def _joint(self, joint: int) -> None:
        if not 0 <= joint < self.axes:
            raise ComponentError(f"head {self.port} has {self.axes} joints, no joint {joint}")

    def axis_name(self, joint: int) -> str:
        self._joint(joint)
        return str(self._call("getAxisName", self._axis_info.getAxisName, joint))

    def limits(self, joint: int) -> tuple[float, float]:
        """The joint's position limits (deg)."""
        self._joint(joint)
        low, high = self._yarp.DVector(1), self._yarp.DVector(1)
        if not self._call("getLimits", self._limits.getLimits, joint, low, high):
            raise ComponentError(f"head {self.port}: cannot read the limits of joint {joint}")
        return float(low[0]), float(high[0])

    def speed_limit(self, joint: int) -> float:
        """The joint's highest speed (deg/s), or 0 when the board gives none."""
        low, high = self._yarp.DVector(1), self._yarp.DVector(1)
        if not self._call("getVelLimits", self._limits.getVelLimits, joint, low, high):
            return 0.0
        return float(high[0])

    def set_speed(self, joint: int, speed_deg_s: float) -> None:
        if not self._call("setRefSpeed", self._position.setRefSpeed, joint, float(speed_deg_s)):
            raise ComponentError(f"head {self.port}: refused the speed {speed_deg_s} of "
                                 f"joint {joint}")

    def move(self, joint: int, target_deg: float) -> None:
        if not self._call("positionMove", self._position.positionMove, joint,
                          float(target_deg)):
            raise ComponentError(f"head {self.port}: does not answer a move of joint {joint}")

    def stop(self, joint: int) -> None:
        """Stop the joint where it is (the board's stop: no new target is sent)."""
        if not self._call("stop", self._position.stop, joint):
            raise ComponentError(f"head {self.port}: refused to stop joint {joint}")

    def target(self, joint: int) -> float:
        """The joint's position reference (deg): where the board moves it to."""
        value = self._yarp.DVector(1)
        if not self._call("getTargetPosition", self._position.getTargetPosition, joint,
                          value):
            raise ComponentError(f"head {self.port}: cannot read the target of joint {joint}")
        return float(value[0])

    def encoder(self, joint: int) -> tuple[float, float]:
        """The joint's position (deg) and its timestamp (s, the board's clock).

        Waits up to ``timeout_s`` for a reading (the state stream starts after opening).
        """
        deadline = time.monotonic() + self.timeout_s
        while not self._encoders.getEncoderTimed(joint, self._value, self._stamp):
            if time.monotonic() > deadline:
                raise ComponentError(f"head {self.port}: no encoder reading for "
                                     f"{self.timeout_s:.2f} s (its state stream stopped)")
            time.sleep(POLL_S)
        return float(self._value[0]), float(self._stamp[0])

    def wait_motion_done(self, joint: int, timeout_s: float) -> float:
        """Poll until the joint's motion is done; return when that was seen (YARP clock)."""
        deadline = time.monotonic() + timeout_s
        while True:
            if self._call("isMotionDone", self._position.isMotionDone, joint):
                return float(self._yarp.now())
            if time.monotonic() > deadline:
                self.encoder(joint)  # a head that stopped streaming says so first
                raise ComponentError(f"head {self.port}: joint {joint} still moving after "
                                     f"{timeout_s:.2f} s (or the board does not answer)")
            time.sleep(POLL_S)

    def wait_encoder_after(self, joint: int, after_s: float, timeout_s: float) -> float:
        """The joint's position from a reading stamped after ``after_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            value, stamp = self.encoder(joint)
            if stamp > after_s:
                return value
            if time.monotonic() > deadline:
                raise ComponentError(f"head {self.port}: no encoder reading newer than "
                                     f"{timeout_s:.2f} s ago (its state stream is stale)")
            time.sleep(POLL_S)

    def close(self) -> None:
        """Close the board's ports (left to the process's end if a call hangs)."""
        if self._driver is not None:
            if not self._stuck:
                self._driver.close()
            self._driver = None
            self._worker.shutdown(wait=not self._stuck)
