"""Steps per second of vbench/Vergence-v0: one env, and a 4-env sync vector env.

Each env first steps through enough stimuli to have seen every training texture once
(the planar backend builds a texture's mipmap pyramid on first sight, ~50 ms), so the
figures are those of a long training run. A round is 100 env steps.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="needs the extra [gym]: pip install -e '.[gym]'")


import gymnasium as gym

import vbench.gym  # noqa: F401 - registers the envs

pytestmark = pytest.mark.slow

STEPS = 100
#: Steps that show each of the 24 training textures at least once (seed 0).
WARM_UP = 1500


def _run_single(env: gym.Env, actions: np.ndarray) -> None:  # type: ignore[type-arg]
    for action in actions:
        _, _, _, truncated, _ = env.step(int(action))
        if truncated:
            env.reset()


@pytest.mark.benchmark(group="gym")
@pytest.mark.parametrize("layout", [{}, {"levels": 2}], ids=["128px", "128px-levels2"])
def test_env_steps(benchmark, layout) -> None:  # type: ignore[no-untyped-def]
    env = gym.make("vbench/Vergence-v0", **layout)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 11, size=STEPS)
    _run_single(env, np.resize(actions, WARM_UP))
    benchmark(_run_single, env, actions)
    benchmark.extra_info["steps_per_round"] = STEPS
    env.close()


@pytest.mark.benchmark(group="gym")
def test_sync_vector_env_steps(benchmark) -> None:  # type: ignore[no-untyped-def]
    vec = gym.make_vec("vbench/Vergence-v0", num_envs=4, vectorization_mode="sync")
    vec.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 11, size=(STEPS // 4, 4))

    def run() -> None:
        for action in actions:
            vec.step(action)

    for _ in range(WARM_UP * 4 // STEPS):  # WARM_UP steps of each sub-env
        run()

    benchmark(run)
    benchmark.extra_info["steps_per_round"] = STEPS
    vec.close()
