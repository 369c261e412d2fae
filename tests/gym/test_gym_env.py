"""vbench.gym: the Gymnasium API, its checks, and the protocol it must reproduce."""

from __future__ import annotations

import dataclasses
import itertools
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

pytest.importorskip("gymnasium", reason="needs the extra [gym]: pip install -e '.[gym]'")


import gymnasium as gym
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env

import vbench.gym
from vbench._engine.job_run import build_components, job_seeds
from vbench._engine.jobs import SeedChoice
from vbench._engine.protocol import make_schedule, run_phase
from vbench._host.plugins import Registry
from vbench._host.textures import load_texture_set
from vbench.api import PAPER_ACTIONS_DEG, Controller, StereoFrame
from vbench.errors import ScenarioError
from vbench.gym import ENV_IDS, VergenceEnv
from vbench.gym.condition import resolve_condition

SHORT: dict[str, Any] = {"protocol": {"train": {"iterations": 200}, "test": {"iterations": 100}}}


def test_the_ids_are_registered_for_every_paper_insult() -> None:
    expected = {"vbench/Vergence-v0", "vbench/Vergence-blur1-v0", "vbench/Vergence-blur4-v0",
                "vbench/Vergence-blur16-v0", "vbench/Vergence-roll5-v0",
                "vbench/Vergence-roll15-v0", "vbench/Vergence-roll25-v0",
                "vbench/Vergence-tilt2-v0", "vbench/Vergence-tilt6-v0",
                "vbench/Vergence-tilt16-v0", "vbench/Vergence-pan2-v0",
                "vbench/Vergence-pan4-v0"}
    assert set(ENV_IDS) == expected
    assert expected <= set(gym.registry)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_passes_without_warnings(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)
        check_env(env.unwrapped)
        env.close()


@pytest.mark.parametrize("kwargs", [
    {"observation": "multiscale", "levels": 3},
    {"reward": "intrinsic", "intrinsic": {"params": {"bases": 32, "pursuit_steps": 4}}},
], ids=["multiscale", "intrinsic"])
def test_check_env_passes_for_the_other_layouts_and_rewards(kwargs: dict[str, Any]) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make("vbench/Vergence-v0", **kwargs).unwrapped)


def test_spaces_and_info() -> None:
    env = gym.make("vbench/Vergence-v0")
    assert env.observation_space == gym.spaces.Box(0.0, 1.0, (2, 128, 128), np.float32)
    assert env.action_space == gym.spaces.Discrete(11)
    observation, info = env.reset(seed=0)
    assert observation.dtype == np.float32 and observation.shape == (2, 128, 128)
    assert {"error_deg", "target_deg", "vergence_deg"} <= set(info)
    assert info["error_deg"] == pytest.approx(info["vergence_deg"] - info["target_deg"])
    hold = PAPER_ACTIONS_DEG.index(0.0)
    _, reward, terminated, truncated, after = env.step(hold)
    assert reward == pytest.approx(-abs(info["error_deg"]))
    assert after["vergence_deg"] == info["vergence_deg"] and not terminated and not truncated


def test_multiscale_and_reduced_layouts() -> None:
    env = gym.make("vbench/Vergence-v0", observation="multiscale", levels=3)
    observation, _ = env.reset(seed=1)
    assert observation["coarse"].shape == (2, 16, 16) and observation["fine"].shape == (2, 72, 72)
    assert observation in env.observation_space
    small = gym.make("vbench/Vergence-v0", window=64, levels=1)
    assert small.observation_space.shape == (2, 32, 32)


def test_the_policy_controller_observes_through_the_env_layout(registry: Registry) -> None:
    """The plugin hands its layout parameters to the env's own :class:`Layout`."""
    from vbench.api import ControllerContext

    rng = np.random.default_rng(0)
    frame = StereoFrame(rng.random((128, 128), dtype=np.float32),
                        rng.random((128, 128), dtype=np.float32))
    spec = registry.get("controller", "policy")
    for kind in ("stereo", "multiscale"):
        for levels in (0, 2, 3):
            params = spec.validate({"observation": kind, "levels": levels, "fine_window": 64})
            controller = spec.factory(params, ControllerContext(np.random.default_rng(0),
                                                                np.random.SeedSequence(0)))
            mine = vbench.gym.Layout(kind, 128, levels, 64).observe(frame)
            assert gym.utils.env_checker.data_equivalence(mine, controller.observation(frame),
                                                          exact=True)


