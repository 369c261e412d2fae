"""Phase correlation vergence (the cepstral family: Olson and Coombs 1991).

The Hann-windowed foveae are Fourier transformed; the normalised cross-power spectrum
F_L conj(F_R) / |F_L conj(F_R)| transforms back into a sharp peak at the shift between
them (both components); its horizontal coordinate, refined by a parabola, is the
disparity, and its height (in [0, 1]) the confidence. Unlike row matching it also
absorbs a vertical offset, but blurring one eye flattens the phase it relies on.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from vbench.api import ControllerContext, StereoFrame
from vbench_classic.command import CommandParams, DisparityController, VergenceCommand
from vbench_classic.correlation import peak


class PhaseParams(CommandParams):
    window: int = Field(128, ge=8, le=240, description="side of the windowed fovea, px")
    min_confidence: float = Field(0.05, ge=0.0, le=1.0,
                                  description="hold still when the peak is lower")
    regularisation: float = Field(1e-6, gt=0.0, description="added to |cross power|")


def _rfft2(image: np.ndarray) -> np.ndarray:
    """numpy.fft.rfft2 without its argument handling (a third of its time on 128 px)."""
    return np.fft.fft(np.fft.rfft(image, axis=1), axis=0)


class PhaseCorrelation(DisparityController):
    """Shift estimation from the phase of the cross-power spectrum."""

    def __init__(self, params: PhaseParams, context: ControllerContext) -> None:
        self.params = params
        self.command = VergenceCommand(params)
        self.observation_size = (params.window, params.window)
        hann = np.hanning(params.window)
        self.taper = np.outer(hann, hann)

    def disparity(self, frame: StereoFrame) -> tuple[float, float]:
        """(horizontal disparity px, peak height) of the fovea."""
        left = (frame.left - frame.left.mean()) * self.taper
        right = (frame.right - frame.right.mean()) * self.taper
        cross = _rfft2(right)
        cross *= np.conj(_rfft2(left))
        magnitude = np.abs(cross)
        magnitude += self.params.regularisation
        np.reciprocal(magnitude, out=magnitude)
        cross *= magnitude
        surface = np.fft.irfft(np.fft.ifft(cross, axis=0), n=left.shape[1], axis=1)
        # the peak of the fft-shifted surface, found on the unshifted one
        columns = surface.shape[1]
        row, _ = divmod(int(np.argmax(surface)), columns)
        centre = self.params.window // 2
        position, height = peak(np.roll(surface[row], columns // 2))
        return position - centre, float(height)
