"""Recovery after an insult strikes (its onset), drifts, or is removed (its offset)
mid-training.

From the per-stimulus errors of training (the AME's, eq. 8: the absolute error at the
last iteration of each stimulus), for the first onset after iteration 0 and the first
offset:

- ``pre_onset``: the mean error over the ``PRE_STIMULI`` stimuli before the onset (fewer
  if it comes earlier); a ramp's onset is where its value starts to change;
- ``peak_after_onset``: the highest windowed error after it: the mean over a window of
  ``ame_window`` iterations (50 stimuli) of the stimuli after the onset, every window
  lying wholly after it and before the offset (or the end of training);
- ``recovery_stimuli``: the stimuli from the moment the insult stops changing (its onset
  for a step, the end of its ramp for a drift) to the first such window whose mean is
  back within ``RECOVERY_FACTOR`` x ``pre_onset`` (0: it was within already; NaN: it
  never came back), and ``recovered`` (1 or 0);
- the same after the offset, against the level under the insult: ``pre_offset`` (the
  stimuli before the offset, none before the onset), ``peak_after_offset``,
  ``recovery_after_offset`` and ``recovered_after_offset``.

A stimulus belongs after an event if its measured (last) iteration is at or after it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from vbench._engine import metrics_catalog as catalog
from vbench._engine.metrics import stimulus_errors
from vbench._engine.schedules import InsultSchedule

#: How many stimuli before an event set the level to recover to.
PRE_STIMULI = 1000
#: How close to that level the windowed error must come back.
RECOVERY_FACTOR = 1.5
ONSET_NAMES = catalog.names(catalog.RECOVERY_ONSET)
OFFSET_NAMES = catalog.names(catalog.RECOVERY_OFFSET)


@dataclass(frozen=True)
class Events:
    """The training iterations at which insults strike (after 0) and are removed.

    ``settled`` is where the insult of the onset stops changing: the onset itself for a
    step (None means that), the end of its ramp for a drift.
    """

    onset: int | None = None
    offset: int | None = None
    settled: int | None = None

    @property
    def any(self) -> bool:
        return self.onset is not None or self.offset is not None


def schedule_events(schedules: Iterable[InsultSchedule]) -> Events:
    """The first onset after iteration 0 (where it settles) and the first offset."""
    items = list(schedules)
    starting = [item for item in items if item.change_starts > 0]
    offsets = [item.offset for item in items if item.offset is not None]
    if not starting:
        return Events(None, min(offsets, default=None))
    onset = min(item.change_starts for item in starting)
    settled = max(item.change_ends for item in starting if item.change_starts == onset)
    return Events(onset, min(offsets, default=None), None if settled == onset else settled)


def first_stimulus_at(iteration: int, period: int) -> int:
    """The first stimulus whose measured (last) iteration is at or after ``iteration``."""
    return iteration // period


def window_means(values: np.ndarray, window: int) -> np.ndarray:
    """Means of ``values[n:n + window]`` for every n where the window fits."""
    data = np.asarray(values, dtype=np.float64)
    if data.size < window:
        return np.empty(0)
    sums = np.concatenate([[0.0], np.cumsum(data)])
    means: np.ndarray = (sums[window:] - sums[:-window]) / window
    return means


def _after(per_stimulus: np.ndarray, start: int, stop: int, level: float, window: int,
           settled: int | None = None) -> tuple[float, float, float]:
    """(peak, recovery in stimuli, recovered) of the stimuli [start, stop) after an event;
    recovery counts from ``settled`` (default: ``start``)."""
    segment = per_stimulus[start:stop]
    if segment.size == 0 or not np.isfinite(level):
        return float("nan"), float("nan"), 0.0
    width = min(window, segment.size)
    means = window_means(segment, width)
    begin = 0 if settled is None else settled - start
    back = np.flatnonzero(means[begin:] <= RECOVERY_FACTOR * level)
    recovery = float(back[0]) if back.size else float("nan")
    return float(means.max()), recovery, float(back.size > 0)


def _level(per_stimulus: np.ndarray, floor: int, stop: int) -> float:
    values = per_stimulus[max(floor, stop - PRE_STIMULI):stop]
    return float(values.mean()) if values.size else float("nan")


def recovery_metrics(errors: np.ndarray, period: int, window_iterations: int,
                     events: Events) -> dict[str, float]:
    """The recovery metrics of a training run (none if it has no onset after 0 or offset)."""
    per_stimulus = stimulus_errors(errors, period)
    count = per_stimulus.size
    window = max(1, window_iterations // period)
    onset = None if events.onset is None else first_stimulus_at(events.onset, period)
    offset = None if events.offset is None else first_stimulus_at(events.offset, period)
    settled = None if events.settled is None else first_stimulus_at(events.settled, period)
    out: dict[str, float] = {}
    if onset is not None:
        level = _level(per_stimulus, 0, onset)
        stop = count if offset is None or offset <= onset else offset
        out.update(zip(ONSET_NAMES, (level, *_after(per_stimulus, onset, stop, level,
                                                   window, settled)), strict=True))
    if offset is not None:
        floor = onset if onset is not None and onset < offset else 0
        level = _level(per_stimulus, floor, offset)
        out.update(zip(OFFSET_NAMES, (level, *_after(per_stimulus, offset, count, level,
                                                    window)), strict=True))
    return out
