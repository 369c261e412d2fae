"""Zero-disparity filter, virtual-horopter form (after Coombs and Brown; Rougeaux et al.).

For each candidate horizontal shift of the right image, the pixels of the fovea whose
left and right values agree (|L - R| below a fraction of the fovea's contrast) and that
carry texture (a local gradient) count, weighted by a Gaussian centred on the fixation
point; the shift that makes most of the centre match is the disparity. The controller
holds when no shift stands out from the others (a textureless or ambiguous view).
"""

from __future__ import annotations

import numba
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


@numba.njit(cache=True, fastmath=True)
def horopter_scores(left: np.ndarray, right: np.ndarray, size: int, search: int,
                    tolerance: float, weights: np.ndarray, out: np.ndarray) -> None:
    """out[k] = weighted fraction of textured fovea pixels matching at shift k - search."""
    rows, cols = left.shape
    r0 = (rows - size) // 2
    c0 = (cols - size) // 2
    for k in range(2 * search + 1):
        shift = k - search
        matched = 0.0
        total = 0.0
        for i in range(size):
            for j in range(size):
                w = weights[i, j]
                if w == 0.0:
                    continue
                total += w
                if abs(left[r0 + i, c0 + j] - right[r0 + i, c0 + j + shift]) < tolerance:
                    matched += w
        out[k] = matched / total if total > 0.0 else 0.0


class ZeroDisparityFilter(DisparityController):
    """Virtual horopter: pick the shift under which the fovea's centre matches best."""

    def __init__(self, params: ZDFParams, context: ControllerContext) -> None:
        self.params = params
        self.command = VergenceCommand(params)
        self.observation_size = (params.window + 2 * params.search, params.window)
        axis = np.arange(params.window) - (params.window - 1) / 2.0
        self.centre = np.exp(-(axis[:, None] ** 2 + axis[None, :] ** 2)
                             / (2.0 * params.centre_sigma ** 2))
        self._scores = np.empty(2 * params.search + 1)

    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(disparity px, how far the best shift stands above the median one)."""
        p = self.params
        r0 = (frame.left.shape[0] - p.window) // 2
        c0 = (frame.left.shape[1] - p.window) // 2
        fovea = frame.left[r0:r0 + p.window, c0:c0 + p.window]
        contrast = float(fovea.std())
        if contrast < 1e-6:
            return 0.0, 0.0
        gy, gx = np.gradient(fovea)
        textured = np.hypot(gx, gy) > 0.25 * contrast
        weights = np.where(textured, self.centre, 0.0)
        horopter_scores(frame.left, frame.right, p.window, p.search, p.tolerance * contrast,
                        weights, self._scores)
        position, best = peak(self._scores)
        return position - p.search, best - float(np.median(self._scores))

