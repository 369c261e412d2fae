"""One phase of the protocol, a step at a time: what :func:`vbench._engine.protocol.run_phase`
and the Gymnasium env both drive.

A step: move to an iteration (on a stimulus change: set texture and depth, reset the
vergence; switch the insults whose schedule changes there; re-aim at the target the
active insults leave), observe, read the vergence error, apply a vergence command
(clipped by the backend, counted here).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from vbench._engine.observation import Eyes
from vbench._engine.stimuli import Stimulus, StimulusStream
from vbench.api import Backend, ComponentError, StereoFrame


@dataclass(frozen=True)
class Moved:
    """What moving to an iteration changed: a new stimulus began, the insults switched."""

    new_stimulus: bool
    insults_switched: bool

    @property
    def view_changed(self) -> bool:
        """Whether the eyes may see otherwise than before the move."""
        return self.new_stimulus or self.insults_switched


@dataclass
class CommandCounts:
    """How often a commanded vergence lay outside the backend's limits (clipped), or its
    change was wider than the whole range (beyond range), and the widest such change."""

    clipped: int = 0
    beyond_range: int = 0
    largest_change_deg: float = 0.0


class ProtocolStepper:
    """The state of one phase: its stimulus, its insults, its target, its commands.

    ``training``: the insults follow their schedules (onsets, offsets, ramps) from
    iteration 0; otherwise (the test) they stay as training leaves them. ``other_eyes``: more
    eyes on the same insults, switched with ``eyes`` (the observation is ``eyes``').
    """

    def __init__(self, backend: Backend, eyes: Eyes, stimuli: StimulusStream, *,
                 training: bool, other_eyes: Sequence[Eyes] = ()) -> None:
        self.backend = backend
        self.eyes = eyes
        self.stimuli = stimuli
        self.period = stimuli.first.period
        self._switched = list({id(e): e for e in (eyes, *other_eyes)}.values())
        # where the insults change still to come (those at 0 are in place from the start)
        self._changes = sorted(point for point in eyes.change_points(
            self.period, stimuli.first.iterations) if point > 0) if training else []
        for each in self._switched:
            each.set_iteration(0 if training else None)
        self.iteration = -1
        self.stimulus = -1
        self.shown: Stimulus | None = None
        self.target_deg = self.nominal_deg = 0.0
        self.counts = CommandCounts()

    def begin(self, iteration: int, *, show_stimulus: bool = True) -> Moved:
        """Move to ``iteration`` (forward only): show its stimulus if one starts there
        (unless not ``show_stimulus``: then the next begin shows it), switch the insults
        whose change has come, re-aim at the target.

        (A change an iteration skipped, as an early reset of the env skips, takes effect
        at the next iteration begun.)
        """
        stimulus, step = divmod(iteration, self.period)
        self.iteration = iteration
        new_stimulus = step == 0 and show_stimulus
        if new_stimulus:
            self._show(stimulus)
        moved = Moved(new_stimulus, self._switch_insults())
        if moved.view_changed:
            self.target_deg, self.nominal_deg = self.eyes.target_vergence_deg()
        return moved

    def next_stimulus(self) -> Moved:
        """Begin the first iteration of the stimulus after the current one."""
        return self.begin((self.stimulus + 1) * self.period)

    def advance(self, *, show_stimulus: bool = True) -> Moved:
        """Begin the iteration after the current one."""
        return self.begin(self.iteration + 1, show_stimulus=show_stimulus)

    def _show(self, stimulus: int) -> None:
        shown = self.stimuli.at(stimulus)
        self.backend.set_stimulus(shown.texture, shown.depth_m)
        self.backend.set_vergence(shown.vergence_deg)
        self.stimulus, self.shown = stimulus, shown

    def _switch_insults(self) -> bool:
        """Switch the insults if a change point has come; whether one had."""
        if not self._changes or self._changes[0] > self.iteration:
            return False
        self._changes = [point for point in self._changes if point > self.iteration]
        for each in self._switched:
            each.set_iteration(self.iteration)
        return True

    def observe(self) -> StereoFrame:
        return self.eyes.observe()

    @property
    def error_deg(self) -> float:
        """The vergence minus the target the active insults leave."""
        return self.backend.vergence_deg - self.target_deg

    @property
    def raw_error_deg(self) -> float:
        """The vergence minus the nominal target alpha*."""
        return self.backend.vergence_deg - self.nominal_deg

    def command(self, change_deg: float) -> None:
        """Move the vergence by ``change_deg`` (the backend clips it to its limits)."""
        if not math.isfinite(change_deg):
            raise ComponentError(f"the controller returned a vergence change of "
                                 f"{change_deg} at iteration {self.iteration}")
        vergence = self.backend.vergence_deg
        commanded = vergence + change_deg
        low, high = self.backend.vergence_limits
        if not low <= commanded <= high:
            self._count_clipped(change_deg, high - low)
        self.backend.set_vergence(commanded)

    def _count_clipped(self, change_deg: float, span_deg: float) -> None:
        counts = self.counts
        counts.clipped += 1
        if abs(change_deg) > span_deg:
            counts.beyond_range += 1
            counts.largest_change_deg = max(counts.largest_change_deg, abs(change_deg))
