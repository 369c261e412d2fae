"""Rewards: minus the vergence error, or a coder's intrinsic reward (the AEC's).

The intrinsic reward is minus the sum of the reconstruction errors a coder reports
(every ``error_*`` value of its diagnostics or probe; the AEC's ``error_coarse`` and
``error_fine``). The coder is any registered controller (``aec`` by default) built with
the given params (e.g. ``init_state`` to start from a stored state; ``{seed}`` in its
path becomes the seed index). With
``learn=True`` its bases learn from every frame the agent sees (the controller acts in
training mode, its policy frozen, and its action is ignored); with ``learn=False`` it
is frozen and only probed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from vbench._engine import startfiles
from vbench._host.plugins import Registry
from vbench.api import ComponentError, Controller, ControllerContext, StereoFrame

RewardKind = Literal["error", "intrinsic"]
ERROR_PREFIX = "error_"


@dataclass(frozen=True)
class IntrinsicConfig:
    """The coder of the intrinsic reward: a registered controller and its params."""

    coder: str = "aec"
    params: Mapping[str, Any] = field(default_factory=dict)
    learn: bool = True

    @classmethod
    def parse(cls, value: Mapping[str, Any] | None) -> IntrinsicConfig:
        raw = dict(value or {})
        unknown = sorted(set(raw) - {"coder", "params", "learn"})
        if unknown:
            raise TypeError(f"intrinsic: unknown keys {unknown} (expected coder, params, learn)")
        return cls(**raw)


class IntrinsicReward:
    """Minus a coder's summed reconstruction errors of each frame."""

    def __init__(self, config: IntrinsicConfig, registry: Registry,
                 seed: np.random.SeedSequence, seed_index: int) -> None:
        spec = registry.get("controller", config.coder)
        params = dict(config.params)
        if config.learn and "freeze_policy" in spec.params.model_fields:
            params["freeze_policy"] = True
        validated = spec.parse(params, f"intrinsic.params ({config.coder})")
        validated = startfiles.for_seed(validated, seed_index)  # '{seed}' in a start path
        context = ControllerContext(np.random.default_rng(seed), seed, seed_index)
        built = spec.build(validated, context)
        if not isinstance(built, Controller) or built.observation_size is None:
            raise ComponentError(f"intrinsic: '{config.coder}' is not a controller that "
                                 f"looks at the images")
        self.coder: Controller = built
        self.learn = config.learn
        self.coder.set_training(self.learn)

    @property
    def frame_size(self) -> tuple[int, int]:
        assert self.coder.observation_size is not None
        return self.coder.observation_size

    def __call__(self, frame: StereoFrame, new_stimulus: bool) -> float:
        if self.learn:
            self.coder.act(frame, new_stimulus)
            report = self.coder.diagnostics()
        else:
            report = self.coder.probe(frame)
        errors = [float(value) for key, value in report.items() if key.startswith(ERROR_PREFIX)]
        if not errors:
            raise ComponentError(f"intrinsic: '{type(self.coder).__name__}' reports no "
                                 f"{ERROR_PREFIX}* reconstruction errors")
        return -sum(errors)
