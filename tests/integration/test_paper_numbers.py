"""Numbers from the paper that the core alone reproduces, by running real scenarios."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import SCENARIOS

from vbench._cli.cli import main
from vbench._engine.results import ResultStore


@pytest.mark.slow
def test_random_policy_reference_is_about_7_5_degrees(tmp_path: Path) -> None:
    """The shipped random_baseline scenario: 5 seeds x 100,000 iterations (paper: ~7.5)."""
    db = tmp_path / "r.db"
    assert main(["run", str(SCENARIOS / "random_baseline.toml"), "--db", str(db),
                 "--jobs", "2", "--no-progress"]) == 0
    with ResultStore(db) as store:
        runs = store.runs(status="finished")
        mean_error = [float(np.mean(np.abs(store.series(r.id, "train/error")[9::10])))
                      for r in runs]
    assert len(runs) == 5
    assert np.mean(mean_error) == pytest.approx(7.5, abs=0.5)
    assert np.mean([r.metrics["ame_final"] for r in runs]) == pytest.approx(7.5, abs=1.5)
