"""What Lonini et al. (2013) report, to show beside vbench's numbers.

The paper gives the AEC's AME at the end of training for every insult and the greedy
test median for a few (5 runs x 100,000 iterations each; read off its figures, hence
the "~"), and about 7.5 deg for a random policy.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from vbench._engine import metrics_catalog as catalog
from vbench._engine.results import RunRow
from vbench._reporting.grouping import group_runs
from vbench._reporting.site.records import insult_label


@dataclass(frozen=True)
class PaperValue:
    """A value the paper reports: ``metric`` is a vbench metric name."""

    metric: str
    value: float
    approximate: bool = True

    def format(self) -> str:
        name = {_TEST: "test", _AME: "AME"}.get(self.metric, self.metric)
        return f"{name} {'~' if self.approximate else ''}{self.value:g}"


_TEST, _AME = catalog.TEST_MEDIAN.name, catalog.AME_FINAL.name

#: The AEC trained under each insult (the paper's Figs. 4 and 5, and its text).
AEC_UNDER_INSULT: dict[str, tuple[PaperValue, ...]] = {
    "clean": (PaperValue(_TEST, 0.15, approximate=False), PaperValue(_AME, 0.2)),
    "pan 2": (PaperValue(_AME, 0.2),),
    "pan 4": (PaperValue(_AME, 0.2),),
    "blur 4": (PaperValue(_TEST, 0.25), PaperValue(_AME, 1.0)),
    "blur 16": (PaperValue(_AME, 3.0),),
    "roll 5": (PaperValue(_TEST, 0.15), PaperValue(_AME, 1.0)),
    "roll 15": (PaperValue(_AME, 2.0),),
    "roll 25": (PaperValue(_AME, 6.0),),
    "tilt 2": (PaperValue(_TEST, 0.25), PaperValue(_AME, 1.0)),
    "tilt 6": (PaperValue(_AME, 2.5),),
    "tilt 16": (PaperValue(_AME, 8.5),),
}
RANDOM_POLICY = (PaperValue(_AME, 7.5),)
#: The scenarios that repeat the paper's own runs (the others extend it).
PAPER_SCENARIOS = frozenset({"control", "pan_sweep", "blur_sweep", "roll_sweep", "tilt_sweep",
                             "random_baseline"})
#: The scenarios that vary vbench's own choices under the paper's insults, to hold them
#: against the paper's values (the AEC sensitivity study).
STUDY_SCENARIOS = frozenset({"aec_sensitivity", "aec_sensitivity_reset",
                             "aec_sensitivity_surround", "aec_sensitivity_textures",
                             "aec_sensitivity_start", "aec_sensitivity_combined",
                             "aec_sensitivity_walk_first"})
#: The study's insults that read one of the paper's by its pixel figure (18 px for a tilt
#: of 6 deg: 3 px a degree, where f = 257 px gives 4.5), against the paper's value.
PIXEL_READINGS = {"tilt 1.34": "tilt 2"}
_COMPARED = PAPER_SCENARIOS | STUDY_SCENARIOS


def paper_values(scenario: str, plugin: str, insult: str, backend: str, trained: bool
                 ) -> tuple[PaperValue, ...]:
    """What the paper reports for a row of one of its own runs, if anything: the AEC
    trained under an insult on the planar scene (any of its variants, in the study's
    scenarios), and the random policy."""
    if scenario not in _COMPARED or backend != "planar":
        return ()
    if scenario in STUDY_SCENARIOS:
        insult = PIXEL_READINGS.get(insult, insult)
    if plugin == "aec" and trained:
        return AEC_UNDER_INSULT.get(insult, ())
    if plugin == "random" and insult == "clean":
        return RANDOM_POLICY
    return ()


def references(runs: Iterable[RunRow], metric: str) -> dict[str, float]:
    """The paper's value of ``metric`` per condition label (as ``group_runs`` gives it) of
    ``runs``, where the paper reports one for an AEC row of the condition."""
    found: dict[str, float] = {}
    for _, condition, _, members in group_runs(runs):
        run = members[0]
        values = paper_values(run.scenario, run.config.controller.name,
                              insult_label(run.config.perturbations), run.backend,
                              run.trained)
        for value in values:
            if value.metric == metric:
                found[condition] = value.value
    return found


def headline(values: tuple[PaperValue, ...], metric: str) -> PaperValue | None:
    """The paper's value of ``metric``, or else its first value (another metric)."""
    for value in values:
        if value.metric == metric:
            return value
    return values[0] if values else None
