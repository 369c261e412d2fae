"""The protocols: a stimulus schedule, and the loop that runs a controller through it.

Each iteration: (on a stimulus change: set texture and depth, reset the vergence),
observe, record the vergence error, let the controller act, move the eyes. The
error is measured against the target the active perturbations leave (pan shifts it);
the raw error against alpha* is kept beside it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from vbench.api import Backend, ComponentError, Controller, TextureSet
from vbench.observation import Eyes
from vbench.schema import PhaseConfig

ProgressCallback = Callable[[int, int], None]
REPORT_EVERY = 500


@dataclass(frozen=True)
class Schedule:
    """The stimuli of a phase: one depth, texture index and initial vergence each."""

    period: int
    iterations: int
    depths_m: np.ndarray
    textures: np.ndarray
    vergences_deg: np.ndarray


def make_schedule(config: PhaseConfig, texture_count: int,
                  rng: np.random.Generator) -> Schedule:
    """Draw the stimuli of a phase (depth, texture, vergence reset) from ``rng``."""
    stimuli = config.stimuli
    per_texture = config.texture_period // config.stimulus_period
    low, high = config.depth_range
    depths = rng.uniform(low, high, size=stimuli)
    draws = config.texture_draws
    if config.texture_draw == "cycle":
        rounds = -(-draws // texture_count)
        texture_draws = np.concatenate([rng.permutation(texture_count)
                                        for _ in range(rounds)])[:draws]
    else:
        texture_draws = rng.integers(0, texture_count, size=draws)
    textures = np.repeat(texture_draws, per_texture)[:stimuli]
    v_low, v_high = config.initial_vergence
    if config.integer_initial_vergence:
        vergences = rng.integers(int(np.ceil(v_low)), int(np.floor(v_high)) + 1,
                                 size=stimuli).astype(np.float64)
    else:
        vergences = rng.uniform(v_low, v_high, size=stimuli)
    return Schedule(config.stimulus_period, config.iterations, depths, textures, vergences)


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
              schedule: Schedule, *, training: bool,
              progress: ProgressCallback | None = None) -> PhaseRecord:
    """Run ``controller`` through ``schedule``; in training the perturbations' schedules
    (onsets, offsets, ramps) apply, in the test their state at the end of training."""
    total = schedule.iterations
    errors = np.empty(total, dtype=np.float32)
    raw_errors = np.empty(total, dtype=np.float32)
    diagnostics: dict[str, np.ndarray] = {}
    changes = eyes.change_points(schedule.period, total) if training else set()
    eyes.set_iteration(0 if training else None)
    controller.set_training(training)
    target = nominal = 0.0
    low, high = backend.vergence_limits
    clipped = beyond = 0
    largest = 0.0
    for iteration in range(total):
        stimulus, step = divmod(iteration, schedule.period)
        new_stimulus = step == 0
        if iteration in changes:
            eyes.set_iteration(iteration)
        if new_stimulus:
            texture = textures.textures[int(schedule.textures[stimulus])]
            backend.set_stimulus(texture, float(schedule.depths_m[stimulus]))
            backend.set_vergence(float(schedule.vergences_deg[stimulus]))
        if new_stimulus or iteration in changes:
            target, nominal = eyes.target_vergence_deg()
        frame = eyes.observe()
        vergence = backend.vergence_deg
        errors[iteration] = vergence - target
        raw_errors[iteration] = vergence - nominal
        change = float(controller.act(frame, new_stimulus))
        if not math.isfinite(change):
            raise ComponentError(f"the controller returned a vergence change of {change} at "
                                 f"iteration {iteration}")
        commanded = vergence + change
        if not low <= commanded <= high:
            clipped += 1
            if abs(change) > high - low:
                beyond += 1
                largest = max(largest, abs(change))
        backend.set_vergence(commanded)
        info = controller.diagnostics()
        if info:
            _record(diagnostics, info, iteration, total)
        if progress is not None and (iteration % REPORT_EVERY == 0 or iteration == total - 1):
            progress(iteration + 1, total)
    return PhaseRecord(errors, raw_errors, diagnostics, clipped, beyond, largest)


def _record(diagnostics: dict[str, np.ndarray], info: Mapping[str, float],
            iteration: int, total: int) -> None:
    for name, value in info.items():
        series = diagnostics.get(name)
        if series is None:
            series = diagnostics[name] = np.full(total, np.nan, dtype=np.float32)
        series[iteration] = value
