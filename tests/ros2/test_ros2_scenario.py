"""scenarios/ros2_sim.toml against `vbench ros2 sim`: through ROS 2 as directly on planar.

The trained AEC and the correlation baseline are tested on the same stimuli through the
ros2 backend (the shared sim, which renders with planar) and directly on planar; their
test medians must agree within 0.05 deg. Shortened: one seed, fewer test iterations,
the sim's domain. The AEC starts as in the icub scenario's test (support.aec_start_state).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from ros2_rig import HeadSim
from support import SCENARIOS

from vbench.results import ResultStore

TEST_ITERATIONS = 400
TOLERANCE_DEG = 0.05


def test_the_ros2_sim_scenario_matches_the_planar_backend_within_005_deg(
        shared_sim: HeadSim, tmp_path: Path,
        aec_states: tuple[Path, str]) -> None:
    states, origin = aec_states
    db = tmp_path / "r.db"
    started = time.monotonic()
    result = subprocess.run([
        sys.executable, "-m", "vbench", "run", str(SCENARIOS / "ros2_sim.toml"), "--db",
        str(db), "--no-progress", "--set", "scenario.seeds=1",
        "--set", f"protocol.test.iterations={TEST_ITERATIONS}",
        "--set", f"conditions.0.backend.params.domain_id={shared_sim.domain_id}",
        "--set", f"controllers.aec.params.init_state={states}/seed{{seed}}/controller_state"],
        capture_output=True, text=True, timeout=400)
    elapsed = time.monotonic() - started
    assert result.returncode == 0, result.stdout + result.stderr
    with ResultStore(db) as store:
        runs = {(run.condition, run.controller): run for run in store.runs(scenario="ros2_sim")}
        errors = {key: store.series(run.id, "test/error") for key, run in runs.items()}
    assert set(runs) == {(c, k) for c in ("ros2", "direct") for k in ("aec", "correlation")}
    assert all(run.status == "finished" for run in runs.values())
    print(f"AEC from {origin}; {TEST_ITERATIONS} test iterations per job, whole run "
          f"{elapsed:.1f} s")
    for controller in ("aec", "correlation"):
        ros2, direct = runs["ros2", controller], runs["direct", controller]
        through, plain = ros2.metrics["test_median"], direct.metrics["test_median"]
        assert ros2.duration_s is not None and direct.duration_s is not None
        print(f"{controller}: test median {through:.4f} deg through ROS 2, {plain:.4f} deg on "
              f"planar (difference {through - plain:+.4f}); "
              f"{TEST_ITERATIONS / ros2.duration_s:.1f} iterations/s through ROS 2 "
              f"({ros2.duration_s:.1f} s), {TEST_ITERATIONS / direct.duration_s:.0f} directly")
        apart = np.abs(errors["ros2", controller] - errors["direct", controller])
        print(f"  per iteration: the errors differ by {float(apart.max()):.4f} deg at most, "
              f"{float(np.mean(apart > 1e-3)):.0%} of iterations by more than 0.001 deg")
        assert abs(through - plain) <= TOLERANCE_DEG, (controller, through, plain)
