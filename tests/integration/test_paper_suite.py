"""The whole paper from one command, shortened (--set over every file): every published
scenario runs, the ones that start from the control's states after it, and `vbench
leaderboard` then regenerates a table for each."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from support import REPO, SCENARIOS

from vbench._engine.suite import scenario_files

SHORT = ("--set", "scenario.seeds=1", "--set", "protocol.train.iterations=500",
         "--set", "protocol.test.iterations=100")


@pytest.mark.slow
def test_the_shortened_paper_runs_from_one_command(tmp_path: Path) -> None:
    run = subprocess.run([sys.executable, "-m", "vbench", "run", str(SCENARIOS / "paper.toml"),
                          *SHORT, "--jobs", "2"], cwd=tmp_path, capture_output=True,
                         text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]
    assert " 0 failed, 0 skipped (already finished) in 17 scenarios" in run.stderr
    adaptation = re.search(r"^adaptation: \d+ job", run.stderr, re.M)
    assert adaptation and run.stderr.index("done control: ") < adaptation.start()
    board = subprocess.run([sys.executable, "-m", "vbench", "leaderboard", "--out", "board",
                            "--no-figures"], cwd=tmp_path, capture_output=True, text=True,
                           timeout=600)
    assert board.returncode == 0, board.stderr
    own_suites = {path.stem for suite in ("beyond.toml", "aec_sensitivity_study.toml")
                  for path in scenario_files([SCENARIOS / suite])}
    published = {p.name for p in (REPO / "leaderboard").glob("*.csv")
                 if not p.stem.endswith(("_landscape", "_fixation"))  # probes of stored runs
                 and p.stem != "ppo"  # a model first
                 and p.stem not in own_suites}  # fixed schedules, the study: suites of their own
    assert published <= {p.name for p in (tmp_path / "board").glob("*.csv")}
    rerun = subprocess.run([sys.executable, "-m", "vbench", "run", str(SCENARIOS / "paper.toml"),
                            *SHORT, "--jobs", "2"], cwd=tmp_path, capture_output=True,
                           text=True, timeout=600)
    assert rerun.returncode == 0 and "0 finished, 0 failed, 126 skipped" in rerun.stderr
