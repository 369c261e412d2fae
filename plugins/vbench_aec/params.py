"""Every hyperparameter of the intrinsically motivated coder, with the defaults of
docs/model.md (the paper's, and the original code's where the paper is silent)."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, model_validator

from vbench.api import AddedLater, Params, StartsFrom


class AECParams(Params):
    """Parameters of the active efficient coding controller (Lonini et al. 2013)."""

    # sparse coding (paper 2.1.2), one model per scale
    bases: int = Field(288, ge=1, le=4096, description="basis functions per scale")
    pursuit_steps: int = Field(10, ge=1, le=64,
                               description="matching pursuit steps (non-zero coefficients)")
    basis_rate: float = Field(0.25, ge=0.0, le=10.0,
                              description="eta of Phi += eta E A^T / patches; the paper gives "
                                          "none (0.01 in the original code, 0.1-0.5 later); "
                                          "0.25 did best over 5 control seeds of 0.1, 0.25 "
                                          "and 0.5")
    freeze_bases: bool = Field(False, description="keep the bases fixed (the policy learns)")
    gram_refresh: int = Field(
        100, ge=1, le=100_000, description="recompute the Gram matrix exactly every this many "
        "basis updates, and follow the bases to first order in between (1: exact always)")
    # pre-processing (paper 2.1.1)
    patch_size: int = Field(8, ge=2, le=32, description="side of a patch, px")
    coarse_window: int = Field(128, ge=8, le=240, description="coarse central window, px")
    coarse_levels: int = Field(3, ge=0, le=6, description="pyramid reductions of the coarse "
                                                          "window (128 -> 16 px)")
    coarse_stride: int = Field(1, ge=1, description="coarse patch stride, px (reduced image)")
    fine_window: int = Field(72, ge=8, le=240, description="fine central window, px")
    fine_stride: int = Field(8, ge=1, description="fine patch stride, px")
    # natural actor-critic (paper 2.1.3; Bhatnagar et al. 2009, algorithm 3)
    actions_deg: tuple[float, ...] | None = Field(
        None, min_length=2, description="relative vergence actions, deg (default: the 11 of "
                                        "the paper)")
    inverse_temperature: float = Field(1.0, gt=0.0, le=1000.0,
                                       description="beta of the softmax policy (eq. 7)")
    average_reward_rate: float = Field(0.01, ge=0.0, le=1.0, description="g of J update")
    xi: float = Field(0.3, ge=0.0, le=1.0,
                      description="weight of the next state's value in delta = r - J + xi v.x "
                                  "- v.x' (the original code's xi; the reward is average-reward)")
    critic_rate: float = Field(0.4, ge=0.0, le=10.0, description="a_v")
    natural_rate: float = Field(0.4, ge=0.0, le=10.0, description="a_n (advantage weights w)")
    actor_rate: float = Field(0.4, ge=0.0, le=10.0, description="a_p")
    weight_decay: float = Field(0.01, ge=0.0, le=1.0, description="lambda of theta decay")
    actor_init: float = Field(0.4, ge=0.0, description="theta ~ U(-actor_init, actor_init)")
    critic_init: float = Field(0.05, ge=0.0, description="v ~ U(-critic_init, critic_init)")
    freeze_policy: bool = Field(False, description="keep the actor and critic fixed")
    # a variant beyond the paper (the 3-D scene's probe)
    foveal_sigma: Annotated[float | None, AddedLater()] = Field(
        None, gt=0.0, le=100.0,
        description="weigh each patch in the reward's reconstruction error and in the pooled "
                    "features by exp(-r^2 / 2 sigma^2), r its centre's distance from the "
                    "window's centre over the patch grid's half-width (None: every patch "
                    "alike, the paper; the bases still learn from every patch)")
    # state
    init_state: Annotated[str | None, StartsFrom()] = Field(
        None, description="a state file written by a previous run (controller_state); "
                          "'{seed}' in the path becomes the seed index")

    @model_validator(mode="after")
    def _check(self) -> AECParams:
        for name in ("coarse", "fine"):
            window, stride = getattr(self, f"{name}_window"), getattr(self, f"{name}_stride")
            reduced = -(-window // 2 ** self.coarse_levels) if name == "coarse" else window
            if reduced < self.patch_size:
                raise ValueError(f"the {name} window ({window} px, {reduced} after reduction) "
                                 f"is smaller than a patch ({self.patch_size} px)")
            if (reduced - self.patch_size) % stride:
                raise ValueError(f"{name}_stride {stride} does not tile the {name} window "
                                 f"({reduced} px) with {self.patch_size} px patches")
        if self.pursuit_steps > self.bases:
            raise ValueError("pursuit_steps cannot exceed the number of bases")
        return self
