"""Recovery metrics on synthetic error series with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbench._engine.recovery_metrics import Events, recovery_metrics, schedule_events, window_means
from vbench._engine.schedules import InsultSchedule as Schedule
from vbench._engine.schema import RampConfig

PERIOD, WINDOW = 10, 500  # 50 stimuli


def series(*blocks: tuple[int, float]) -> np.ndarray:
    """Per-iteration errors from (stimuli, error) blocks, signs alternating per stimulus."""
    per_stimulus = np.concatenate([np.full(count, value) for count, value in blocks])
    signs = np.where(np.arange(per_stimulus.size) % 2, -1.0, 1.0)
    return np.repeat(per_stimulus * signs, PERIOD).astype(np.float32)


def test_an_insult_that_strikes_and_is_learned_away() -> None:
    errors = series((2000, 1.0), (300, 5.0), (700, 1.0))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=20_000))
    assert metrics["pre_onset"] == pytest.approx(1.0)
    assert metrics["peak_after_onset"] == pytest.approx(5.0)
    # the first window of 50 within 1.5 x 1.0: (300 - n) * 5 + (n - 250) <= 75 -> n = 294
    assert metrics["recovery_stimuli"] == 294 and metrics["recovered"] == 1.0
    assert not any(name.endswith("offset") for name in metrics)


def test_an_insult_that_never_rises_far_enough_recovers_at_once() -> None:
    errors = series((1000, 1.0), (1000, 1.4))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=10_000))
    assert metrics["recovery_stimuli"] == 0 and metrics["peak_after_onset"] == pytest.approx(1.4)


def test_an_offset_is_measured_against_the_level_under_the_insult() -> None:
    errors = series((2000, 1.0), (1000, 2.0), (1000, 4.0))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=20_000, offset=30_000))
    assert math.isnan(metrics["recovery_stimuli"])  # 2.0 stays above 1.5 x 1.0
    assert metrics["pre_offset"] == pytest.approx(2.0)  # none of the stimuli before the onset
    assert metrics["peak_after_offset"] == pytest.approx(4.0)
    assert math.isnan(metrics["recovery_after_offset"])
    assert metrics["recovered_after_offset"] == 0.0


def test_the_onset_window_stops_at_the_offset() -> None:
    errors = series((1000, 1.0), (500, 9.0), (1000, 1.0))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=10_000, offset=15_000))
    assert math.isnan(metrics["recovery_stimuli"]) and metrics["recovered"] == 0.0
    assert metrics["peak_after_onset"] == pytest.approx(9.0)
    assert metrics["recovery_after_offset"] == 0.0  # back below 1.5 x 9 at once


def test_an_early_onset_uses_the_stimuli_it_has() -> None:
    errors = series((30, 2.0), (970, 1.0))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=305))  # mid-stimulus 30
    assert metrics["pre_onset"] == pytest.approx(2.0)
    assert metrics["peak_after_onset"] == pytest.approx(1.0)


def test_a_stimulus_belongs_after_an_onset_within_it() -> None:
    errors = series((100, 1.0), (100, 3.0))
    at_start = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=1000))
    inside = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=1009))  # its last step
    assert at_start["pre_onset"] == inside["pre_onset"] == pytest.approx(1.0)
    assert at_start["peak_after_onset"] == inside["peak_after_onset"] == pytest.approx(3.0)
    later = recovery_metrics(errors, PERIOD, WINDOW, Events(onset=1010))
    assert later["pre_onset"] == pytest.approx((100 + 3.0) / 101)


def test_no_events_no_metrics_and_the_events_of_a_schedule() -> None:
    assert recovery_metrics(series((100, 1.0)), PERIOD, WINDOW, Events()) == {}
    assert schedule_events([Schedule(0), Schedule(300), Schedule(200, 900)]) == Events(200, 900)
    assert schedule_events([Schedule(0)]) == Events() and not Events().any
    assert schedule_events([Schedule(0, 50), Schedule(10)]) == Events(10, 50)


def test_a_ramp_strikes_where_it_starts_and_settles_where_it_ends() -> None:
    ramp = RampConfig(param="angle", values=(0.0, 4.0), iterations=(500, 1500))
    assert schedule_events([Schedule(0, None, ramp)]) == Events(500, None, 1500)
    assert schedule_events([Schedule(800, None, ramp)]) == Events(800, None, 1500)
    assert schedule_events([Schedule(2000, None, ramp)]) == Events(2000)  # a step by then
    early = RampConfig(param="angle", values=(0.0, 4.0), iterations=(0, 900))
    assert schedule_events([Schedule(0, None, early)]) == Events()  # drifts from the start


def test_a_drift_recovers_from_the_end_of_its_ramp() -> None:
    # clean, a drift that raises the error to 5 and holds it, then learned away
    errors = series((1000, 1.0), (500, 5.0), (200, 5.0), (300, 1.0))
    metrics = recovery_metrics(errors, PERIOD, WINDOW, Events(10_000, None, 15_000))
    assert metrics["pre_onset"] == pytest.approx(1.0)
    assert metrics["peak_after_onset"] == pytest.approx(5.0)
    # counted from stimulus 1500 (the ramp's end), not 1000: as the step's 294 - 500 + 200
    assert metrics["recovery_stimuli"] == 194 and metrics["recovered"] == 1.0
    kept_up = recovery_metrics(series((1000, 1.0), (1000, 1.2)), PERIOD, WINDOW,
                               Events(10_000, None, 15_000))
    assert kept_up["recovery_stimuli"] == 0  # within 1.5x when the drift ends
    step = recovery_metrics(errors, PERIOD, WINDOW, Events(10_000))
    assert step["recovery_stimuli"] == 694


def test_window_means() -> None:
    np.testing.assert_allclose(window_means(np.arange(5.0), 2), [0.5, 1.5, 2.5, 3.5])
    assert window_means(np.arange(3.0), 4).size == 0
