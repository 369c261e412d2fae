"""What the robot backends (icub, ros2) share: the last stereo pair, cropped, and the stop.

A subclass sets ``_watchdog`` (:class:`vbench.eye_safety.Watchdog`), keeps
``_vergence`` (the measured one) and ``_shown`` (what the stimulus provider says is
shown), and takes a pair with :meth:`_take_pair`; ``render`` crops the pair taken
after the last motion (taking one if none was).
"""

from __future__ import annotations

from abc import abstractmethod
from typing import Protocol

import numpy as np

from vbench.api import Backend, Box, ComponentError, Eye
from vbench.eye_safety import Watchdog, crop_frame


class ShownStimulus(Protocol):
    @property
    def depth_m(self) -> float: ...


class RobotBackend(Backend):
    """The image and state side of a backend that drives a real (or simulated) head."""

    _watchdog: Watchdog
    _vergence: float
    _frames: tuple[np.ndarray, np.ndarray] | None = None
    _shown: ShownStimulus | None = None

    @abstractmethod
    def _take_pair(self) -> tuple[np.ndarray, np.ndarray]:
        """The next stereo pair taken after the last motion (the robot's cameras)."""

    @property
    def vergence_deg(self) -> float:
        return self._vergence

    @property
    def depth_m(self) -> float:
        if self._shown is None:
            raise ComponentError(f"{self._watchdog.backend}: no stimulus shown yet")
        return self._shown.depth_m

    def render(self, eye: Eye, box: Box) -> np.ndarray:
        self._watchdog.check_alive()
        if self._frames is None:
            try:
                self._frames = self._take_pair()
            except ComponentError as exc:
                self._watchdog.fail(str(exc))
        assert self._frames is not None
        return crop_frame(self._frames[0 if eye == "left" else 1], box, self.camera.sensor)