class _Replay(Controller):
    """Plays a fixed sequence of actions and keeps every frame it is shown."""

    observation_size = (128, 128)

    def __init__(self, actions: list[float]) -> None:
        self.actions = iter(actions)
        self.frames: list[StereoFrame] = []

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        self.frames.append(frame)
        return next(self.actions)


@pytest.mark.parametrize("phase", ["train", "test"])
def test_reset_seed_walks_the_stimuli_of_the_job_with_that_seed(registry: Registry,
                                                                 phase: str) -> None:
    perturbations = [{"name": "tilt", "params": {"angle": 6.0}, "onset": 50}]
    seed_index = 3
    env = gym.make("vbench/Vergence-v0", **SHORT, perturbations=perturbations, phase=phase,
                   episode_stimuli=4)
    rng = np.random.default_rng(7)
    iterations = SHORT["protocol"][phase]["iterations"]
    actions = [int(a) for a in rng.integers(0, 11, size=iterations)]
    observations, errors = [], []
    observation, info = env.reset(seed=seed_index)
    for action in actions:
        observations.append(observation)
        errors.append(info["error_deg"])
        observation, _, _, truncated, info = env.step(action)
        if truncated:
            observation, info = env.reset()
    job = resolve_condition(registry, **SHORT, perturbations=perturbations)
    job = dataclasses.replace(job, seed=SeedChoice(job.seed.root, seed_index))
    parts = build_components(job, registry)
    seeds = job_seeds(job.seed.root, seed_index)
    config = job.protocol.train if phase == "train" else job.protocol.test
    textures = load_texture_set(registry, job.textures.train if phase == "train"
                                else job.textures.test)
    replay = _Replay([PAPER_ACTIONS_DEG[a] for a in actions])
    eyes = type(parts.eyes)(parts.backend, parts.eyes.scheduled, replay.observation_size)
    schedule = make_schedule(config, len(textures), np.random.default_rng(
        seeds.schedule if phase == "train" else seeds.test))
    with threadpool_limits(limits=1, user_api="blas"):  # as the env and every job run
        record = run_phase(parts.backend, eyes, replay, textures, schedule,
                           training=phase == "train")
    np.testing.assert_allclose(errors, record.errors, atol=1e-5)
    for observation, frame in zip(observations, replay.frames, strict=True):
        assert np.array_equal(observation, np.clip(np.stack([frame.left, frame.right]), 0, 1))


def test_same_seed_same_rollout_and_other_seed_other_stimuli() -> None:
    def rollout(seed: int) -> list[Any]:
        env = gym.make("vbench/Vergence-v0")
        env.action_space.seed(seed)
        out = [env.reset(seed=seed)[1]["target_deg"]]
        for _ in range(25):
            observation, reward, _, truncated, info = env.step(env.action_space.sample())
            out.append((float(observation.sum()), reward, info["error_deg"]))
            if truncated:
                out.append(env.reset()[1]["target_deg"])
        return out

    assert rollout(5) == rollout(5)
    assert rollout(5)[0] != rollout(6)[0]


def test_the_episode_is_one_stimulus_by_default_and_configurable() -> None:
    for stimuli in (1, 3):
        env = gym.make("vbench/Vergence-v0", episode_stimuli=stimuli)
        env.reset(seed=0)
        steps, truncated = 0, False
        while not truncated:
            _, _, terminated, truncated, _ = env.step(5)
            assert not terminated
            steps += 1
        assert steps == 10 * stimuli


def test_step_after_the_episode_ended_needs_a_reset() -> None:
    env = VergenceEnv()
    with pytest.raises(ResetNeeded, match="reset"):
        env.step(0)
    env.reset(seed=0)
    for _ in range(10):
        env.step(5)
    with pytest.raises(ResetNeeded, match="episode has ended"):
        env.step(5)
    env.reset()
    env.step(5)


def test_continuous_actions_are_clipped_once_with_a_warning_and_nan_is_rejected() -> None:
    env = gym.make("vbench/Vergence-v0", action="continuous")
    assert env.action_space == gym.spaces.Box(-8.0, 8.0, (1,), np.float32)
    _, info = env.reset(seed=0)
    with pytest.warns(UserWarning, match="clipped"):
        _, _, _, _, after = env.step(np.array([-30.0], np.float32))
    assert after["vergence_deg"] == pytest.approx(max(0.0, info["vergence_deg"] - 8.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.step(np.array([30.0]))  # warned once only
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan]))
    with pytest.raises(ValueError, match="one value"):
        env.step(np.array([1.0, 2.0]))


