"""The policy controller: the kit's checks, and vbench scoring what the env trained."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="needs the extra [gym]: pip install -e '.[gym]'")


import gymnasium as gym

import vbench.gym  # noqa: F401 - registers the envs
from vbench._engine.job_run import run_job
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry
from vbench.errors import ComponentError
from vbench.testing import check_controller

REPO = Path(__file__).resolve().parents[2]
LAYOUT: dict[str, Any] = {"window": 64, "levels": 1}
TEST_ONLY = ["protocol.test.iterations=60", "protocol.test.texture_period=20"]


@pytest.fixture(scope="module")
def sb3_model(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An untrained PPO model of the 64 px, once-reduced layout (saved, not learned)."""
    from stable_baselines3 import PPO

    env = gym.make("vbench/Vergence-v0", **LAYOUT)
    model = PPO("MlpPolicy", env, seed=0, device="cpu", n_steps=64, batch_size=64)
    path = tmp_path_factory.mktemp("policy") / "ppo.zip"
    model.save(path)
    return path


@pytest.mark.parametrize("params", [
    {"function": "vbench_policy.reference:hold"},
    {"function": "vbench_policy.reference:brighter_right", "action": "continuous",
     "observation": "multiscale", "levels": 3},
])
def test_the_policy_controller_passes_the_kit(params: dict[str, Any]) -> None:
    report = check_controller("policy", params=params)
    assert "acts finitely" in report.passed and "one seed, one sequence" in report.passed


def test_a_saved_sb3_model_passes_the_kit(sb3_model: Path) -> None:
    report = check_controller("policy", params={"sb3_model": str(sb3_model), **LAYOUT})
    assert "acts finitely" in report.passed and "one seed, one sequence" in report.passed


def test_vbench_scores_the_model_on_the_frames_the_env_shows(registry: Registry,
                                                              sb3_model: Path,
                                                              tmp_path: Path) -> None:
    """The test errors vbench records equal those of a test-phase rollout in the env."""
    from stable_baselines3 import PPO

    scenario = load_scenario(REPO / "scenarios" / "ppo.toml", registry, overrides=[
        *TEST_ONLY, f"controllers.ppo.params.sb3_model={sb3_model}",
        "controllers.ppo.params.window=64", "controllers.ppo.params.levels=1"])
    job = next(job for job in scenario.jobs() if job.label == "ppo")
    result = run_job(job, registry=registry)
    model = PPO.load(sb3_model, device="cpu")
    env = gym.make("vbench/Vergence-v0", **LAYOUT, phase="test",
                   protocol={"test": {"iterations": 60, "texture_period": 20}})
    errors = []
    observation, info = env.reset(seed=0)
    for _stimulus in range(6):
        for _ in range(10):
            errors.append(info["error_deg"])
            action, _ = model.predict(observation, deterministic=True)
            observation, _, _, truncated, info = env.step(action)
        assert truncated
        observation, info = env.reset()
    np.testing.assert_allclose(result.series["test/error"], errors, atol=1e-5)


def test_policy_errors_are_clear(registry: Registry, tmp_path: Path) -> None:
    spec = registry.get("controller", "policy")
    with pytest.raises(ValueError, match="not both"):
        spec.validate({"function": "vbench_policy.reference:hold", "sb3_model": "m.zip"})
    with pytest.raises(ValueError, match="module:function"):
        spec.validate({"function": "no_colon"})
    scenario = load_scenario(REPO / "scenarios" / "ppo.toml", registry, overrides=[
        *TEST_ONLY, f"controllers.ppo.params.sb3_model={tmp_path / 'absent.zip'}"])
    job = next(job for job in scenario.jobs() if job.label == "ppo")
    with pytest.raises(ComponentError, match="no such file"):
        run_job(job, registry=registry)
