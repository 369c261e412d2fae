"""Correlation vergence: match the left fovea along the right image's row band.

Zero-mean normalised cross-correlation of a central ``template`` x ``template`` patch of
the left image with every horizontal shift of the right image up to +-``search`` px
(:func:`vbench_classic.kernels.ncc_profile`), then a parabola through the peak and its
neighbours for sub-pixel disparity. The peak correlation is the confidence.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from vbench.api import ControllerContext, StereoFrame
from vbench_classic.command import CommandParams, DisparityController, VergenceCommand


class CorrelationParams(CommandParams):
    template: int = Field(32, ge=4, le=240, description="side of the matched patch, px")
    search: int = Field(64, ge=1, le=150, description="largest disparity searched, px")


def peak(scores: np.ndarray) -> tuple[float, float]:
    """(sub-pixel position, value) of the maximum, by a parabola through three points."""
    best = int(np.argmax(scores))
    value = float(scores[best])
    if 0 < best < scores.size - 1:
        a, b, c = scores[best - 1], scores[best], scores[best + 1]
        curvature = a - 2.0 * b + c
        if curvature < 0.0:
            return best + 0.5 * float(a - c) / float(curvature), value
    return float(best), value


class Correlation(DisparityController):
    """Template matching by ZNCC; assumes a rectified, horizontally displaced pair."""

    def __init__(self, params: CorrelationParams, context: ControllerContext) -> None:
        self.params = params
        self.command = VergenceCommand(params)
        self.observation_size = (params.template + 2 * params.search, params.template)
        self._scores = np.empty(2 * params.search + 1)
        from vbench_classic.kernels import ncc_profile  # numba loads with the first baseline

        self._profile = ncc_profile

    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(disparity px, confidence) of the fovea."""
        self._profile(frame.left, frame.right, self.params.template, self.params.search,
                      self._scores)
        position, confidence = peak(self._scores)
        return position - self.params.search, confidence

