"""scenarios/icub_sim.toml against `vbench icub sim`: through YARP as directly on planar.

The trained AEC and the correlation baseline are tested on the same stimuli through the
icub backend (the shared sim, which renders with planar) and directly on planar; their
test medians must agree within 0.05 deg. Shortened: one seed, fewer test iterations.
The AEC starts from the control scenario's state if this checkout has it, or from a short
training run here (a fresh clone, CI).
"""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

from icub_rig import Sim, YarpNetwork, vbench
from support import SCENARIOS, robot_matches_planar

TEST_ITERATIONS = 400
TOLERANCE_DEG = 0.05


def test_the_icub_sim_scenario_matches_the_planar_backend_within_005_deg(
        shared_sim: Sim, yarp_network: YarpNetwork, tmp_path: Path,
        aec_states: tuple[Path, str]) -> None:
    states, origin = aec_states
    db = tmp_path / "r.db"
    started = time.monotonic()
    result = subprocess.run(yarp_network.netns.argv(vbench(
        "run", str(SCENARIOS / "icub_sim.toml"), "--db", str(db), "--no-progress",
        "--set", "scenario.seeds=1",
        "--set", f"protocol.test.iterations={TEST_ITERATIONS}",
        "--set", f"controllers.aec.params.init_state={states}/seed{{seed}}/controller_state")),
        env=yarp_network.env, capture_output=True, text=True, timeout=400)
    elapsed = time.monotonic() - started
    assert result.returncode == 0, result.stdout + result.stderr
    print(f"AEC from {origin}; {TEST_ITERATIONS} test iterations per job, whole run "
          f"{elapsed:.1f} s")
    robot_matches_planar(db, "icub_sim", "yarp", "YARP", TEST_ITERATIONS, TOLERANCE_DEG)
