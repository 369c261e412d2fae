"""The site's parts: insult labels, records, the overview's choices, the aggregates."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vbench._engine.job_record import StoredPerturbation
from vbench._engine.metrics import Estimate, bootstrap_mean
from vbench._engine.schedules import InsultSchedule
from vbench._reporting.site.aggregates import performance_profile, probability_of_improvement
from vbench._reporting.site.overview import RankedCondition, by_condition, entries, grid
from vbench._reporting.site.pages import interval_bar
from vbench._reporting.site.paper import paper_values
from vbench._reporting.site.records import (
    RowRecord,
    RunScores,
    ScenarioRecord,
    insult_label,
    read_records,
    write_record,
)


def test_insult_labels_name_the_insult_and_its_schedule() -> None:
    def insult(name: str, params: dict[str, Any], onset: int = 0, offset: int | None = None
               ) -> StoredPerturbation:
        return StoredPerturbation(name, params, InsultSchedule(onset, offset))

    assert insult_label([]) == "clean"
    assert insult_label([insult("tilt", {"angle": 2.0})]) == "tilt 2"
    assert insult_label([insult("blur", {"sigma": 4}),
                         insult("roll", {"angle": 5.0})]) == "blur 4 + roll 5"
    assert insult_label([insult("tilt", {"angle": 2.0}, 100_000, 200_000)]
                        ) == "tilt 2 from 100k to 200k"
    assert insult_label([insult("rotation", {"tilt": 1.0, "roll": 2.0})]
                        ) == "rotation roll=2 tilt=1"


def _row(controller: str, insult: str, scores: list[float], *, plugin: str = "",
         trained: bool = True, backend: str = "planar") -> RowRecord:
    return RowRecord(condition=insult.replace(" ", ""), controller=controller,
                     plugin=plugin or controller, backend=backend, insult=insult,
                     train_textures="natural", test_textures="natural-holdout",
                     trained=trained, cells={"test_median": bootstrap_mean(scores)},
                     runs=tuple(RunScores(i, {"test_median": s}) for i, s in enumerate(scores)))


def test_records_round_trip_through_json(tmp_path: Path) -> None:
    nan = float("nan")
    row = _row("aec", "tilt 2", [0.3, 0.2])
    row.cells["ame_10k"] = Estimate(nan, nan, nan, 0)
    record = ScenarioRecord("s", "d", ("test_median",), (row,))
    write_record(tmp_path, record)
    (back,) = read_records(tmp_path)
    assert back.rows[0].cells["test_median"] == row.cells["test_median"]
    assert math.isnan(back.rows[0].cells["ame_10k"].mean)
    assert back.rows[0].runs == row.runs and back.scenario == "s"


def test_the_overview_keeps_one_entry_per_controller_and_condition() -> None:
    many = ScenarioRecord("tilt_sweep", "", (), (_row("aec", "tilt 2", [0.3, 0.2, 0.25]),
                                                 _row("aec", "clean", [0.15, 0.16, 0.17])))
    few = ScenarioRecord("mine", "", (), (_row("aec", "tilt 2", [0.1]),
                                          _row("zdf", "tilt 2", [1.0, 2.0]),
                                          _row("zdf", "clean", [0.5, 0.6]),
                                          _row("ablation", "clean", [0.4, 0.5])))
    ablations = ScenarioRecord("aec_rates", "", (), (_row("aec", "clean", [9.0] * 9),))
    found = entries([many, few, ablations])
    chosen = {(e.controller, e.condition.insult): e.scenario for e in found}
    assert chosen == {("aec", "tilt 2"): "tilt_sweep", ("aec", "clean"): "tilt_sweep",
                      ("zdf", "tilt 2"): "mine", ("zdf", "clean"): "mine",
                      ("ablation", "clean"): "mine"}  # more seeds win; ablations stay out
    ranked = dict(by_condition(found))
    assert [e.controller for e in ranked[RankedCondition("clean", "planar")]] == ["aec", "ablation",
                                                                             "zdf"]
    assert list(ranked) == [RankedCondition("clean", "planar"), RankedCondition("tilt 2", "planar")]
    found_grid = grid(found)
    assert found_grid.controllers == ("aec", "zdf")  # the ablation ran on one insult only
    paper = {e.condition.insult: e.paper for e in found if e.controller == "aec"}
    assert paper["tilt 2"] == paper_values("tilt_sweep", "aec", "tilt 2", "planar", True)
    assert paper["tilt 2"][0].value == 0.25


def test_the_paper_stands_only_beside_its_own_runs() -> None:
    assert paper_values("control", "aec", "clean", "planar", True)[0].value == 0.15
    assert paper_values("control", "aec", "clean", "mujoco", True) == ()
    assert paper_values("control_under_insults", "aec", "tilt 2", "planar", False) == ()
    assert paper_values("random_baseline", "random", "clean", "planar", True)[0].value == 7.5


def test_the_sensitivity_study_is_held_against_the_paper() -> None:
    tilt = paper_values("tilt_sweep", "aec", "tilt 2", "planar", True)
    assert paper_values("aec_sensitivity", "aec", "tilt 2", "planar", True) == tilt
    # the paper's tilt 2 read by its pixels (6 px) is vbench's tilt 1.34 ...
    assert paper_values("aec_sensitivity", "aec", "tilt 1.34", "planar", True) == tilt
    # ... only in the study: elsewhere a tilt of 1.34 deg is not one of the paper's runs
    assert paper_values("tilt_sweep", "aec", "tilt 1.34", "planar", True) == ()


def test_a_profile_is_the_share_of_runs_below_each_threshold() -> None:
    scores = {"a": [0.1, 0.2, 10.0, 10.0], "b": [1.0, 1.0, 1.0, 1.0]}
    thresholds = np.array([0.05, 0.15, 0.5, 5.0, 50.0])
    profile = performance_profile("x", scores, ["a", "b"], thresholds, samples=200)
    np.testing.assert_allclose(profile.share, [0.0, 0.125, 0.25, 0.75, 1.0])
    assert np.all(profile.low <= profile.share + 1e-12)
    assert np.all(profile.share <= profile.high + 1e-12)
    with pytest.raises(ValueError, match="no finite scores"):
        performance_profile("x", {"a": [float("nan")]}, ["a"])


def test_probability_of_improvement_counts_pairs_and_ties() -> None:
    better = {"a": [0.1, 0.2], "b": [1.0, 1.0]}
    worse = {"a": [0.3, 0.4], "b": [1.0, 2.0]}
    estimate = probability_of_improvement(better, worse, ["a", "b"], samples=500)
    assert estimate.mean == pytest.approx((1.0 + (0.5 * 0.5 + 0.5)) / 2)  # b: tie, then win
    assert estimate.count == 2 and estimate.low <= estimate.mean <= estimate.high
    reverse = probability_of_improvement(worse, better, ["a", "b"], samples=500)
    assert reverse.mean == pytest.approx(1.0 - estimate.mean)
    assert probability_of_improvement(better, {"c": [1.0]}, ["a"]).count == 0


def test_an_interval_bar_says_what_it_draws() -> None:
    svg = interval_bar(Estimate(0.16, 0.15, 0.17, 5))
    assert 'aria-label="mean 0.16 deg, 95% CI 0.15 to 0.17"' in svg
    assert svg.count("<circle") == 1


def test_a_page_shows_its_own_figures_only(tmp_path: Path) -> None:
    from vbench._reporting.site.build import _figures

    for name in ("control.csv", "control_starts_0_10.csv", "control_ame.png",
                 "control_starts_0_10_ame.png", "control_bases_seed1.png",
                 "roll_sweep_roll15_bases_tuning_seed1.png"):
        (tmp_path / name).write_bytes(b"")
    assert [f.file for f in _figures(tmp_path, "control")] == ["control_ame.png",
                                                                "control_bases_seed1.png"]
    (roll,) = _figures(tmp_path, "roll_sweep")
    assert roll.caption == ("roll_sweep: What the AEC's bases encode under roll15, seed 1 "
                            "(histograms).")
