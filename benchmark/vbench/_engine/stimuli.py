"""A phase's stimuli: the schedule drawn for it (depth, texture, initial vergence each),
and the stream that walks it, drawing on past its end if a phase runs longer."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vbench._engine.schema import PhaseConfig
from vbench.api import Texture, TextureSet


@dataclass(frozen=True)
class StimulusSchedule:
    """The stimuli of a phase: one depth, texture index and initial vergence each."""

    period: int
    iterations: int
    depths_m: np.ndarray
    textures: np.ndarray
    vergences_deg: np.ndarray


def make_schedule(config: PhaseConfig, texture_count: int,
                  rng: np.random.Generator) -> StimulusSchedule:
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
    return StimulusSchedule(config.stimulus_period, config.iterations, depths, textures,
                            vergences)


#: Draws the next schedule of a phase that runs on past the ones drawn so far.
DrawSchedule = Callable[[], StimulusSchedule]


@dataclass(frozen=True)
class Stimulus:
    """What one stimulus shows: a texture at a depth, and the vergence it starts from."""

    texture: Texture
    depth_m: float
    vergence_deg: float


class StimulusStream:
    """A phase's stimuli by index, from its schedule, then from ``more`` (if given)
    whenever the index runs past the schedules drawn so far. Indices go forward only."""

    def __init__(self, schedule: StimulusSchedule, textures: TextureSet,
                 more: DrawSchedule | None = None) -> None:
        self.first = schedule
        self._schedule = schedule
        self._textures = textures
        self._more = more
        self._offset = 0  # the phase index of the current schedule's first stimulus

    @classmethod
    def drawn(cls, config: PhaseConfig, textures: TextureSet,
              rng: np.random.Generator) -> StimulusStream:
        """An endless stream: schedule after schedule of ``config`` drawn from ``rng``."""
        def draw() -> StimulusSchedule:
            return make_schedule(config, len(textures), rng)
        return cls(draw(), textures, draw)

    def at(self, index: int) -> Stimulus:
        """The stimulus of phase index ``index``."""
        while index - self._offset >= len(self._schedule.depths_m):
            if self._more is None:
                raise IndexError(f"stimulus {index} is past the phase's schedule")
            self._offset += len(self._schedule.depths_m)
            self._schedule = self._more()
        local, schedule = index - self._offset, self._schedule
        return Stimulus(self._textures.textures[int(schedule.textures[local])],
                        float(schedule.depths_m[local]), float(schedule.vergences_deg[local]))
