"""What the robot backends (icub, ros2) share: the vergence step, the stimulus, the stop.

:class:`RobotBackend` is a template: :meth:`~RobotBackend.set_vergence` checks the
watchdog, caps the target, commands it (:meth:`~RobotBackend._move`, the subclass's),
settles, takes the first stereo pair after the motion and reports the measured vergence
(:meth:`~RobotBackend._measured_vergence`); a ComponentError stops the backend for good
(the watchdog's ``fail``) and anything else (Ctrl-C) stops the eyes where they are.
:meth:`~RobotBackend.set_stimulus` has the stimulus provider show it, and
:meth:`~RobotBackend.close` stops, closes the provider and then the subclass's links
(:meth:`~RobotBackend._release`). ``render`` crops the pair taken after the last motion
(taking one if none was).

A subclass is built from its ``params`` (with ``max_step_deg`` and ``settle_s``); it
sets ``_watchdog`` (:class:`vbench.eye_safety.Watchdog`), ``_stimulus`` (its provider)
and ``_vergence`` (the measured one), and takes a pair with
:meth:`~RobotBackend._take_pair`.
"""

from __future__ import annotations

import time
from abc import abstractmethod
from typing import Generic, Protocol, Self, TypeVar

import numpy as np

from vbench.api import Backend, BackendContext, Box, ComponentError, Eye, Texture
from vbench.eye_safety import Watchdog, capped_target, crop_frame


class ShownStimulus(Protocol):
    """What a stimulus provider says is shown."""

    @property
    def depth_m(self) -> float: ...

    @property
    def since_s(self) -> float: ...


class StimulusProvider(Protocol):
    """Who shows the stimulus to the robot's eyes (a port, a fixed scene, an operator)."""

    def show(self, texture: Texture, depth_m: float) -> ShownStimulus: ...

    def close(self) -> None: ...


class StepParams(Protocol):
    """The parameters of a vergence step the template reads."""

    @property
    def max_step_deg(self) -> float: ...

    @property
    def settle_s(self) -> float: ...


P = TypeVar("P", bound=StepParams)


class RobotBackend(Backend, Generic[P]):
    """The image and state side of a backend that drives a real (or simulated) head."""

    _watchdog: Watchdog
    _vergence: float
    _frames: tuple[np.ndarray, np.ndarray] | None = None
    _frames_after = 0.0
    _shown: ShownStimulus | None = None
    _stimulus: StimulusProvider | None = None

    def __init__(self, params: P) -> None:
        self.params = params

    @classmethod
    def create(cls, params: P, context: BackendContext | None = None) -> Self:
        """The backend factory: ``(params, context)`` (the context is not used)."""
        return cls(params)

    # --- hooks ---------------------------------------------------------------------

    @abstractmethod
    def _take_pair(self) -> tuple[np.ndarray, np.ndarray]:
        """The next stereo pair taken after ``_frames_after`` (the robot's cameras)."""

    @abstractmethod
    def _move(self, target_deg: float) -> float:
        """Command the vergence ``target_deg`` (within the limits and the step cap); the
        time (the stereo pair's clock) after which the motion is done."""

    @abstractmethod
    def _measured_vergence(self, after_s: float) -> float:
        """The vergence measured once the motion was done (and settled) at ``after_s``."""

    def _before_show(self) -> None:
        """Check the links before a stimulus is shown (ComponentError if one is gone)."""

    def _shown_since(self, shown: ShownStimulus) -> float:
        """From when the cameras show ``shown`` (the stereo pair's clock)."""
        return shown.since_s

    def _release(self) -> None:
        """Close the subclass's links (after the stop and the stimulus; safe twice)."""

    # --- the Backend contract --------------------------------------------------------

    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        self._watchdog.check_alive()
        if depth_m <= 0:
            raise ComponentError(f"{self._watchdog.backend}: stimulus depth must be positive, "
                                 f"got {depth_m}")
        assert self._stimulus is not None
        try:
            self._before_show()
            shown = self._stimulus.show(texture, depth_m)
        except ComponentError as exc:
            self._watchdog.fail(str(exc))
        self._shown = shown
        self._frames = None
        self._frames_after = max(self._frames_after, self._shown_since(shown))

    def set_vergence(self, vergence_deg: float) -> float:
        self._watchdog.check_alive()
        target = capped_target(vergence_deg, self._vergence, self.params.max_step_deg,
                               self.vergence_limits)
        try:
            self._watchdog.moving = True
            done = self._move(target)
            settle = self.params.settle_s
            if settle > 0:
                time.sleep(settle)
            done += settle
            self._frames_after = max(done, self._frames_after)
            self._frames = self._take_pair()
            self._vergence = self._measured_vergence(done)
            self._watchdog.moving = False
        except ComponentError as exc:
            self._watchdog.fail(str(exc))
        except BaseException:  # Ctrl-C (KeyboardInterrupt), or anything else: stop the eyes
            self._watchdog.halt()
            raise
        return self._vergence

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

    def close(self) -> None:
        """Stop a motion under way; close the stimulus provider, then the links (safe
        twice)."""
        self._watchdog.halt()
        if self._stimulus is not None:
            self._stimulus.close()
            self._stimulus = None
        self._release()
