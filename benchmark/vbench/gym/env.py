"""VergenceEnv: vbench's vergence task as a Gymnasium environment.

A thin adapter: it drives the :class:`~vbench._engine.stepper.ProtocolStepper` that
:func:`vbench._engine.protocol.run_phase` drives (on a new stimulus: set texture and depth, reset
the vergence; the insults' schedules; observe; act; move the eyes, clipped) with the
agent's actions, and maps its state to observations, rewards and infos. So
``reset(seed=i)`` shows the stimuli of the job of seed index ``i`` of the condition: the
training schedule by default, the shared test sequence with ``phase="test"``. An episode
is ``episode_stimuli`` stimuli of ``stimulus_period`` steps each; it ends truncated (the
task has no terminal state).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Literal, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from vbench._engine.job_run import build_components, job_seeds
from vbench._engine.jobs import ControllerChoice, JobSpec, SeedChoice
from vbench._engine.observation import Eyes
from vbench._engine.schema import PhaseConfig
from vbench._engine.stepper import ProtocolStepper
from vbench._engine.stimuli import StimulusStream
from vbench._host.plugins import Registry, default_registry
from vbench._host.textures import load_texture_set
from vbench.api import PAPER_ACTIONS_DEG, StereoFrame, TextureSet
from vbench.gym.blas import one_blas_thread
from vbench.gym.condition import PLACEHOLDER, resolve_condition
from vbench.gym.rewards import IntrinsicConfig, IntrinsicReward, RewardKind
from vbench.observation_layout import Layout, LayoutKind, Observation

#: The largest relative vergence change of the continuous action space, deg.
MAX_ACTION_DEG = 8.0
ActionKind = Literal["discrete", "continuous"]
Phase = Literal["train", "test"]


class VergenceEnv(gym.Env[Observation, Any]):
    """Verge on a textured plane from the two central windows (see docs/gym.md)."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(self, *, scenario: str | Path | None = None, condition: str | None = None,
                 backend: Mapping[str, Any] | None = None,
                 textures: Mapping[str, Any] | None = None,
                 protocol: Mapping[str, Any] | None = None,
                 perturbations: Sequence[Mapping[str, Any]] | None = None,
                 reward: RewardKind = "error", intrinsic: Mapping[str, Any] | None = None,
                 observation: LayoutKind = "stereo", window: int = 128, levels: int = 0,
                 fine_window: int = 72, action: ActionKind = "discrete",
                 phase: Phase = "train", episode_stimuli: int = 1,
                 render_mode: str | None = None) -> None:
        if reward not in ("error", "intrinsic"):
            raise ValueError(f"reward must be 'error' or 'intrinsic', got {reward!r}")
        if intrinsic is not None and reward != "intrinsic":
            raise ValueError("intrinsic= configures reward='intrinsic' only")
        if action not in ("discrete", "continuous"):
            raise ValueError(f"action must be 'discrete' or 'continuous', got {action!r}")
        if phase not in ("train", "test"):
            raise ValueError(f"phase must be 'train' or 'test', got {phase!r}")
        if episode_stimuli < 1:
            raise ValueError(f"episode_stimuli must be at least 1, got {episode_stimuli}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.registry: Registry = default_registry()
        job = resolve_condition(self.registry, scenario=scenario, condition=condition,
                                backend=backend, textures=textures, protocol=protocol,
                                perturbations=perturbations)
        random = self.registry.get("controller", PLACEHOLDER["name"])
        self.job: JobSpec = dataclasses.replace(
            job, controller=ControllerChoice(random.name, random.validate({})))
        self.layout = Layout(observation, window, levels, fine_window)
        self.phase: Phase = phase
        self.config: PhaseConfig = job.protocol.train if phase == "train" else job.protocol.test
        self.textures: TextureSet = load_texture_set(
            self.registry, job.textures.train if phase == "train" else job.textures.test)
        self.reward_kind: RewardKind = reward
        self.intrinsic_config = IntrinsicConfig.parse(intrinsic)
        self.action_kind: ActionKind = action
        self.episode_steps = episode_stimuli * self.config.stimulus_period
        self.render_mode = render_mode
        self.observation_space = self.layout.space()
        self.action_space: spaces.Space[Any] = (
            spaces.Discrete(len(PAPER_ACTIONS_DEG)) if action == "discrete" else
            spaces.Box(-MAX_ACTION_DEG, MAX_ACTION_DEG, shape=(1,), dtype=np.float32))
        self._actions = np.asarray(PAPER_ACTIONS_DEG, dtype=np.float64)
        self._stepper: ProtocolStepper | None = None
        self._eyes: Eyes | None = None
        self._coder_eyes: Eyes | None = None
        self._coder: IntrinsicReward | None = None
        self._clip_warned = False
        self._frame: StereoFrame | None = None
        self._done = True

    # --- the job's components and stimuli ------------------------------------------------

    def _start(self, seed_index: int) -> None:
        """Build the components of the job of ``seed_index`` and rewind its phase."""
        self.close()
        job = dataclasses.replace(self.job, seed=SeedChoice(self.job.seed.root, seed_index))
        parts = build_components(job, self.registry)
        scheduled = parts.eyes.scheduled
        self._eyes = Eyes(parts.backend, scheduled, self.layout.frame_size)
        seeds = job_seeds(job.seed.root, seed_index)
        if self.reward_kind == "intrinsic":
            self._coder = IntrinsicReward(self.intrinsic_config, self.registry,
                                          seeds.controller, seed_index)
            self._coder_eyes = (self._eyes if self._coder.frame_size == self.layout.frame_size
                                else Eyes(parts.backend, scheduled, self._coder.frame_size))
        training = self.phase == "train"
        stimuli = StimulusStream.drawn(self.config, self.textures, np.random.default_rng(
            seeds.schedule if training else seeds.test))
        self._stepper = ProtocolStepper(parts.backend, self._eyes, stimuli, training=training,
                                        other_eyes=[self._coder_eyes] if self._coder_eyes else [])

    # --- the Gymnasium API ---------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[Observation, dict[str, Any]]:
        """Start an episode on the next stimulus; ``seed=i``: on the first of job ``i``'s."""
        with one_blas_thread():
            return self._reset(seed, options)

    def _reset(self, seed: int | None, options: dict[str, Any] | None
               ) -> tuple[Observation, dict[str, Any]]:
        super().reset(seed=seed, options=options)
        if seed is not None or self._stepper is None:
            index = seed if seed is not None else int(self.np_random.integers(2**31))
            if index < 0:
                raise ValueError(f"seed must be a non-negative integer, got {seed}")
            self._start(index)
            self._seed_index = index
        self._step = 0
        self._done = False
        self._running().next_stimulus()
        self._frame = None
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[Observation, SupportsFloat, bool, bool,
                                         dict[str, Any]]:
        with one_blas_thread():
            return self._step_once(action)

    def _step_once(self, action: Any) -> tuple[Observation, SupportsFloat, bool, bool,
                                               dict[str, Any]]:
        if self._done:
            raise ResetNeeded("the episode has ended (truncated after "
                              f"{self.episode_steps} steps); call reset() before step()")
        stepper = self._running()
        stepper.command(self._action_deg(action))
        self._step += 1
        reward, after = self._reward(stepper.error_deg)
        truncated = self._step >= self.episode_steps
        # the step that ends an episode moves on too, its stimulus left to reset()
        if stepper.advance(show_stimulus=not truncated).view_changed:
            after = None
        self._frame = after
        self._done = truncated
        return self._observe(), float(reward), False, truncated, self._info()

    def _reward(self, error_deg: float) -> tuple[float, StereoFrame | None]:
        """The reward of the step just taken, and the frame after it if the intrinsic
        reward rendered it through the observation's eyes."""
        if self._coder is None:
            return -abs(error_deg), None
        assert self._coder_eyes is not None
        coder_frame = self._coder_eyes.observe()
        reward = self._coder(coder_frame, new_stimulus=False)
        return reward, coder_frame if self._coder_eyes is self._eyes else None

    def _running(self) -> ProtocolStepper:
        if self._stepper is None:
            raise ResetNeeded("call reset() before step()")
        return self._stepper

    def _action_deg(self, action: Any) -> float:
        """The relative vergence change of an action, deg."""
        if self.action_kind == "discrete":
            if not self.action_space.contains(action):
                raise ValueError(f"action must be an integer in 0..{len(self._actions) - 1} "
                                 f"(an index into vbench.api.PAPER_ACTIONS_DEG), got {action!r}")
            return float(self._actions[int(action)])
        values = np.asarray(action, dtype=np.float64).reshape(-1)
        if values.size != 1:
            raise ValueError(f"action must hold one value (deg), got shape {np.shape(action)}")
        value = float(values[0])
        if not math.isfinite(value):
            raise ValueError(f"action must be a finite vergence change in deg, got {value}")
        if abs(value) > MAX_ACTION_DEG:
            if not self._clip_warned:
                warnings.warn(f"action {value:g} deg is outside [-{MAX_ACTION_DEG:g}, "
                              f"{MAX_ACTION_DEG:g}]: clipped (warned once)", stacklevel=3)
                self._clip_warned = True
            value = max(-MAX_ACTION_DEG, min(MAX_ACTION_DEG, value))
        return value

    def _observe(self) -> Observation:
        assert self._eyes is not None
        if self._frame is None:
            self._frame = self._eyes.observe()
        return self.layout.observe(self._frame)

    def _info(self) -> dict[str, Any]:
        stepper = self._running()
        assert stepper.shown is not None
        return {"error_deg": stepper.error_deg, "target_deg": stepper.target_deg,
                "vergence_deg": stepper.backend.vergence_deg,
                "error_raw_deg": stepper.raw_error_deg, "depth_m": stepper.shown.depth_m,
                "texture": stepper.shown.texture.name, "stimulus": stepper.stimulus,
                "iteration": stepper.iteration, "seed_index": self._seed_index}

    def render(self) -> np.ndarray | None:
        """``rgb_array``: the left and right windows side by side, uint8 (H, 2W, 3)."""
        if self.render_mode is None:
            return None
        if self._eyes is None:
            raise ResetNeeded("call reset() before render()")
        frame = self._frame if self._frame is not None else self._eyes.observe()
        gray = np.clip(np.concatenate([frame.left, frame.right], axis=1), 0.0, 1.0)
        pixels = np.round(gray * 255.0).astype(np.uint8)
        return np.repeat(pixels[:, :, None], 3, axis=2)

    def close(self) -> None:
        if self._stepper is not None:
            self._stepper.backend.close()
        self._stepper = None
        self._eyes = self._coder_eyes = None
        self._coder = None
        self._frame = None
        self._done = True
