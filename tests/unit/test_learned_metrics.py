"""A controller's summary becomes run metrics under ``learned/``; a bad one is named."""

from __future__ import annotations

from collections.abc import Mapping

import pytest

from vbench._engine.job_run import learned_metrics
from vbench.api import ComponentError, Controller, StereoFrame


class Summarising(Controller):
    def __init__(self, summary: Mapping[str, object]) -> None:
        self._summary = summary

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        return 0.0

    def summary(self) -> Mapping[str, float]:
        return self._summary  # type: ignore[return-value]


def test_a_summary_is_prefixed_and_made_float() -> None:
    assert learned_metrics(Summarising({"share": 1, "spread": 0.5})) == {
        "learned/share": 1.0, "learned/spread": 0.5}


def test_a_controller_without_a_summary_adds_nothing() -> None:
    assert learned_metrics(Summarising({})) == {}


def test_a_summary_that_is_not_a_number_is_named() -> None:
    with pytest.raises(ComponentError, match=r"Summarising.summary\(\): 'share' is not a number"):
        learned_metrics(Summarising({"share": "most"}))