def test_a_discrete_action_out_of_range_is_rejected() -> None:
    env = gym.make("vbench/Vergence-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"0\.\.10"):
        env.step(11)


def test_bad_keyword_arguments_and_conditions_are_clear() -> None:
    with pytest.raises(TypeError, match="windw"):
        gym.make("vbench/Vergence-v0", windw=64)
    with pytest.raises(ValueError, match="reward must be"):
        gym.make("vbench/Vergence-v0", reward="pain")
    with pytest.raises(ScenarioError, match=r"backend\.name"):
        gym.make("vbench/Vergence-v0", backend={"name": "planr"})
    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "classic_tilt.toml"
    with pytest.raises(ScenarioError, match=r"no condition 'tilt3'.*did you mean"):
        gym.make("vbench/Vergence-v0", scenario=str(scenario), condition="tilt3")
    with pytest.raises(ScenarioError, match="choose one with condition="):
        gym.make("vbench/Vergence-v0", scenario=str(scenario))
    with pytest.raises(ScenarioError, match="not both"):
        gym.make("vbench/Vergence-tilt2-v0", scenario=str(scenario), condition="tilt2")


def test_a_scenario_condition_gives_its_insult() -> None:
    scenario = Path(__file__).resolve().parents[2] / "scenarios" / "classic_tilt.toml"
    env = gym.make("vbench/Vergence-v0", scenario=str(scenario), condition="tilt6")
    inline = gym.make("vbench/Vergence-tilt6-v0", protocol={"train": {"iterations": 10_000}})
    _, info_a = env.reset(seed=2)
    _, info_b = inline.reset(seed=2)
    # the scenario's root seed is 2013, the inline one's 0: other stimuli, same insult
    assert info_a["target_deg"] != info_b["target_deg"]
    unwrapped: Any = env.unwrapped
    assert [p.name for p in unwrapped.job.perturbations] == ["tilt"]
    assert unwrapped.job.seed.root == 2013


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_vector_envs_give_the_rollouts_of_single_envs(mode: str) -> None:
    seeds = [0, 1, 2, 3]
    actions = np.random.default_rng(1).integers(0, 11, size=(12, 4))
    vec = gym.make_vec("vbench/Vergence-v0", num_envs=4, vectorization_mode=mode)
    first, _ = vec.reset(seed=0)  # sub-env i: seed i
    rewards = [vec.step(step)[1] for step in actions]
    vec.close()
    for column, seed in enumerate(seeds):
        env = gym.make("vbench/Vergence-v0")
        observation, _ = env.reset(seed=seed)
        assert np.array_equal(first[column], observation)
        single = [env.step(int(step[column]))[1] for step in actions[:10]]
        env.reset()  # the vector env resets a finished episode on the next step
        single += [0.0] + [env.step(int(step[column]))[1] for step in actions[11:]]
        np.testing.assert_array_equal(np.asarray(rewards)[:, column], single)


def test_intrinsic_reward_is_minus_the_coders_reconstruction_error() -> None:
    small = {"bases": 32, "pursuit_steps": 4}
    for learn in (True, False):
        env = gym.make("vbench/Vergence-v0", reward="intrinsic",
                       intrinsic={"params": small, "learn": learn})
        env.reset(seed=0)
        rewards = [env.step(5)[1] for _ in range(3)]
        assert all(float(r) < 0 for r in rewards)
        coder: Any = env.unwrapped._coder  # type: ignore[attr-defined]
        assert coder.coder.params.freeze_policy is learn
    with pytest.raises(TypeError, match="unknown keys"):
        gym.make("vbench/Vergence-v0", reward="intrinsic", intrinsic={"lern": True})
    with pytest.raises(ValueError, match="intrinsic= configures"):
        gym.make("vbench/Vergence-v0", intrinsic={"learn": False})


def test_render_shows_both_windows() -> None:
    env = gym.make("vbench/Vergence-v0", render_mode="rgb_array")
    env.reset(seed=0)
    image = env.render()
    assert isinstance(image, np.ndarray)
    assert image.shape == (128, 256, 3) and image.dtype == np.uint8


def test_the_module_prefixed_id_imports_vbench_gym() -> None:
    env = gym.make("vbench.gym:vbench/Vergence-pan2-v0")
    assert isinstance(env.unwrapped, VergenceEnv)


def test_an_onset_skipped_by_an_early_reset_takes_effect_on_the_next_stimulus() -> None:
    env = gym.make("vbench/Vergence-v0", **SHORT,
                   perturbations=[{"name": "pan", "params": {"angle": 4.0}, "onset": 55}])
    _, info = env.reset(seed=0)
    for _ in range(5):
        assert info["error_deg"] == info["error_raw_deg"]  # the pan is not on yet
        for _ in range(10):
            env.step(5)
        _, info = env.reset()
    for _ in range(3):
        env.step(5)  # iteration 53: left before the onset at 55
    _, info = env.reset()
    assert info["iteration"] == 60 and info["error_deg"] != info["error_raw_deg"]


def test_the_intrinsic_coder_can_start_from_a_stored_state(registry: Registry,
                                                           tmp_path: Path) -> None:
    from vbench.api import ControllerContext

    small = {"bases": 32, "pursuit_steps": 4}
    spec = registry.get("controller", "aec")
    seed = np.random.SeedSequence(9)
    stored = spec.build(spec.validate(small), ControllerContext(np.random.default_rng(seed),
                                                                seed))
    stored.save_state(tmp_path / "seed0.npz")

    def rewards(params: dict[str, Any]) -> list[float]:
        env = gym.make("vbench/Vergence-v0", reward="intrinsic",
                       intrinsic={"params": params, "learn": False})
        env.reset(seed=0)
        return [float(env.step(5)[1]) for _ in range(3)]

    from_state = rewards({**small, "init_state": str(tmp_path / "seed{seed}.npz")})
    assert from_state == rewards({**small, "init_state": str(tmp_path / "seed0.npz")})
    assert from_state != rewards(small)


def test_an_offset_removes_the_insult_and_a_ramp_grows_it() -> None:
    """The env follows a schedule's offset and ramp as vbench's loop does."""
    pan = {"name": "pan", "params": {"angle": 4.0}, "onset": 20, "offset": 50}
    env = gym.make("vbench/Vergence-v0", **SHORT, perturbations=[pan], episode_stimuli=10)
    _, info = env.reset(seed=0)
    shifted = set()
    for _ in range(80):
        if info["error_deg"] != info["error_raw_deg"]:
            shifted.add(info["iteration"])
        _, _, _, _, info = env.step(5)
    assert shifted == set(range(20, 50))
    ramp = {"name": "pan", "params": {}, "ramp": {"param": "angle", "values": [0.0, 4.0],
                                                  "iterations": [0, 80]}}
    env = gym.make("vbench/Vergence-v0", **SHORT, perturbations=[ramp], episode_stimuli=10)
    _, info = env.reset(seed=0)
    shifts = []
    for step in range(80):
        if step % 10 == 0:
            shifts.append(info["error_raw_deg"] - info["error_deg"])
        _, _, _, _, info = env.step(5)
    assert shifts[0] == 0.0 and all(abs(b) > abs(a) for a, b in itertools.pairwise(shifts))


def test_frames_do_not_depend_on_the_process_s_blas_threads() -> None:
    """The env computes on one BLAS thread, as every job does (OpenBLAS's products give
    other bits on two), and leaves the process's own count as it found it."""
    from threadpoolctl import threadpool_info

    def frames(threads: int) -> tuple[list[bytes], list[int]]:
        with threadpool_limits(limits=threads, user_api="blas"):
            env = gym.make("vbench/Vergence-v0", levels=1)
            env.action_space.seed(1)
            out = [env.reset(seed=2)[0].tobytes()]
            for _ in range(30):
                observation, _, _, truncated, _ = env.step(env.action_space.sample())
                out.append(observation.tobytes())
                if truncated:
                    out.append(env.reset()[0].tobytes())
            counts = [entry["num_threads"] for entry in threadpool_info()
                      if entry["user_api"] == "blas"]
        return out, counts

    gym.make("vbench/Vergence-v0", levels=1).reset(seed=0)  # every library loaded first
    one, counts_one = frames(1)
    two, counts_two = frames(2)
    assert one == two
    assert set(counts_one) == {1} and set(counts_two) == {2}
