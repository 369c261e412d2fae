"""The AEC learns for real: a short training run verges far better than chance."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from support import write_scenario

from vbench._cli.cli import main
from vbench._engine.metrics import stimulus_errors
from vbench._engine.results import ResultStore

SHORT = """
[scenario]
name = "aec_short"
seeds = 1
seed = 3

[protocol.train]
iterations = {iterations}

[protocol.test]
iterations = 500

[[controllers]]
name = "aec"
"""


@pytest.mark.slow
def test_a_short_training_run_verges_far_better_than_random(tmp_path: Path) -> None:
    """20,000 iterations, four seeds: the AME falls far below the random policy's (~7.5),
    and the bases have turned binocular, oriented, some shifted between the eyes.

    This early a seed may still sit in the biased basin of the notes (verging ~2.5 deg
    short, with a coarse dictionary tuned to it: half the seeds did here, on the pinned
    kernels of vbench.numerics), so the greedy test on held-out textures is asked of the
    best seed only.
    """
    db = tmp_path / "r.db"
    path = write_scenario(tmp_path, SHORT.format(iterations=20_000).replace(
        "seeds = 1", "seeds = 4"))
    assert main(["run", str(path), "--db", str(db), "--jobs", "2", "--no-progress"]) == 0
    with ResultStore(db) as store:
        runs = store.runs(status="finished")
        late = [stimulus_errors(store.series(r.id, "train/error"), 10)[-300:] for r in runs]
        names = set(store.artifact_names(runs[0].id))
    assert len(runs) == 4
    assert all(float(np.mean(errors)) < 3.0 for errors in late)  # exploring, yet far below 7.5
    assert min(r.metrics["test_median"] for r in runs) < 1.0  # greedy, held-out textures
    assert names == {"bases_tuning.json", "controller_state"}  # figures: on request
    folders = [tmp_path / "artifacts" / "aec_short" / "default" / "aec" / f"seed{seed}"
               for seed in (0, 1)]
    assert main(["aec", "figures", *map(str, folders)]) == 0
    for seed, folder in enumerate(folders):
        with Image.open(folder / "bases.png") as image:
            assert image.width > 400
        with Image.open(folder / "bases_tuning.png") as image:
            assert image.height > 300
        # random initial bases: matched, oriented and shifted all ~0 (tests/unit/aec)
        tuning = json.loads((folder / "bases_tuning.json").read_text())
        metrics = next(r.metrics for r in runs if r.seed_index == seed)
        assert metrics["learned/fine_matched"] == pytest.approx(tuning["fine"]["matched"],
                                                                abs=1e-4)
        assert tuning["coarse"]["matched"] > 0.4
        assert tuning["fine"]["oriented"] > 0.3 and tuning["fine"]["shifted"] > 0.03


@pytest.mark.slow
def test_aec_runs_are_bit_identical(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SHORT.format(iterations=1500))
    for name in ("a", "b"):
        assert main(["run", str(path), "--db", str(tmp_path / f"{name}.db"),
                     "--no-progress"]) == 0
    stored = []
    for name in ("a", "b"):
        with ResultStore(tmp_path / f"{name}.db") as store:
            (run,) = store.runs()
            stored.append(({n: store.series(run.id, n).tobytes()
                            for n in store.series_names(run.id)},
                           store.artifact(run.id, "controller_state")))
    assert stored[0] == stored[1]
    assert "train/error_fine" in stored[0][0]
