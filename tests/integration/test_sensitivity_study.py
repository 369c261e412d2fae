"""The AEC sensitivity study, shortened (--set over every file): every variant and
condition of its eight scenarios runs from the suite, and the leaderboard tables them.
The study's own runs (490 jobs of 100,000 iterations) stay out of CI."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest
from support import SCENARIOS

SHORT = ("--set", "scenario.seeds=1", "--set", "protocol.train.iterations=200",
         "--set", "protocol.test.iterations=50")
CONDITIONS = {"clean", "tilt2", "blur4", "blur4-support2", "roll5", "pan2"}
#: aec_sensitivity's own: the paper's tilt 2 read by its pixels (6 px, 1.34 deg), and tilt -2
READINGS = {"tilt2-as-6px", "tilt-2"}
VARIANTS = {"aec-default", "aec-basis0.003", "aec-basis0.01", "aec-basis0.1", "aec-basis0.5",
            "aec-rates0.05", "aec-actor0.05", "aec-gram-exact"}
COMBINED = {"aec-basis0.003-actor0.05", "aec-basis0.01-actor0.05"}


@pytest.mark.slow
def test_the_shortened_study_runs_and_tables_every_variant(tmp_path: Path) -> None:
    run = subprocess.run([sys.executable, "-m", "vbench", "run",
                          str(SCENARIOS / "aec_sensitivity_study.toml"), *SHORT, "--jobs", "2",
                          "--no-progress"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=1200)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "98 finished, 0 failed, 0 skipped (already finished) in 8 scenarios" in run.stderr
    board = subprocess.run([sys.executable, "-m", "vbench", "leaderboard", "--out", "board",
                            "--no-figures"], cwd=tmp_path, capture_output=True, text=True,
                           timeout=600)
    assert board.returncode == 0, board.stderr
    def cells(scenario: str) -> set[tuple[str, str]]:
        """(condition, controller) of every row of ``scenario``'s table."""
        with (tmp_path / "board" / f"{scenario}.csv").open() as table:
            return {(row["condition"], row["controller"]) for row in csv.DictReader(table)}

    def conditions(scenario: str) -> set[str]:
        return {condition for condition, _ in cells(scenario)}

    assert cells("aec_sensitivity") == {
        (condition, variant) for condition in CONDITIONS | READINGS for variant in VARIANTS}
    page = (tmp_path / "board" / "aec_sensitivity.html").read_text()
    assert "test ~0.25, AME ~1" in page  # the paper's tilt 2 and blur 4 beside the variants
    for setup in ("reset", "surround", "textures"):
        assert conditions(f"aec_sensitivity_{setup}") == CONDITIONS
    assert cells("aec_sensitivity_combined") == {
        (condition, variant) for condition in ("tilt2", "blur4", "clean") for variant in COMBINED}
    assert conditions("aec_sensitivity_start") == {"tilt2", "clean", "tilt2-start0-3"}
    assert conditions("aec_sensitivity_random_walk") == {"tilt2", "tilt-2", "clean"}
    assert cells("aec_sensitivity_walk_first") == {
        (condition, start) for condition in ("tilt2", "clean")
        for start in ("aec-walk-first", "aec-walk-first-from-clean")}
