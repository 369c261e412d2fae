"""Test a stored state later: a test-only run (``protocol.train.enabled = false``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import write_scenario

from vbench._cli.cli import main
from vbench._engine.results import ResultStore

TRAIN = """
[scenario]
name = "learn"
seeds = 2
seed = 11

[protocol.train]
iterations = 1500

[protocol.test]
iterations = 400

[[controllers]]
name = "aec"
"""

RETEST = """
[scenario]
name = "retest"
seeds = 2
seed = 11

[protocol.train]
enabled = false

[protocol.test]
iterations = 400

[[controllers]]
name = "aec"
params = { init_state = "artifacts/learn/default/aec/seed{seed}/controller_state" }

[[conditions]]
id = "default"

[[conditions]]
id = "tilt2"
perturbations = [{ name = "tilt", params = { angle = 2.0 } }]
"""


@pytest.mark.slow
def test_a_stored_state_is_tested_again_without_training(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    db = tmp_path / "r.db"
    learn = write_scenario(tmp_path, TRAIN, "learn.toml")
    retest = write_scenario(tmp_path, RETEST, "retest.toml")
    monkeypatch.chdir(tmp_path)  # the init_state path is relative to where it runs
    assert main(["run", str(learn), "--db", str(db), "--jobs", "2", "--no-progress"]) == 0
    assert main(["run", str(retest), "--db", str(db), "--no-progress"]) == 0
    with ResultStore(db) as store:
        learned = {r.seed_index: r for r in store.runs(scenario="learn")}
        retested = {(r.condition, r.seed_index): r for r in store.runs(scenario="retest")}
        assert len(retested) == 4 and all(r.status == "finished" for r in retested.values())
        for seed, run in learned.items():
            again = retested[("default", seed)]
            # the same seed, so the same test sequence: the same errors, bit for bit
            assert store.series(again.id, "test/error").tobytes() == \
                store.series(run.id, "test/error").tobytes()
            assert again.metrics["test_median"] == run.metrics["test_median"]
            assert not any(name.startswith("train/") for name in store.series_names(again.id))
            assert "ame_final" not in again.metrics
            tilted = retested[("tilt2", seed)]
            assert not np.array_equal(store.series(tilted.id, "test/error"),
                                      store.series(again.id, "test/error"))
    out = tmp_path / "board"
    assert main(["leaderboard", "--db", str(db), "--scenario", "retest", "--out", str(out)]) == 0
    scores, learned = [line for line in (out / "README.md").read_text().splitlines()
                       if line.startswith("| condition")]
    assert "test_median" in scores and "ame_" not in scores and "tail_" not in scores
    assert "fine_matched" in learned  # the AEC's summary of its (loaded) bases
    assert (out / "retest_test.png").exists() and not (out / "retest_ame.png").exists()
    # probed from elsewhere, the stored state stands in for the (relative) init_state
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert main(["landscape", "--db", str(db), "--scenario", "retest", "--condition", "default",
                 "--offsets", "-1:1:1", "--depths", "0.5", "--out", str(out)]) == 0
    assert "error_fine" in (out / "retest_landscape.csv").read_text()


def test_a_protocol_that_runs_nothing_is_refused(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    path = write_scenario(tmp_path, """
        [protocol.train]
        enabled = false
        [protocol.test]
        enabled = false
        [[controllers]]
        name = "random"
        """)
    assert main(["validate", str(path)]) == 2
    error = capsys.readouterr().err
    assert "protocol" in error and "nothing to run" in error and str(path) in error
