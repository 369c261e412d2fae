"""From a measured disparity to a vergence command, as a calibrated controller would.

A baseline measures the horizontal disparity d (px) of the fovea: the right view of
the fixated point lies d px to the right of the left view (d < 0 when the eyes
under-converge). With the focal length it believes in, the vergence change that nulls
it is -2 atan(d / 2 f). A gain, a per-step limit, an optional snap to the AEC's action
set and a confidence threshold (under which the controller holds still) complete it.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from vbench.api import COMMAND_PROBE, PAPER_ACTIONS_DEG, Controller, Params, StereoFrame


class CommandParams(Params):
    """What every classical baseline shares: its calibration belief and its command law."""

    focal_px: float = Field(257.0, gt=0.0, le=10_000.0,
                            description="the focal length the controller believes in, px")
    gain: float = Field(1.0, gt=0.0, le=2.0, description="fraction of the estimate applied")
    max_step_deg: float = Field(8.0, gt=0.0, le=20.0, description="largest change per step")
    min_confidence: float = Field(0.3, ge=0.0, le=1.0,
                                  description="hold still when the match is weaker")
    quantize: bool = Field(False, description="snap each command to the nearest of the "
                                              "AEC's 11 actions (like-for-like)")


class VergenceCommand:
    """Turns (disparity, confidence) into a relative vergence change in degrees."""

    def __init__(self, params: CommandParams,
                 actions_deg: tuple[float, ...] = PAPER_ACTIONS_DEG) -> None:
        self.params = params
        self.actions = np.asarray(actions_deg, dtype=np.float64)

    def __call__(self, disparity_px: float, confidence: float) -> float:
        p = self.params
        if not math.isfinite(disparity_px) or confidence < p.min_confidence:
            return 0.0
        change = -p.gain * math.degrees(2.0 * math.atan(disparity_px / (2.0 * p.focal_px)))
        change = max(-p.max_step_deg, min(p.max_step_deg, change))
        if p.quantize:
            change = float(self.actions[int(np.argmin(np.abs(self.actions - change)))])
        return change


class DisparityController(Controller):
    """A calibrated baseline: measure the fovea's disparity, command what nulls it."""

    command: VergenceCommand
    last_confidence: float = 0.0

    @abstractmethod
    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(horizontal disparity px, confidence of the match) of the fovea."""

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        disparity, self.last_confidence = self.disparity(frame)
        return self.command(disparity, self.last_confidence)

    def diagnostics(self) -> Mapping[str, float]:
        return {"confidence": self.last_confidence}

    def probe(self, frame: StereoFrame) -> Mapping[str, float]:
        """The measured disparity, its confidence and the command they give."""
        disparity, confidence = self.disparity(frame)
        return {"disparity_px": disparity, "confidence": confidence,
                COMMAND_PROBE: self.command(disparity, confidence)}
