"""What the eyes see: a backend's two central windows, the right one through the insults."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from vbench._engine.schedules import InsultSchedule, change_points
from vbench.api import Backend, Box, Perturbation, StereoFrame

EMPTY = np.zeros((0, 0), dtype=np.float32)


#: Rebuilds a ramped perturbation with its parameter at a value.
Rebuild = Callable[[float], Perturbation]


@dataclass(frozen=True)
class ScheduledPerturbation:
    """A perturbation and its schedule; a schedule's ramp has ``rebuild`` make it anew at
    each of the ramp's values."""

    name: str
    perturbation: Perturbation
    schedule: InsultSchedule = field(default_factory=InsultSchedule)
    rebuild: Rebuild | None = None

    def __post_init__(self) -> None:
        if self.schedule.ramp is not None and self.rebuild is None:
            raise ValueError(f"perturbation '{self.name}': a ramp needs a rebuild")

    def acts_at(self, iteration: int | None) -> bool:
        """Whether it acts at a training iteration (None: the test, after training)."""
        return self.schedule.acts_at(iteration)


@dataclass(frozen=True)
class _Plan:
    """The boxes each stage of the right eye's chain needs, last stage first undone."""

    perturbations: tuple[Perturbation, ...]
    boxes: tuple[Box, ...]  # boxes[0] is rendered; boxes[k + 1] is the output of stage k


class Eyes:
    """Observes a backend through a chain of right-camera perturbations.

    The right eye renders only the source box the chain needs for the window.
    """

    def __init__(self, backend: Backend, perturbations: Sequence[ScheduledPerturbation],
                 window: tuple[int, int] | None) -> None:
        self.backend = backend
        self.scheduled = tuple(perturbations)
        self.window = None if window is None else backend.camera.central_box(*window)
        self._plans: dict[tuple[int, ...], _Plan] = {}
        self._active: tuple[int, ...] = ()
        self._current = [item.perturbation for item in self.scheduled]
        self._values: list[float | None] = [None] * len(self.scheduled)
        self.set_iteration(0)

    def set_iteration(self, iteration: int | None) -> None:
        """Switch on the perturbations that act at a training iteration, each ramp at its
        value there (None: the test, which sees the insults as training leaves them)."""
        self._active = tuple(index for index, item in enumerate(self.scheduled)
                             if item.acts_at(iteration))
        for index in self._active:
            item = self.scheduled[index]
            ramp = item.schedule.ramp
            if ramp is None or item.rebuild is None:
                continue
            value = ramp.value_at(iteration)
            if value != self._values[index]:
                self._current[index] = item.rebuild(value)
                self._values[index] = value
                self._plans = {}  # the boxes may depend on the value

    def change_points(self, period: int, total: int) -> set[int]:
        """The training iterations at which :meth:`set_iteration` must be called."""
        return change_points((item.schedule for item in self.scheduled), period, total)

    @property
    def active(self) -> tuple[Perturbation, ...]:
        return tuple(self._current[index] for index in self._active)

    def _plan(self) -> _Plan:
        plan = self._plans.get(self._active)
        if plan is None:
            assert self.window is not None
            chain = self.active
            boxes = [self.window]
            for perturbation in reversed(chain):
                boxes.append(perturbation.source_box(boxes[-1]))
            plan = _Plan(chain, tuple(reversed(boxes)))
            self._plans[self._active] = plan
        return plan

    def observe(self) -> StereoFrame:
        """The current stereo frame (empty arrays when the controller needs no window)."""
        if self.window is None:
            return StereoFrame(EMPTY, EMPTY)
        left = self.backend.render("left", self.window)
        plan = self._plan()
        right = self.backend.render("right", plan.boxes[0])
        for stage, perturbation in enumerate(plan.perturbations):
            right = perturbation.apply(right, plan.boxes[stage], plan.boxes[stage + 1])
        return StereoFrame(left, np.asarray(right, dtype=np.float32))

    def full_frame(self) -> StereoFrame:
        """Both whole images, the right one perturbed (for figures and checks, not the loop)."""
        sensor = self.backend.camera.sensor
        saved, self.window, saved_plans = self.window, sensor, self._plans
        self._plans = {}
        try:
            return self.observe()
        finally:
            self.window, self._plans = saved, saved_plans

    def target_vergence_deg(self) -> tuple[float, float]:
        """(compensated, nominal) target vergence for the current stimulus.

        The nominal target alpha* fixates the stimulus centre. The compensated one nulls
        the disparity at the fixation point as the right eye sees it through the active
        perturbations: the centre pixel is followed back through the chain, and the
        horizontal angle of the ray it shows sets where the eyes must meet.
        """
        camera = self.backend.camera
        nominal = self.backend.target_vergence_deg()
        x, y = camera.cx, camera.cy
        for perturbation in reversed(self.active):
            x, y = perturbation.source_point(x, y)
        yaw = math.atan((x - camera.cx) / camera.focal_px)
        if yaw == 0.0:
            return nominal, nominal
        return camera.zero_disparity_vergence_deg(self.backend.depth_m, yaw), nominal
