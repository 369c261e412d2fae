"""The protocol's phase loop: a controller driving the :class:`~vbench._engine.stepper.
ProtocolStepper` through a phase's stimuli, its errors and diagnostics recorded.

Each iteration: (on a stimulus change: set texture and depth, reset the vergence),
observe, record the vergence error, let the controller act, move the eyes. The
error is measured against the target the active perturbations leave (pan shifts it);
the raw error against alpha* is kept beside it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from vbench._engine.observation import Eyes
from vbench._engine.stepper import ProtocolStepper
from vbench._engine.stimuli import StimulusSchedule, StimulusStream, make_schedule
from vbench.api import Backend, Controller, TextureSet

__all__ = ["REPORT_EVERY", "PhaseRecord", "ProgressCallback", "make_schedule", "run_phase"]

ProgressCallback = Callable[[int, int], None]
REPORT_EVERY = 500


@dataclass
class PhaseRecord:
    """Per-iteration series of a phase (float32), and how often the vergence a controller
    asked for lay outside the backend's limits (clipped), or its change was wider than the
    whole range (a controller out of its mind: 1e6 deg)."""

    errors: np.ndarray
    raw_errors: np.ndarray
    diagnostics: dict[str, np.ndarray] = field(default_factory=dict)
    clipped: int = 0
    beyond_range: int = 0
    largest_change_deg: float = 0.0


def run_phase(backend: Backend, eyes: Eyes, controller: Controller, textures: TextureSet,
              schedule: StimulusSchedule, *, training: bool,
              progress: ProgressCallback | None = None) -> PhaseRecord:
    """Run ``controller`` through ``schedule``; in training the perturbations' schedules
    (onsets, offsets, ramps) apply, in the test their state at the end of training."""
    total = schedule.iterations
    errors = np.empty(total, dtype=np.float32)
    raw_errors = np.empty(total, dtype=np.float32)
    diagnostics: dict[str, np.ndarray] = {}
    stepper = ProtocolStepper(backend, eyes, StimulusStream(schedule, textures),
                              training=training)
    controller.set_training(training)
    for iteration in range(total):
        moved = stepper.begin(iteration)
        frame = stepper.observe()
        errors[iteration] = stepper.error_deg
        raw_errors[iteration] = stepper.raw_error_deg
        stepper.command(float(controller.act(frame, moved.new_stimulus)))
        info = controller.diagnostics()
        if info:
            _record(diagnostics, info, iteration, total)
        if progress is not None and (iteration % REPORT_EVERY == 0 or iteration == total - 1):
            progress(iteration + 1, total)
    counts = stepper.counts
    return PhaseRecord(errors, raw_errors, diagnostics, counts.clipped, counts.beyond_range,
                       counts.largest_change_deg)


def _record(diagnostics: dict[str, np.ndarray], info: Mapping[str, float],
            iteration: int, total: int) -> None:
    for name, value in info.items():
        series = diagnostics.get(name)
        if series is None:
            series = diagnostics[name] = np.full(total, np.nan, dtype=np.float32)
        series[iteration] = value
