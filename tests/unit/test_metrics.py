"""The AME of eq. 8 (window, padding), per-stimulus errors and the test's box statistics."""

from __future__ import annotations

import numpy as np
import pytest

from vbench._engine.metrics import (
    ame_curve,
    block_means,
    box_stats,
    evaluation_metrics,
    stimulus_errors,
    training_curve,
    training_metrics,
    window_offsets,
)


def direct_ame(per_stimulus: np.ndarray, window: int) -> np.ndarray:
    """Eq. 8 written out: mean over k = -N/2+1 .. N/2, replicating the end values."""
    n = len(per_stimulus)
    out = np.empty(n)
    for j in range(n):
        total = 0.0
        for k in range(-window // 2 + 1, window // 2 + 1):
            total += per_stimulus[min(max(j + k, 0), n - 1)]
        out[j] = total / window
    return out


def test_window_offsets_follow_eq_8() -> None:
    assert window_offsets(50) == (-24, 25)
    assert window_offsets(4) == (-1, 2)
    assert window_offsets(1) == (0, 0)
    assert window_offsets(5) == (-2, 2)
    with pytest.raises(ValueError):
        window_offsets(0)


def test_stimulus_errors_take_the_ninth_iteration_after_each_onset() -> None:
    errors = np.arange(30, dtype=np.float32) - 15.0  # stimuli of 10: 9th is index 9, 19, 29
    np.testing.assert_array_equal(stimulus_errors(errors, 10), [6.0, 4.0, 14.0])
    assert stimulus_errors(errors[:25], 10).size == 2  # an incomplete stimulus does not count


def test_ame_of_a_constant_is_the_constant() -> None:
    np.testing.assert_allclose(ame_curve(np.full(200, 0.7), 50), 0.7)


@pytest.mark.parametrize("window", [1, 2, 4, 5, 50])
def test_ame_matches_the_formula_on_a_hand_made_series(window: int) -> None:
    values = np.array([5.0, 1.0, 0.0, 3.0, 2.0, 8.0, 0.5, 0.25, 4.0, 6.0, 1.5, 2.5])
    np.testing.assert_allclose(ame_curve(values, window), direct_ame(values, window))


def test_padding_replicates_the_end_values() -> None:
    values = np.array([10.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0])
    curve = ame_curve(values, 4)  # offsets -1 .. 2
    assert curve[0] == pytest.approx((10 + 10 + 0 + 0) / 4)  # the first value stands in for -1
    assert curve[-1] == pytest.approx((0 + 2 + 2 + 2) / 4)  # the last value pads +1, +2
    # with N = 50, the last stimulus counts 26 times in the final value
    tail = np.zeros(100)
    tail[-1] = 1.0
    assert ame_curve(tail, 50)[-1] == pytest.approx(26 / 50)


def test_ame_curve_has_one_value_per_stimulus_and_handles_empty_input() -> None:
    assert ame_curve(np.arange(7.0), 50).shape == (7,)
    assert ame_curve(np.array([]), 50).size == 0


def test_training_metrics_report_the_final_ame_and_the_tail() -> None:
    errors = np.zeros(20_000, np.float32)
    errors[9::10] = np.linspace(8.0, 0.2, 2000)  # a learning curve, seen at the 9th iteration
    metrics = training_metrics(errors, 10, 500, tail_stimuli=1000)
    assert metrics["ame_final"] == pytest.approx(direct_ame(np.abs(errors[9::10]), 50)[-1])
    assert metrics["tail_mean"] == pytest.approx(np.mean(np.abs(errors[9::10])[-1000:]))
    assert metrics["tail_median"] == pytest.approx(np.median(np.abs(errors[9::10])[-1000:]))
    curve = training_curve(errors, 10, 500)
    assert curve[-1] == pytest.approx(metrics["ame_final"]) and curve[999] > curve[-1]


def test_box_stats_quartiles_and_tukey_whiskers() -> None:
    values = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 100.0])
    stats = box_stats(values)
    assert stats["median"] == 5.0 and stats["q1"] == 3.0 and stats["q3"] == 7.0
    assert stats["whisker_low"] == 1.0 and stats["whisker_high"] == 8.0  # 100 is an outlier
    assert stats["mean"] == pytest.approx(values.mean())


def test_evaluation_metrics_use_last_iterations_and_all() -> None:
    errors = np.tile(np.array([-5.0, 3, 2, 1, 0.5, 0.2, 0.1, 0.1, -0.1, 0.2]), 10)
    metrics = evaluation_metrics(errors, 10)
    assert metrics["test_median"] == pytest.approx(0.2)
    assert metrics["test_median_all"] == pytest.approx(np.median(np.abs(errors)))


def test_block_means_skip_nans_and_drop_a_short_tail() -> None:
    values = np.array([1.0, 3.0, np.nan, 5.0, np.nan, np.nan, 7.0], dtype=np.float32)
    assert block_means(values, 2).tolist()[:2] == [2.0, 5.0]
    assert np.isnan(block_means(values, 2)[2])
    assert len(block_means(values, 2)) == 3
    assert block_means(values, 8).size == 0
