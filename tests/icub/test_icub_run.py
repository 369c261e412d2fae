"""A short ``vbench run`` of the correlation baseline through the icub backend and the sim."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from icub_rig import Sim, YarpNetwork
from support import write_scenario

from vbench._engine.results import ResultStore

ITERATIONS = 40

SCENARIO = f"""
[scenario]
name = "icub_smoke"
seeds = 1
seed = 5

[backend]
name = "icub"
params = {{ speed_deg_s = 100.0, timeout_s = 5.0 }}

[protocol.train]
enabled = false

[protocol.test]
iterations = {ITERATIONS}

[[controllers]]
name = "correlation"
"""


def test_a_test_only_run_of_the_correlation_baseline_through_yarp(
        shared_sim: Sim, yarp_network: YarpNetwork, tmp_path: Path) -> None:
    scenario = write_scenario(tmp_path, SCENARIO)
    db = tmp_path / "r.db"
    started = time.monotonic()
    result = subprocess.run(
        yarp_network.netns.argv([sys.executable, "-m", "vbench", "run", str(scenario), "--db",
                                 str(db), "--no-progress"]),
        env=yarp_network.env, capture_output=True, text=True, timeout=150)
    elapsed = time.monotonic() - started
    assert result.returncode == 0, result.stdout + result.stderr
    with ResultStore(db) as store:
        (run,) = store.runs(scenario="icub_smoke")
        assert run.status == "finished"
        errors = store.series(run.id, "test/error")
        assert errors.shape == (ITERATIONS,)
        assert "test_median" in run.metrics
    print(f"{ITERATIONS} iterations through YARP in {elapsed:.1f} s (with start-up)")
