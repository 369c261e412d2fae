"""Leaderboard statistics: the bootstrap interval is reproducible and brackets the mean."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbench._reporting.leaderboard import (
    COLUMNS,
    Estimate,
    Row,
    bootstrap_mean,
    csv_text,
    markdown,
)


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


def row(condition: str, learned: dict[str, float]) -> Row:
    out = Row("s", condition, "c", "planar", [0, 1])
    out.cells = {name: bootstrap_mean([0.5, 0.7] if name == "test_median" else [])
                 for name in ("ame_10k", "ame_50k", *COLUMNS)}
    out.learned = {name: bootstrap_mean([value, value]) for name, value in learned.items()}
    return out


def test_what_controllers_learned_gets_its_own_table_and_csv_columns() -> None:
    rows = [row("a", {"fine_matched": 0.75, "coarse_matched": 0.9}), row("b", {})]
    text = markdown(rows, "s")
    assert "| condition | controller | coarse_matched | fine_matched |" in text
    assert "| a | c | 0.90 [0.90, 0.90] | 0.75 [0.75, 0.75] |" in text
    assert "| b | c | -" not in text  # a row without a summary is left out
    header, first, second = csv_text(rows).splitlines()
    assert header.endswith("learned/coarse_matched,learned/coarse_matched_low,"
                           "learned/coarse_matched_high,learned/fine_matched,"
                           "learned/fine_matched_low,learned/fine_matched_high")
    assert first.endswith("0.9,0.9,0.9,0.75,0.75,0.75") and second.endswith("nan,nan,nan")


def test_without_summaries_there_is_no_learned_table() -> None:
    rows = [row("a", {})]
    assert "learned" not in markdown(rows, "s") + csv_text(rows)
