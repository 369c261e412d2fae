"""The parameters of the ``policy`` controller: which policy, and how it sees."""

from __future__ import annotations

import re
from typing import Literal

from pydantic import Field, model_validator

from vbench.api import Params

FUNCTION_PATTERN = r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$"


class PolicyParams(Params):
    """A policy (a function or a saved Stable-Baselines3 model) and its observation layout.

    The layout must be the one the policy was trained on: the keyword arguments
    ``observation``, ``window``, ``levels``, ``fine_window`` and ``action`` of
    ``gymnasium.make("vbench/Vergence-v0", ...)``.
    """

    function: str = Field(
        "vbench_policy.reference:hold",
        description="'module:function' taking the observation, returning an action (an "
                    "index into the paper's actions, or deg); default: hold still")
    sb3_model: str | None = Field(None, description="a saved Stable-Baselines3 model (.zip), "
                                                    "loaded on first use (a missing file fails "
                                                    "the job then, not the validation)")
    sb3_algorithm: str = Field("PPO", pattern=r"^[A-Z][A-Za-z0-9]*$",
                               description="the stable_baselines3 class that saved it")
    # both added after runs were published: left out of a job's key while at their default
    sb3_policy: str | None = Field(
        None, pattern=r"^[A-Z][A-Za-z0-9]*$", exclude_if=lambda value: value is None,
        description="the algorithm's policy the weights are loaded into (default: MlpPolicy "
                    "for the stereo observation, MultiInputPolicy for multiscale)")
    trust_code: bool = Field(
        False, exclude_if=lambda value: value is False,
        description="load sb3_model with Stable-Baselines3's own loader, which unpickles the "
                    "file's fields and so runs any code in them: only for a file you trust "
                    "(default: the weights only, no unpickling)")
    observation: Literal["stereo", "multiscale"] = Field(
        "stereo", description="the env's observation layout")
    window: int = Field(128, ge=1, le=240, description="the (coarse) central window, px")
    levels: int = Field(0, ge=0, le=6, description="pyramid reductions of the window")
    fine_window: int = Field(72, ge=1, le=240, description="multiscale: the fine window, px")
    action: Literal["discrete", "continuous"] = Field(
        "discrete", description="discrete: an index into vbench.api.PAPER_ACTIONS_DEG; "
                                "continuous: deg, clipped to [-8, 8]")

    @model_validator(mode="after")
    def _check(self) -> PolicyParams:
        if self.sb3_model is not None and "function" in self.model_fields_set:
            raise ValueError("give one of function ('module:function') and sb3_model (a saved "
                             "model's .zip), not both")
        if not re.match(FUNCTION_PATTERN, self.function):
            raise ValueError(f"function must read 'module:function', got {self.function!r}")
        if self.observation == "multiscale" and self.fine_window > self.window:
            raise ValueError(f"fine_window ({self.fine_window}) exceeds window ({self.window})")
        return self
