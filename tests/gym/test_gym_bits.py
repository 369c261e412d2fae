"""The env's rollouts bit for bit: observations, rewards and infos of rollouts through
onsets, offsets, a ramp, early resets and past the end of the job's schedule, against
tests/data/stepper/gym.json, which the env before the protocol stepper wrote
(``python tests/gym/test_gym_bits.py --write``; rewrite it only when a change means to
change the rollouts)."""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="needs the extra [gym]: pip install -e '.[gym]'")

import gymnasium as gym

import vbench.gym  # noqa: F401  (registers the ids)

EXPECTED = Path(__file__).resolve().parent.parent / "data" / "stepper" / "gym.json"
INSULTS = [
    {"name": "tilt", "ramp": {"param": "angle", "values": [0.0, 3.0], "iterations": [30, 90]}},
    {"name": "pan", "params": {"angle": 2.0}, "onset": 45, "offset": 125},
]
PROTOCOL = {"train": {"iterations": 150}, "test": {"iterations": 60, "texture_period": 20}}
ROLLOUTS: dict[str, dict[str, Any]] = {
    "train-discrete": {"perturbations": INSULTS, "episode_stimuli": 3},
    "test-discrete": {"perturbations": INSULTS, "phase": "test", "episode_stimuli": 2},
    "train-continuous": {"perturbations": INSULTS, "action": "continuous"},
    "train-intrinsic": {"perturbations": INSULTS, "reward": "intrinsic", "window": 64,
                        "intrinsic": {"params": {"bases": 32, "pursuit_steps": 4}}},
    "train-intrinsic-shared-eyes": {"perturbations": INSULTS, "reward": "intrinsic",
                                    "intrinsic": {"params": {"bases": 32,
                                                             "pursuit_steps": 4}}},
}
STEPS, EARLY_RESET_EVERY = 260, 47


def digest(value: Any) -> str:
    return hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest()


def exact(info: dict[str, Any]) -> dict[str, Any]:
    return {key: float(value).hex() if isinstance(value, float) else value
            for key, value in sorted(info.items())}


def rollout(kwargs: dict[str, Any]) -> list[Any]:
    """Seeded steps, an early reset now and then, truncations reset as they come."""
    env = gym.make("vbench/Vergence-v0", protocol=PROTOCOL, **kwargs)
    env.action_space.seed(4)
    observation, info = env.reset(seed=2)
    out: list[Any] = [digest(observation), exact(info)]
    for step in range(1, STEPS):
        observation, reward, _, truncated, info = env.step(env.action_space.sample())
        out += [digest(observation), float(reward).hex(), exact(info)]
        if truncated or step % EARLY_RESET_EVERY == 0:
            observation, info = env.reset()
            out += [digest(observation), exact(info)]
    env.close()
    return out


def summary(values: list[Any]) -> dict[str, Any]:
    """How many values a rollout gave, and their digest (``--write`` writes them)."""
    text = json.dumps(values, sort_keys=True)
    return {"values": len(values), "sha256": hashlib.sha256(text.encode()).hexdigest()}


@pytest.mark.parametrize("name", sorted(ROLLOUTS))
def test_the_rollouts_match_the_env_before_the_stepper(name: str) -> None:
    expected = json.loads(EXPECTED.read_text(encoding="utf-8"))[name]
    assert summary(rollout(ROLLOUTS[name])) == expected


if __name__ == "__main__" and sys.argv[1:] == ["--write"]:
    found = {name: summary(rollout(kwargs)) for name, kwargs in ROLLOUTS.items()}
    EXPECTED.write_text(json.dumps(found, indent=1) + "\n", encoding="utf-8")
