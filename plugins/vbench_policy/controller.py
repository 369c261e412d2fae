"""The ``policy`` controller: any policy over the environment's observation, scored by vbench.

A policy is a function of the observation (``function = "module:function"``) or a saved
Stable-Baselines3 model (``sb3_model = "model.zip"``, loaded on first use; stochastic in
training, deterministic in testing). Its action is an index into the paper's 11 actions
(``action = "discrete"``) or a change in degrees (``"continuous"``, clipped to +-8).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vbench.api import (
    PAPER_ACTIONS_DEG,
    ComponentError,
    Controller,
    ControllerContext,
    StereoFrame,
)
from vbench.observation_layout import Layout, Observation
from vbench_policy.params import PolicyParams
from vbench_policy.safe_load import MAX_ACTION_DEG, load_weights_only

Policy = Callable[[Observation, bool], Any]


class PolicyController(Controller):
    """Builds the env's observation from the frame and asks the policy for an action."""

    def __init__(self, params: PolicyParams, context: ControllerContext) -> None:
        self.params = params
        self.observation_size = (params.window, params.window)
        self.actions = np.asarray(PAPER_ACTIONS_DEG, dtype=np.float64)
        self.layout = Layout(params.observation, params.window, params.levels,
                             params.fine_window)
        self.rng = context.rng
        self.training = True
        self._policy: Policy | None = None
        self._last = 0.0

    @classmethod
    def from_params(cls, params: PolicyParams, context: ControllerContext) -> PolicyController:
        return cls(params, context)

    def set_training(self, training: bool) -> None:
        self.training = training

    def observation(self, frame: StereoFrame) -> Observation:
        """The observation the env would give for ``frame``."""
        return self.layout.observe(frame)

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        policy = self._policy or self._load()
        self._last = self._degrees(policy(self.observation(frame), not self.training))
        return self._last

    def diagnostics(self) -> Mapping[str, float]:
        return {"command_deg": self._last}

    def _degrees(self, action: Any) -> float:
        values = np.asarray(action).reshape(-1)
        if values.size != 1:
            raise ComponentError(f"policy: expected one action, got shape {np.shape(action)}")
        if self.params.action == "discrete":
            index = int(values[0])
            if index != values[0] or not 0 <= index < self.actions.size:
                raise ComponentError(f"policy: action {values[0]!r} is not an index in "
                                     f"0..{self.actions.size - 1}")
            return float(self.actions[index])
        value = float(values[0])
        if not math.isfinite(value):
            raise ComponentError(f"policy: the action {value} deg is not finite")
        return max(-MAX_ACTION_DEG, min(MAX_ACTION_DEG, value))

    # --- loading ---------------------------------------------------------------------

    def _load(self) -> Policy:
        p = self.params
        self._policy = _sb3(p, self.rng) if p.sb3_model else _function(p.function)
        return self._policy


def _function(reference: str) -> Policy:
    module_name, _, name = reference.partition(":")
    try:
        function = getattr(importlib.import_module(module_name), name)
    except (ImportError, AttributeError) as exc:
        raise ComponentError(f"policy: cannot import {reference}: {exc}") from None
    if not callable(function):
        raise ComponentError(f"policy: {reference} is not callable")

    def policy(observation: Observation, deterministic: bool) -> Any:
        return function(observation)

    return policy


def _sb3(params: PolicyParams, rng: np.random.Generator) -> Policy:
    """A saved model's ``predict``; its sampling in training seeded from ``rng``. Weights
    only unless ``trust_code`` (then SB3's loader, which unpickles the file)."""
    path, algorithm = str(params.sb3_model), params.sb3_algorithm
    try:
        sb3 = importlib.import_module("stable_baselines3")
        torch = importlib.import_module("torch")
    except ImportError:
        raise ComponentError("policy: sb3_model needs stable-baselines3 "
                             "(pip install 'vbench[rl]')") from None
    cls = getattr(sb3, algorithm, None)
    if cls is None:
        raise ComponentError(f"policy: stable_baselines3 has no algorithm {algorithm!r}")
    if not Path(path).is_file():
        raise ComponentError(f"policy: sb3_model: no such file: {path} (train one first, "
                             f"e.g. with examples/ppo_vergence.py)")
    if params.trust_code:
        try:
            model = cls.load(path, device="cpu")
        except (OSError, ValueError, KeyError) as exc:
            raise ComponentError(f"policy: cannot load {path} as {algorithm}: {exc}") from None
    else:
        model = load_weights_only(path, params, cls)

    def policy(observation: Observation, deterministic: bool) -> Any:
        if deterministic:
            action, _ = model.predict(observation, deterministic=True)
            return action
        with torch.random.fork_rng(devices=[]):  # the global stream stays untouched
            torch.manual_seed(int(rng.integers(2**62)))
            action, _ = model.predict(observation, deterministic=False)
        return action

    return policy
