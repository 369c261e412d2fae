"""The random policy: each step, one of the actions uniformly at random."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from vbench.api import PAPER_ACTIONS_DEG, Controller, ControllerContext, Params, StereoFrame


class RandomPolicyParams(Params):
    """The action set to draw from (default: the paper's 11 actions)."""

    actions_deg: tuple[float, ...] | None = Field(
        None, min_length=1, description="relative vergence changes, deg (default: the paper's)")


class RandomPolicy(Controller):
    """Ignores the images; picks an action uniformly at random."""

    observation_size = None

    def __init__(self, actions_deg: tuple[float, ...], rng: np.random.Generator) -> None:
        self.actions = np.asarray(actions_deg, dtype=np.float64)
        self.rng = rng

    @classmethod
    def from_params(cls, params: RandomPolicyParams, context: ControllerContext) -> RandomPolicy:
        return cls(params.actions_deg or PAPER_ACTIONS_DEG, context.rng)

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        return float(self.actions[self.rng.integers(self.actions.size)])
