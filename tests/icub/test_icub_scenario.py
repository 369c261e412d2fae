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

import numpy as np
from icub_rig import Sim, YarpNetwork, vbench
from support import SCENARIOS

from vbench.results import ResultStore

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
    with ResultStore(db) as store:
        runs = {(run.condition, run.controller): run for run in store.runs(scenario="icub_sim")}
        errors = {key: store.series(run.id, "test/error") for key, run in runs.items()}
    assert set(runs) == {(c, k) for c in ("yarp", "direct") for k in ("aec", "correlation")}
    assert all(run.status == "finished" for run in runs.values())
    print(f"AEC from {origin}; {TEST_ITERATIONS} test iterations per job, whole run "
          f"{elapsed:.1f} s")
    for controller in ("aec", "correlation"):
        yarp, direct = runs["yarp", controller], runs["direct", controller]
        through, plain = yarp.metrics["test_median"], direct.metrics["test_median"]
        assert yarp.duration_s is not None and direct.duration_s is not None
        rate = TEST_ITERATIONS / yarp.duration_s
        print(f"{controller}: test median {through:.4f} deg through YARP, {plain:.4f} deg on "
              f"planar (difference {through - plain:+.4f}); {rate:.1f} iterations/s through "
              f"YARP ({yarp.duration_s:.1f} s), {TEST_ITERATIONS / direct.duration_s:.0f} "
              f"directly")
        apart = np.abs(errors["yarp", controller] - errors["direct", controller])
        print(f"  per iteration: the errors differ by {float(apart.max()):.4f} deg at most, "
              f"{float(np.mean(apart > 1e-3)):.0%} of iterations by more than 0.001 deg")
        assert abs(through - plain) <= TOLERANCE_DEG, (controller, through, plain)
