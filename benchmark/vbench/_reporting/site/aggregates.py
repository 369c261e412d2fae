"""Aggregates across conditions, after Agarwal et al. (2021, "rliable"): performance
profiles and the probability of improvement, with stratified-bootstrap intervals.

Scores are errors (lower is better). Each condition is a task; its runs are the seeds.
The bootstrap resamples runs within each task (stratified), so every task keeps its
weight; a fixed generator makes the intervals reproducible.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from vbench._engine.metrics import Estimate

BOOTSTRAP_SAMPLES = 2000
#: Error thresholds (deg) of a performance profile: log-spaced over the range that matters.
THRESHOLDS = np.geomspace(0.05, 20.0, 60)

#: Runs of one controller: task (condition) -> scores of its runs.
Scores = Mapping[str, Sequence[float]]


@dataclass(frozen=True)
class Profile:
    """The share of runs whose error is at most each threshold (mean over tasks)."""

    controller: str
    thresholds: np.ndarray
    share: np.ndarray
    low: np.ndarray
    high: np.ndarray


def _share_below(tasks: Sequence[np.ndarray], thresholds: np.ndarray) -> np.ndarray:
    shares: np.ndarray = np.mean([(scores[:, None] <= thresholds[None, :]).mean(axis=0)
                                  for scores in tasks], axis=0)
    return shares


def _resample(tasks: Sequence[np.ndarray], rng: np.random.Generator) -> list[np.ndarray]:
    return [scores[rng.integers(0, len(scores), len(scores))] for scores in tasks]


def _arrays(scores: Scores, tasks: Sequence[str]) -> list[np.ndarray]:
    return [np.asarray([v for v in scores.get(task, ()) if np.isfinite(v)], dtype=float)
            for task in tasks]


def performance_profile(controller: str, scores: Scores, tasks: Sequence[str],
                        thresholds: np.ndarray = THRESHOLDS,
                        samples: int = BOOTSTRAP_SAMPLES, seed: int = 0) -> Profile:
    """The controller's profile over ``tasks``, with a 95% stratified-bootstrap band."""
    arrays = [a for a in _arrays(scores, tasks) if a.size]
    if not arrays:
        raise ValueError(f"{controller}: no finite scores on the tasks asked for")
    rng = np.random.default_rng(seed)
    boot = np.array([_share_below(_resample(arrays, rng), thresholds) for _ in range(samples)])
    low, high = np.quantile(boot, [0.025, 0.975], axis=0)
    return Profile(controller, thresholds, _share_below(arrays, thresholds), low, high)


def _improvement(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray]) -> float:
    """P(X < Y) averaged over tasks: a run of X errs less than a run of Y (ties half)."""
    values = []
    for x, y in zip(xs, ys, strict=True):
        less = (x[:, None] < y[None, :]).mean()
        ties = (x[:, None] == y[None, :]).mean()
        values.append(less + 0.5 * ties)
    return float(np.mean(values))


def probability_of_improvement(first: Scores, second: Scores, tasks: Sequence[str],
                               samples: int = BOOTSTRAP_SAMPLES, seed: int = 0) -> Estimate:
    """P(first errs less than second) over the tasks both ran, with a 95% interval; its
    ``count`` is the number of tasks."""
    pairs = [(x, y) for x, y in zip(_arrays(first, tasks), _arrays(second, tasks),
                                    strict=True) if x.size and y.size]
    if not pairs:
        nan = float("nan")
        return Estimate(nan, nan, nan, 0)
    xs, ys = [x for x, _ in pairs], [y for _, y in pairs]
    rng = np.random.default_rng(seed)
    boot = [_improvement(_resample(xs, rng), _resample(ys, rng)) for _ in range(samples)]
    low, high = np.quantile(boot, [0.025, 0.975])
    return Estimate(_improvement(xs, ys), float(low), float(high), len(pairs))
