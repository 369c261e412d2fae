"""Leaderboard statistics: the bootstrap interval is reproducible and brackets the mean."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbench.leaderboard import Estimate, bootstrap_mean


def test_bootstrap_mean_brackets_the_mean_and_is_reproducible() -> None:
    values = [0.2, 0.25, 0.18, 0.6, 0.22]
    estimate = bootstrap_mean(values)
    assert estimate.mean == pytest.approx(np.mean(values))
    assert estimate.low < estimate.mean < estimate.high and estimate.count == 5
    assert bootstrap_mean(values) == estimate
    assert estimate.format() == f"{estimate.mean:.2f} [{estimate.low:.2f}, {estimate.high:.2f}]"


def test_degenerate_inputs() -> None:
    assert bootstrap_mean([0.4]) == Estimate(0.4, 0.4, 0.4, 1)
    assert bootstrap_mean([0.4]).format() == "0.40"
    empty = bootstrap_mean([float("nan")])
    assert empty.count == 0 and math.isnan(empty.mean) and empty.format() == "-"
    assert bootstrap_mean([1.0, float("nan"), 3.0]).mean == 2.0
