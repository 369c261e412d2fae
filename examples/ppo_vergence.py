"""Train Stable-Baselines3 PPO on vbench/Vergence-v0 (reward: minus the vergence error).

    python examples/ppo_vergence.py --out examples/models/ppo_vergence.zip   # 400k steps
    vbench run scenarios/ppo.toml      # scores it beside the correlation baseline

Measured on 2 CPU cores (docs/gym.md): 300k steps reach a test median of 2.1 deg, 400k
(10-16 minutes) 1.7 deg; the random policy scores 6.8.

The policy is an MLP over both central 128 px windows reduced twice by the Gaussian
pyramid (2 x 32 x 32); ``scenarios/ppo.toml`` gives the ``policy`` controller the same
layout. CPU only; needs ``pip install 'vbench[rl]'``.
"""

from __future__ import annotations

# isort: off
# vbench first: importing it pins NumPy's and PyTorch's kernels before they load
import vbench.gym  # noqa: F401 - registers vbench/Vergence-v0 and its variants
# isort: on
import argparse
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env

#: The observation layout the policy is trained on (scenarios/ppo.toml repeats it).
LAYOUT: dict[str, Any] = {"observation": "stereo", "window": 128, "levels": 2}


def train(env_id: str = "vbench/Vergence-v0", timesteps: int = 400_000, seed: int = 0,
          envs: int = 4, out: Path | None = None, **env_kwargs: Any) -> PPO:
    """PPO on ``envs`` copies of ``env_id`` (seeds ``seed`` .. ``seed + envs - 1``)."""
    torch.manual_seed(seed)
    torch.set_num_threads(1)
    vec = make_vec_env(env_id, n_envs=envs, seed=seed,
                       env_kwargs={**LAYOUT, "reward": "error", **env_kwargs})
    model = PPO("MlpPolicy", vec, n_steps=256, batch_size=256, n_epochs=5,
                learning_rate=3e-4, gamma=0.8, gae_lambda=0.9, ent_coef=0.003,
                policy_kwargs={"net_arch": [128, 64]}, seed=seed, device="cpu", verbose=0)
    model.learn(total_timesteps=timesteps)
    vec.close()
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        model.save(out)
    return model


def test_median(model: PPO, env_id: str = "vbench/Vergence-v0", **env_kwargs: Any) -> float:
    """The greedy test's median |error| (deg) at the last step of each test stimulus."""
    env = gym.make(env_id, **{**LAYOUT, **env_kwargs, "phase": "test"})
    unwrapped: Any = env.unwrapped
    stimuli = unwrapped.config.iterations // unwrapped.config.stimulus_period
    errors = []
    observation, info = env.reset(seed=0)
    for _ in range(stimuli):
        for _ in range(unwrapped.config.stimulus_period - 1):
            action, _ = model.predict(observation, deterministic=True)
            observation, _, _, _, info = env.step(action)
        errors.append(abs(info["error_deg"]))
        observation, info = env.reset()
    env.close()
    return float(np.median(errors))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="vbench/Vergence-v0")
    parser.add_argument("--timesteps", type=int, default=400_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--envs", type=int, default=4)
    parser.add_argument("--out", type=Path, default=Path("examples/models/ppo_vergence.zip"))
    args = parser.parse_args()
    started = time.perf_counter()
    model = train(args.env, args.timesteps, args.seed, args.envs, args.out)
    trained = time.perf_counter() - started
    print(f"trained {args.timesteps} steps in {trained:.0f} s -> {args.out}")
    print(f"test median |error|: {test_median(model, args.env):.2f} deg")


if __name__ == "__main__":
    main()
