"""Safety of the commands sent to a robot's eyes, shared by the robot backends (icub, ros2).

A backend asks for a vergence; what it sends is capped to one step from where the eyes
are, then to the limits both the robot and vbench allow (the limits win: a robot may
start out of range). Non-finite requests keep the eyes where they are.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from typing import NoReturn

import numpy as np

from vbench.errors import ComponentError
from vbench.geometry import Box


def overlap_limits(robot: tuple[float, float], vbench_range: tuple[float, float],
                   who: str) -> tuple[float, float]:
    """The range both the robot's ``robot`` and vbench's ``vbench_range`` allow (deg).

    ComponentError naming ``who`` (e.g. the head's port) when they do not overlap.
    """
    low, high = robot
    safe = (max(low, vbench_range[0]), min(high, vbench_range[1]))
    if not safe[0] < safe[1]:
        raise ComponentError(f"{who}: its vergence limits ({low}, {high}) and vbench's "
                             f"({vbench_range[0]}, {vbench_range[1]}) do not overlap")
    return safe


def capped_target(wanted_deg: float, current_deg: float, max_step_deg: float,
                  limits: tuple[float, float]) -> float:
    """The vergence to command: ``wanted_deg`` at most ``max_step_deg`` away, within limits."""
    wanted = float(wanted_deg) if math.isfinite(wanted_deg) else current_deg
    step = min(max(wanted, current_deg - max_step_deg), current_deg + max_step_deg)
    return min(max(step, limits[0]), limits[1])


def motion_timeout_s(distance_deg: float, speed_deg_s: float, timeout_s: float) -> float:
    """How long a motion of ``distance_deg`` at ``speed_deg_s`` may take: 1.5x, + the watchdog."""
    return distance_deg / speed_deg_s * 1.5 + timeout_s


def crop_frame(image: np.ndarray, box: Box, sensor: Box) -> np.ndarray:
    """The ``box`` of a camera frame covering ``sensor``; zeros where it reaches past it."""
    if sensor.contains(box):
        return np.ascontiguousarray(image[box.y0:box.y1, box.x0:box.x1])
    out = np.zeros(box.shape, dtype=np.float32)
    x0, y0 = max(box.x0, 0), max(box.y0, 0)
    x1, y1 = min(box.x1, sensor.width), min(box.y1, sensor.height)
    if x1 > x0 and y1 > y0:
        out[y0 - box.y0:y1 - box.y0, x0 - box.x0:x1 - box.x0] = image[y0:y1, x0:x1]
    return out


class Watchdog:
    """A robot backend's stop: after one failure no further motion, and a motion under way
    is stopped (``stop_motion``, which must not move the eyes anywhere new)."""

    def __init__(self, backend: str, joint: str, stop_motion: Callable[[], None]) -> None:
        self.backend, self.joint, self._stop_motion = backend, joint, stop_motion
        self.failure: str | None = None
        self.moving = False  # a command was sent and its motion not seen done

    def fail(self, message: str) -> NoReturn:
        """Stop for good: halt, then ComponentError saying so."""
        self.failure = message
        self.halt()
        raise ComponentError(f"{self.backend}: {message}; the backend stopped (no further "
                             f"motion)")

    def halt(self) -> None:
        """Stop a motion under way where it is; never raises."""
        if self.moving:
            self.moving = False
            try:
                self._stop_motion()
            except Exception as exc:  # the link may be gone
                print(f"{self.backend}: could not stop the {self.joint} ({exc})",
                      file=sys.stderr, flush=True)

    def check_alive(self) -> None:
        if self.failure is not None:
            raise ComponentError(f"{self.backend}: stopped earlier ({self.failure}); no "
                                 f"further motion")
