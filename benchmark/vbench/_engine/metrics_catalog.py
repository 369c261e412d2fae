"""Every metric a run stores, named once: its series, its kind and what it means.

The rest of vbench (execution, the leaderboard, the site, ``vbench results``) names
metrics through this module, and picks them by the selections at its end.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

#: What a metric describes: the training phase, the greedy test, recovery after an
#: insult's onset or offset, the actions' diagnostics, or the controller's own summary.
MetricKind = Literal["training", "test", "recovery", "diagnostic", "learned"]


@dataclass(frozen=True)
class Metric:
    """One metric: its name in a run's metrics, the series it is computed from, its
    kind and a one-line description."""

    name: str
    series: str
    kind: MetricKind
    description: str


@dataclass(frozen=True)
class MetricFamily:
    """Metrics named by a prefix and a part only a run knows (e.g. ``learned/rate``)."""

    prefix: str
    series: str
    kind: MetricKind
    description: str

    def name(self, part: str) -> str:
        return f"{self.prefix}{part}"

    def holds(self, name: str) -> bool:
        return name.startswith(self.prefix)

    def part(self, name: str) -> str:
        return name.removeprefix(self.prefix)


TRAIN, TEST = "train/error", "test/error"

AME_FINAL = Metric("ame_final", TRAIN, "training",
                   "the last value of the training AME curve (eq. 8), deg")
TAIL_MEAN = Metric("tail_mean", TRAIN, "training",
                   "mean error over the last tail_stimuli training stimuli, deg")
TAIL_MEDIAN = Metric("tail_median", TRAIN, "training",
                     "median error over the last tail_stimuli training stimuli, deg")
AME_FINAL_RAW = Metric("ame_final_raw", TRAIN, "training",
                       "ame_final against the raw target (what the insults leave "
                       "uncorrected), deg")
TEST_MEDIAN = Metric("test_median", TEST, "test",
                     "median last-iteration error of the greedy test's stimuli, deg")
TEST_Q1 = Metric("test_q1", TEST, "test", "first quartile of the test's errors, deg")
TEST_Q3 = Metric("test_q3", TEST, "test", "third quartile of the test's errors, deg")
TEST_WHISKER_LOW = Metric("test_whisker_low", TEST, "test",
                          "lowest test error within 1.5 IQR of the box (Fig. 5), deg")
TEST_WHISKER_HIGH = Metric("test_whisker_high", TEST, "test",
                           "highest test error within 1.5 IQR of the box (Fig. 5), deg")
TEST_MEAN = Metric("test_mean", TEST, "test", "mean of the test's errors, deg")
TEST_MEDIAN_ALL = Metric("test_median_all", TEST, "test",
                         "median error over every test iteration (not only the last of "
                         "each stimulus), deg")
TEST_MEDIAN_RAW = Metric("test_median_raw", TEST, "test",
                         "test_median against the raw target, deg")

#: The test's box statistics by their key in :func:`vbench._engine.metrics.box_stats`.
TEST_BOX = {"median": TEST_MEDIAN, "q1": TEST_Q1, "q3": TEST_Q3,
            "whisker_low": TEST_WHISKER_LOW, "whisker_high": TEST_WHISKER_HIGH,
            "mean": TEST_MEAN}

PRE_ONSET = Metric("pre_onset", TRAIN, "recovery",
                   "mean error over the stimuli before the first onset after 0, deg")
PEAK_AFTER_ONSET = Metric("peak_after_onset", TRAIN, "recovery",
                          "the highest windowed error after the onset, deg")
RECOVERY_STIMULI = Metric("recovery_stimuli", TRAIN, "recovery",
                          "stimuli until the windowed error is back within 1.5x pre_onset")
RECOVERED = Metric("recovered", TRAIN, "recovery", "1 if it came back after the onset, else 0")
PRE_OFFSET = Metric("pre_offset", TRAIN, "recovery",
                    "mean error over the stimuli before the first offset, deg")
PEAK_AFTER_OFFSET = Metric("peak_after_offset", TRAIN, "recovery",
                           "the highest windowed error after the offset, deg")
RECOVERY_AFTER_OFFSET = Metric("recovery_after_offset", TRAIN, "recovery",
                               "stimuli until the windowed error is back within 1.5x "
                               "pre_offset")
RECOVERED_AFTER_OFFSET = Metric("recovered_after_offset", TRAIN, "recovery",
                                "1 if it came back after the offset, else 0")

LEARNED = MetricFamily("learned/", "", "learned",
                       "the controller's summary() at the end of the run")

#: Training iterations at which the AME curve is reported (if the run is that long).
CHECKPOINTS = (10_000, 50_000)


def checkpoint(iteration: int) -> Metric:
    """The AME curve at a training iteration: ``ame_10k``."""
    return Metric(f"ame_{iteration // 1000}k", TRAIN, "training",
                  f"the training AME curve at iteration {iteration:,}, deg")


def clipped_actions(phase: str) -> Metric:
    """A phase's vergence commands clipped to the range (a diagnostic)."""
    return Metric(f"{phase}_clipped_actions", f"{phase}/error", "diagnostic",
                  f"{phase} actions clipped to the vergence range")


def actions_beyond_range(phase: str) -> Metric:
    """A phase's commands far beyond the vergence range (a diagnostic)."""
    return Metric(f"{phase}_actions_beyond_range", f"{phase}/error", "diagnostic",
                  f"{phase} actions far beyond the vergence range")


# --- selections ---------------------------------------------------------------------------

#: After an insult's onset, and after its offset (vbench._engine.recovery_metrics).
RECOVERY_ONSET = (PRE_ONSET, PEAK_AFTER_ONSET, RECOVERY_STIMULI, RECOVERED)
RECOVERY_OFFSET = (PRE_OFFSET, PEAK_AFTER_OFFSET, RECOVERY_AFTER_OFFSET,
                   RECOVERED_AFTER_OFFSET)
RECOVERY = (*RECOVERY_ONSET, *RECOVERY_OFFSET)
#: Metrics a seed may lack by what it did (one that never recovered has no recovery time).
SOMETIMES_MISSING = (RECOVERY_STIMULI, RECOVERY_AFTER_OFFSET)
#: The summary of a training run and of its test.
TRAINING_SUMMARY = (AME_FINAL, TAIL_MEAN, TAIL_MEDIAN)
TEST_SUMMARY = (TEST_MEDIAN, TEST_Q1, TEST_Q3)
#: The columns of ``vbench results``.
RESULTS_TABLE = (*TRAINING_SUMMARY, *TEST_SUMMARY)
#: The leaderboard's columns after the checkpoints.
LEADERBOARD = (*RESULTS_TABLE, AME_FINAL_RAW, TEST_MEDIAN_RAW, *RECOVERY)
#: What a finished job's line says.
HEADLINE = (AME_FINAL, TAIL_MEDIAN, TEST_MEDIAN)
#: The site's key columns, the first one its headline.
SITE_KEY = (TEST_MEDIAN, TAIL_MEAN, AME_FINAL)

EVERY_METRIC = (*TRAINING_SUMMARY, AME_FINAL_RAW, *TEST_BOX.values(), TEST_MEDIAN_ALL,
                TEST_MEDIAN_RAW, *RECOVERY, *(checkpoint(c) for c in CHECKPOINTS))


def names(metrics: tuple[Metric, ...]) -> tuple[str, ...]:
    return tuple(metric.name for metric in metrics)
