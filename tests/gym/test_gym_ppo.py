"""A short PPO run (examples/ppo_vergence.py) learns to verge, as vbench scores it."""

from __future__ import annotations

import importlib.util
import time
from pathlib import Path
from types import ModuleType

import pytest
from support import require

from vbench._engine.job_run import run_job
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry

require("gymnasium", "gym")
require("stable_baselines3", "rl")  # looked up, not imported: torch loads in the test

REPO = Path(__file__).resolve().parents[2]
TIMESTEPS = 300_000
#: Measured (seed 0), test medians, on the env's one-BLAS-thread frames: 200k steps 2.68
#: deg, 300k 2.12 (10 min on 2 cores), 1.99 with PyTorch pinned to AVX2 (vbench.numerics;
#: unpinned, AVX-512 gave 13.9); the random policy 6.76. Diverging to 0 deg (the
#: blind policy) scores 3.21, the depths spanning 0.5-2 m; the bar is below it, so the
#: policy must use what it sees. (On the earlier frames: 100k 2.83 and 3.40 on two
#: machines, 200k 2.17, 400k 1.28.)
THRESHOLD_DEG = 3.0


def example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("ppo_vergence",
                                                  REPO / "examples" / "ppo_vergence.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_a_short_ppo_run_beats_the_random_policy(registry: Registry, tmp_path: Path) -> None:
    started = time.perf_counter()
    model_path = tmp_path / "ppo.zip"
    example().train(timesteps=TIMESTEPS, seed=0, out=model_path)
    trained = time.perf_counter() - started
    scenario = load_scenario(REPO / "scenarios" / "ppo.toml", registry,
                             overrides=[f"controllers.ppo.params.sb3_model={model_path}"])
    medians = {job.label: run_job(job, registry=registry).metrics["test_median"]
               for job in scenario.jobs() if job.label in ("ppo", "random")}
    print(f"PPO {TIMESTEPS} steps: trained in {trained:.0f} s; test medians {medians}")
    assert medians["random"] > 5.0
    assert medians["ppo"] < THRESHOLD_DEG
    assert medians["ppo"] < medians["random"] / 2
