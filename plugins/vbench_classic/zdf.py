"""Zero-disparity filter, virtual-horopter form (after Coombs and Brown; Rougeaux et al.).

For each candidate horizontal shift of the right image, the pixels of the fovea whose
left and right values agree (|L - R| below a fraction of the fovea's contrast) and that
carry texture (a local gradient) count, weighted by a Gaussian centred on the fixation
point; the shift that makes most of the centre match is the disparity. The controller
holds when no shift stands out from the others (a textureless or ambiguous view).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from vbench.api import ControllerContext, StereoFrame
from vbench_classic.command import CommandParams, DisparityController, VergenceCommand
from vbench_classic.correlation import peak


class ZDFParams(CommandParams):
    window: int = Field(64, ge=8, le=240, description="side of the fovea, px")
    search: int = Field(64, ge=1, le=150, description="largest shift tried, px")
    tolerance: float = Field(0.1, gt=0.0, le=2.0,
                             description="|L - R| that still matches, in fovea std units")
    centre_sigma: float = Field(16.0, gt=0.0, description="sigma of the centre weighting, px")
    min_confidence: float = Field(0.1, ge=0.0, le=1.0,
                                  description="hold when the best shift beats the median "
                                              "shift's score by less")


class ZeroDisparityFilter(DisparityController):
    """Virtual horopter: pick the shift under which the fovea's centre matches best."""

    def __init__(self, params: ZDFParams, context: ControllerContext) -> None:
        self.params = params
        self.command = VergenceCommand(params)
        self.observation_size = (params.window + 2 * params.search, params.window)
        axis = np.arange(params.window) - (params.window - 1) / 2.0
        self.centre = np.exp(-(axis[:, None] ** 2 + axis[None, :] ** 2)
                             / (2.0 * params.centre_sigma ** 2)).astype(np.float32)
        self._scores = np.empty(2 * params.search + 1)
        self._weights = np.zeros((params.window, params.window), np.float32)
        from vbench_classic import kernels  # numba loads with the first baseline built

        self._weigh, self._scores_at = kernels.textured_centre, kernels.horopter_scores

    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(disparity px, how far the best shift stands above the median one)."""
        p = self.params
        contrast = self._weigh(frame.left, p.window, self.centre, self._weights)
        if contrast < 1e-6:
            return 0.0, 0.0
        self._scores_at(frame.left, frame.right, p.window, p.search, p.tolerance * contrast,
                        self._weights, self._scores)
        position, best = peak(self._scores)
        return position - p.search, best - float(np.median(self._scores))
