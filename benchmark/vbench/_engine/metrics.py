"""The paper's metrics as small pure functions over arrays.

Conventions: ``errors`` is the signed vergence error of every iteration, measured at
observation time (before the iteration's action); a stimulus lasts ``period``
iterations, and only its last observation (the 9th iteration after its onset, when
``period`` is 10) enters the AME.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from vbench._engine import metrics_catalog as catalog

#: The prefix under which a run's metrics keep its controller's ``summary()``.
LEARNED_PREFIX = catalog.LEARNED.prefix
BOOTSTRAP_SAMPLES = 4000


def stimulus_errors(errors: np.ndarray, period: int) -> np.ndarray:
    """The absolute error at the last iteration of each complete stimulus."""
    count = len(errors) // period
    return np.abs(np.asarray(errors, dtype=np.float64)[period - 1:count * period:period])


def window_offsets(window: int) -> tuple[int, int]:
    """The (first, last) offsets of a centred window: k = -N/2+1 .. N/2 for even N (eq. 8)."""
    if window < 1:
        raise ValueError("the AME window must hold at least one stimulus")
    first = -(window // 2) + 1 if window % 2 == 0 else -(window // 2)
    return first, first + window - 1


def ame_curve(per_stimulus: np.ndarray, window: int) -> np.ndarray:
    """AME (eq. 8): the centred moving mean of per-stimulus errors over ``window`` stimuli.

    The ends are padded by replicating the first and last values (footnote 3), so
    the curve has one value per stimulus.
    """
    values = np.asarray(per_stimulus, dtype=np.float64)
    if values.size == 0:
        return values
    first, last = window_offsets(window)
    padded = np.concatenate([np.full(-first, values[0]), values, np.full(last, values[-1])])
    sums = np.concatenate([[0.0], np.cumsum(padded)])
    curve: np.ndarray = (sums[window:] - sums[:-window]) / window
    return curve


def box_stats(values: np.ndarray) -> dict[str, float]:
    """Median, quartiles, Tukey whiskers (1.5 IQR) and mean, as in the paper's Fig. 5."""
    data = np.asarray(values, dtype=np.float64)
    q1, median, q3 = np.percentile(data, [25.0, 50.0, 75.0])
    spread = q3 - q1
    inside = data[(data >= q1 - 1.5 * spread) & (data <= q3 + 1.5 * spread)]
    return {"median": float(median), "q1": float(q1), "q3": float(q3),
            "whisker_low": float(inside.min()), "whisker_high": float(inside.max()),
            "mean": float(data.mean())}


def training_curve(errors: np.ndarray, period: int, window_iterations: int) -> np.ndarray:
    """The AME curve of a training run: one value per stimulus (its 9th iteration)."""
    return ame_curve(stimulus_errors(errors, period), max(1, window_iterations // period))


def training_metrics(errors: np.ndarray, period: int, window_iterations: int,
                     tail_stimuli: int = 1000) -> dict[str, float]:
    """End-of-training AME, and the mean and median error over the last stimuli."""
    per_stimulus = stimulus_errors(errors, period)
    curve = training_curve(errors, period, window_iterations)
    tail = per_stimulus[-tail_stimuli:]
    return {catalog.AME_FINAL.name: float(curve[-1]), catalog.TAIL_MEAN.name: float(tail.mean()),
            catalog.TAIL_MEDIAN.name: float(np.median(tail))}


def evaluation_metrics(errors: np.ndarray, period: int) -> dict[str, float]:
    """Box statistics of the last-iteration errors of each test stimulus, and of all."""
    stats = {catalog.TEST_BOX[key].name: value for key, value in
             box_stats(stimulus_errors(errors, period)).items()}
    stats[catalog.TEST_MEDIAN_ALL.name] = float(np.median(np.abs(errors)))
    return stats


def block_means(values: np.ndarray, block: int) -> np.ndarray:
    """Means of consecutive blocks of ``block`` values (NaNs skipped; a short tail dropped)."""
    count = len(values) // block
    if count == 0:
        return np.empty(0)
    blocks = np.asarray(values[:count * block], dtype=np.float64).reshape(count, block)
    finite = np.isfinite(blocks)
    totals = np.where(finite, blocks, 0.0).sum(axis=1)
    counts = finite.sum(axis=1)
    return np.where(counts > 0, totals / np.maximum(counts, 1), np.nan)


@dataclass(frozen=True)
class Estimate:
    """A mean over seeds and its bootstrap confidence interval."""

    mean: float
    low: float
    high: float
    count: int

    def format(self, digits: int = 2) -> str:
        if self.count == 0:
            return "-"
        if self.count == 1:
            return f"{self.mean:.{digits}f}"
        return f"{self.mean:.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"


def bootstrap_mean(values: Sequence[float], samples: int = BOOTSTRAP_SAMPLES,
                   confidence: float = 0.95, seed: int = 0) -> Estimate:
    """The mean of ``values`` with a percentile-bootstrap interval (NaNs dropped)."""
    data = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if data.size == 0:
        return Estimate(float("nan"), float("nan"), float("nan"), 0)
    if data.size == 1:
        return Estimate(float(data[0]), float(data[0]), float(data[0]), 1)
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, data.size, size=(samples, data.size))].mean(axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return Estimate(float(data.mean()), float(low), float(high), int(data.size))
