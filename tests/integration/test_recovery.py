"""Recovery end to end: an insult strikes mid-run and goes, real controllers, the
recovery metrics, the leaderboard's columns and figure, and a ramp's determinism."""

from __future__ import annotations

import csv
import math
import tomllib
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from support import SCENARIOS, write_scenario

from vbench._cli.cli import main
from vbench._engine.metrics import stimulus_errors
from vbench._engine.results import ResultStore
from vbench._reporting import figures

#: A tilt of 6 deg from iteration 1,000; "on-off" removes it at 2,000, "on" keeps it.
RECOVERY = """
[scenario]
name = "recovery-short"
seed = 5

[protocol.train]
iterations = 3000

[protocol.test]
iterations = 400

[[controllers]]
name = "correlation"

[[controllers]]
name = "aec"

[[conditions]]
id = "on-off"
perturbations = [{ name = "tilt", params = { angle = 6.0 }, onset = 1000, offset = 2000 }]

[[conditions]]
id = "on"
perturbations = [{ name = "tilt", params = { angle = 6.0 }, onset = 1000 }]
"""

#: A roll drifting from 0 to 10 deg over the middle of training.
DRIFT = """
[scenario]
name = "drift-short"
seed = 3

[protocol.train]
iterations = 2000

[protocol.test]
iterations = 200

[[perturbations]]
name = "roll"
ramp = { param = "angle", values = [0.0, 10.0], iterations = [500, 1500] }

[[controllers]]
name = "correlation"
"""


def run(path: Path, db: Path) -> None:
    assert main(["run", str(path), "--db", str(db), "--no-progress"]) == 0


def finished(db: Path) -> dict[tuple[str, str], tuple[dict[str, float], np.ndarray]]:
    with ResultStore(db) as store:
        return {(r.condition, r.controller): (r.metrics, store.series(r.id, "train/error"))
                for r in store.runs(status="finished")}


@pytest.fixture(scope="module")
def recovery_db(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("recovery")
    db = folder / "r.db"
    run(write_scenario(folder, RECOVERY), db)
    return db


def test_an_insult_that_strikes_and_goes_is_measured(recovery_db: Path) -> None:
    runs = finished(recovery_db)
    assert len(runs) == 4
    metrics, errors = runs[("on-off", "correlation")]
    per_stimulus = stimulus_errors(errors, 10)
    before, during, after = (per_stimulus[a:b].mean() for a, b in
                             ((0, 100), (100, 200), (200, 300)))
    assert during > 10 * before and during > 10 * after  # the tilt strikes, then goes
    assert metrics["pre_onset"] == pytest.approx(before)
    assert metrics["peak_after_onset"] > 10 * metrics["pre_onset"]
    # correlation does not learn: it never comes back while the tilt lasts ...
    assert math.isnan(metrics["recovery_stimuli"]) and metrics["recovered"] == 0.0
    # ... and is back at once when it goes (against its level under the insult)
    assert metrics["pre_offset"] == pytest.approx(during)
    assert metrics["recovery_after_offset"] == 0.0 and metrics["recovered_after_offset"] == 1.0
    kept, _ = runs[("on", "correlation")]
    assert "pre_offset" not in kept and math.isnan(kept["recovery_stimuli"])
    # the test sees the insult as training leaves it: gone after the offset, kept without
    assert kept["test_median"] > 5 * metrics["test_median"]
    for condition in ("on-off", "on"):
        learner, _ = runs[(condition, "aec")]
        assert all(math.isfinite(learner[name]) for name in
                   ("pre_onset", "peak_after_onset", "recovered"))
        assert learner["recovered"] in (0.0, 1.0)
        assert math.isnan(learner["recovery_stimuli"]) == (learner["recovered"] == 0.0)


def test_the_leaderboard_shows_recovery_only_where_there_is_one(
        recovery_db: Path, tmp_path: Path) -> None:
    plain_db = tmp_path / "plain.db"
    run(SCENARIOS / "smoke.toml", plain_db)
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", str(recovery_db), "--db", str(plain_db),
                 "--out", str(out)]) == 0
    assert (out / "recovery-short_recovery.png").stat().st_size > 0
    assert not (out / "smoke_recovery.png").exists()
    rows = list(csv.DictReader((out / "recovery-short.csv").open()))
    assert {"pre_onset", "recovery_stimuli", "recovery_after_offset"} <= set(rows[0])
    smoke = (out / "smoke.csv").read_text().splitlines()[0]
    assert "onset" not in smoke and "recovery" not in smoke


def test_a_drifting_camera_is_bit_identical_twice_and_acts(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, DRIFT)
    run(path, tmp_path / "a.db")
    run(path, tmp_path / "b.db")
    (first,) = finished(tmp_path / "a.db").values()
    (second,) = finished(tmp_path / "b.db").values()
    assert first[0] == second[0] and first[1].tobytes() == second[1].tobytes()
    per_stimulus = stimulus_errors(first[1], 10)
    assert per_stimulus[150:].mean() > 5 * per_stimulus[:50].mean()  # roll 10 at the end
    # a drift has recovery metrics: the level before its ramp, counted from the ramp's end
    metrics = first[0]
    assert metrics["pre_onset"] == pytest.approx(per_stimulus[:50].mean())
    assert metrics["peak_after_onset"] > 5 * metrics["pre_onset"]
    assert math.isnan(metrics["recovery_stimuli"]) and metrics["recovered"] == 0.0
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", str(tmp_path / "a.db"), "--out", str(out)]) == 0
    assert (out / "drift-short_recovery.png").stat().st_size > 0


def test_the_shipped_schedules_are_the_documented_ones() -> None:
    recovery = tomllib.loads((SCENARIOS / "recovery.toml").read_text())
    assert recovery["protocol"]["train"]["iterations"] == 300_000
    assert {(p["name"], p["onset"], p["offset"]) for c in recovery["conditions"]
            for p in c["perturbations"]} == {(name, 100_000, 200_000)
                                             for name in ("tilt", "roll", "blur", "pan")}
    drift = tomllib.loads((SCENARIOS / "drift.toml").read_text())
    ramps = [p["ramp"] for c in drift["conditions"] for p in c["perturbations"]]
    assert [ramp["values"] for ramp in ramps] == [[0.0, 4.0], [0.0, 10.0]]
    assert {tuple(ramp["iterations"]) for ramp in ramps} == {(50_000, 150_000)}
    assert drift["protocol"]["train"]["iterations"] == 200_000


def test_a_crowded_ame_figure_gets_a_panel_per_condition(
        recovery_db: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with ResultStore(recovery_db) as store:
        runs = store.runs(status="finished")
        assert figures.ame_curves(store, runs, tmp_path / "one.png", "four lines")
        monkeypatch.setattr(figures, "MAX_LINES", 3)
        assert figures.ame_curves(store, runs, tmp_path / "split.png", "two panels")
    one, split = (plt.imread(tmp_path / name) for name in ("one.png", "split.png"))
    assert one.shape[:2] == (540, 960)  # 8 x 4.5 in at 120 dpi: one panel
    assert split.shape[:2] == (352, 1320)  # 2 conditions side by side, one row
