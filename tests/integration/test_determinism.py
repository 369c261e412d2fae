"""The same scenario and seed give bit-identical results: twice, serial vs pool, and with
the numba kernels compiled afresh vs loaded from their cache."""

from __future__ import annotations

import os
import subprocess
import sys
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


Snapshot = dict[tuple[str, str, int], tuple[dict[str, float], dict[str, bytes]]]


def snapshot(db: Path, artifacts: bool = False) -> Snapshot:
    """Per (controller, condition, seed): the metrics and the series' bytes, and with
    ``artifacts`` the stored files too (the learned state among them)."""
    with ResultStore(db) as store:
        out = {}
        for run in store.runs():
            stored = {name: store.series(run.id, name).tobytes()
                      for name in store.series_names(run.id)}
            if artifacts:
                stored |= {f"artifact/{name}": store.artifact(run.id, name)
                           for name in store.artifact_names(run.id)}
            out[(run.controller, run.condition, run.seed_index)] = (run.metrics, stored)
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
    s0, s1 = first[("random", "default", 0)][1], first[("random", "default", 1)][1]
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


#: Every kernel family once: the AEC (pre-processing, pursuit, learning, actor-critic),
#: the three baselines, planar's sampler and the tilt's warp.
EVERY_KERNEL = """
[scenario]
name = "kernels"
seeds = 1
seed = 5

[protocol.train]
iterations = 300

[protocol.test]
iterations = 100

[[conditions]]
id = "tilt"
perturbations = [{ name = "tilt", params = { angle = 2 } }]

[[controllers]]
name = "aec"

[[controllers]]
name = "correlation"

[[controllers]]
name = "phase"

[[controllers]]
name = "zdf"
"""


@pytest.mark.slow
def test_a_fresh_compile_gives_the_bits_of_a_cached_load(tmp_path: Path) -> None:
    """Numba's cache must not change a number: a kernel that calls another cached kernel
    (not inlined) was seen to compute otherwise once loaded from the cache."""
    path = write_scenario(tmp_path, EVERY_KERNEL)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba")}
    for name in ("fresh.db", "cached.db"):
        done = subprocess.run([sys.executable, "-m", "vbench", "run", str(path), "--db",
                               str(tmp_path / name), "--no-progress"], env=env,
                              capture_output=True, text=True, timeout=900, check=False)
        assert done.returncode == 0, done.stderr[-3000:]
    assert any((tmp_path / "numba").rglob("*.nbc"))
    fresh = snapshot(tmp_path / "fresh.db", artifacts=True)
    cached = snapshot(tmp_path / "cached.db", artifacts=True)
    assert len(fresh) == 4 and "artifact/controller_state" in fresh["aec", "tilt", 0][1]
    assert fresh == cached
