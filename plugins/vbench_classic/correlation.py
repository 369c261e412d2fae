"""Correlation vergence: match the left fovea along the right image's row band.

Zero-mean normalised cross-correlation of a central ``template`` x ``template`` patch of
the left image with every horizontal shift of the right image up to +-``search`` px,
then a parabola through the peak and its neighbours for sub-pixel disparity. The
peak correlation is the confidence.
"""

from __future__ import annotations

import numba
import numpy as np
from pydantic import Field

from vbench.api import ControllerContext, StereoFrame
from vbench_classic.command import CommandParams, DisparityController, VergenceCommand


class CorrelationParams(CommandParams):
    template: int = Field(32, ge=4, le=240, description="side of the matched patch, px")
    search: int = Field(64, ge=1, le=150, description="largest disparity searched, px")


@numba.njit(cache=True, fastmath=True)
def ncc_profile(left: np.ndarray, right: np.ndarray, size: int, search: int,
                out: np.ndarray) -> None:
    """out[k] = ZNCC of the central left patch with the right patch shifted by k - search."""
    rows, cols = left.shape
    r0 = (rows - size) // 2
    c0 = (cols - size) // 2
    n = size * size
    mean_l = 0.0
    for i in range(size):
        for j in range(size):
            mean_l += left[r0 + i, c0 + j]
    mean_l /= n
    var_l = 0.0
    for i in range(size):
        for j in range(size):
            d = left[r0 + i, c0 + j] - mean_l
            var_l += d * d
    for k in range(2 * search + 1):
        shift = k - search
        mean_r = 0.0
        for i in range(size):
            for j in range(size):
                mean_r += right[r0 + i, c0 + j + shift]
        mean_r /= n
        cross = 0.0
        var_r = 0.0
        for i in range(size):
            for j in range(size):
                a = left[r0 + i, c0 + j] - mean_l
                b = right[r0 + i, c0 + j + shift] - mean_r
                cross += a * b
                var_r += b * b
        denominator = np.sqrt(var_l * var_r)
        out[k] = cross / denominator if denominator > 1e-12 else 0.0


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

    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(disparity px, confidence) of the fovea."""
        ncc_profile(frame.left, frame.right, self.params.template, self.params.search,
                    self._scores)
        position, confidence = peak(self._scores)
        return position - self.params.search, confidence

