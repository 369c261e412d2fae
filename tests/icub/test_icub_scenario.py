"""scenarios/icub_sim.toml against `vbench icub sim`: through YARP as directly on planar.

The trained AEC and the correlation baseline are tested on the same stimuli through the
icub backend (the shared sim, which renders with planar) and directly on planar; their
test medians must agree within 0.05 deg. Shortened: one seed, fewer test iterations.
The AEC starts from the control scenario's state if this checkout has it, or from a short
training run here (a fresh clone, CI).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from icub_rig import Sim, YarpNetwork, vbench
from support import REPO, SCENARIOS, write_scenario

from vbench.results import ResultStore

TEST_ITERATIONS = 400
TOLERANCE_DEG = 0.05
CONTROL_STATE = REPO / "results" / "artifacts" / "control" / "default" / "aec" / "seed0" \
    / "controller_state"
TRAINING = """
[scenario]
name = "icub_aec"
seeds = 1
seed = 2013

[protocol.train]
iterations = 6000

[protocol.test]
enabled = false

[[controllers]]
name = "aec"
"""


def _aec_state(tmp_path: Path) -> tuple[Path, str]:
    """A folder holding seed0/controller_state, and where it came from."""
    states = tmp_path / "states"
    (states / "seed0").mkdir(parents=True)
    if CONTROL_STATE.is_file():
        shutil.copy(CONTROL_STATE, states / "seed0" / "controller_state")
        return states, "the control scenario's learned state (seed 0)"
    db = tmp_path / "train" / "r.db"
    scenario = write_scenario(tmp_path, TRAINING, "train.toml")
    result = subprocess.run([sys.executable, "-m", "vbench", "run", str(scenario), "--db",
                             str(db), "--no-progress"], capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    trained = db.parent / "artifacts" / "icub_aec" / "default" / "aec" / "seed0"
    shutil.copy(trained / "controller_state", states / "seed0" / "controller_state")
    return states, "6,000 iterations of training on planar (no control state here)"


def test_the_icub_sim_scenario_matches_the_planar_backend_within_005_deg(
        shared_sim: Sim, yarp_network: YarpNetwork, tmp_path: Path) -> None:
    states, origin = _aec_state(tmp_path)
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
