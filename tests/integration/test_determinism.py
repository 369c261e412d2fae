"""The same scenario and seed give bit-identical results: twice, and serial vs pool."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import write_scenario

from vbench._cli.cli import main
from vbench._engine.results import ResultStore

SCENARIO = """
[scenario]
name = "determinism"
seeds = 2
seed = 11

[protocol.train]
iterations = 3000

[protocol.test]
iterations = 400

[[perturbations]]
name = "pan"
params = { angle = 2 }

[[controllers]]
name = "random"
"""


def snapshot(db: Path) -> dict[tuple[str, int], tuple[dict[str, float], dict[str, bytes]]]:
    with ResultStore(db) as store:
        out = {}
        for run in store.runs():
            metrics = run.metrics
            series = {name: store.series(run.id, name).tobytes()
                      for name in store.series_names(run.id)}
            out[(run.condition, run.seed_index)] = (metrics, series)
        return out


def run(path: Path, db: Path, *extra: str) -> None:
    assert main(["run", str(path), "--db", str(db), "--no-progress", *extra]) == 0


def test_two_runs_are_bit_identical(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO)
    run(path, tmp_path / "a.db")
    run(path, tmp_path / "b.db")
    first, second = snapshot(tmp_path / "a.db"), snapshot(tmp_path / "b.db")
    assert first == second and len(first) == 2
    # and the two seeds differ
    s0, s1 = first[("default", 0)][1], first[("default", 1)][1]
    assert s0["train/error"] != s1["train/error"]


@pytest.mark.slow
def test_a_process_pool_gives_the_same_numbers_as_serial(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO)
    run(path, tmp_path / "serial.db")
    run(path, tmp_path / "pool.db", "--jobs", "2")
    assert snapshot(tmp_path / "serial.db") == snapshot(tmp_path / "pool.db")


def test_the_test_sequence_is_shared_by_all_seeds_and_conditions(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, SCENARIO)
    run(path, tmp_path / "a.db")
    with ResultStore(tmp_path / "a.db") as store:
        runs = store.runs()
        raw = [store.series(r.id, "test/error_raw") - store.series(r.id, "test/error")
               for r in runs]
    # the compensated target minus alpha* depends only on the depths of the test sequence
    np.testing.assert_allclose(raw[0], raw[1], atol=1e-5)  # float32 rounding of each series
