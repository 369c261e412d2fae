"""scenarios/ros2_sim.toml against `vbench ros2 sim`: through ROS 2 as directly on planar.

The trained AEC and the correlation baseline are tested on the same stimuli through the
ros2 backend (the shared sim, which renders with planar) and directly on planar; their
test medians must agree within 0.05 deg. Shortened: one seed, 200 test iterations,
the sim's domain. The AEC starts as in the icub scenario's test (support.aec_start_state).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from ros2_rig import HeadSim
from support import SCENARIOS, robot_matches_planar

TEST_ITERATIONS = 200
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
    print(f"AEC from {origin}; {TEST_ITERATIONS} test iterations per job, whole run "
          f"{elapsed:.1f} s")
    robot_matches_planar(db, "ros2_sim", "ros2", "ROS 2", TEST_ITERATIONS, TOLERANCE_DEG)
