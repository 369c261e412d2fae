"""A third-party vbench plugin: a controller that steps by a constant (and can misbehave)."""

from __future__ import annotations

import os

from pydantic import Field

from vbench import hookimpl
from vbench.api import Controller, ControllerContext, ControllerRegistrar, Params, StereoFrame


class SteadyParams(Params):
    step_deg: float = Field(0.0, ge=-8.0, le=8.0, description="vergence change every step")
    crash_at: int | None = Field(None, ge=1, description="raise at this step (for tests)")
    die_at: int | None = Field(None, ge=1, description="kill the process at this step")


class Steady(Controller):
    """Looks at a small window and moves the eyes by a constant step."""

    observation_size = (8, 8)

    def __init__(self, params: SteadyParams, context: ControllerContext) -> None:
        self.params = params
        self.steps = 0

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        self.steps += 1
        if self.params.crash_at == self.steps:
            raise RuntimeError(f"steady controller crashed on purpose at step {self.steps}")
        if self.params.die_at == self.steps:
            os._exit(3)
        return self.params.step_deg


@hookimpl
def vbench_register_controllers(register: ControllerRegistrar) -> None:
    register("steady", Steady, params=SteadyParams,
             description="moves by a constant step (a third-party example)")
