"""Gaussian blur of the right image (an out-of-focus or dirty lens).

A rotationally symmetric Gaussian of standard deviation sigma px on an S x S support,
S = 2 ceil(3 sigma) + 1 (Table 1 of the paper is missing from our copy), normalised
to sum 1, as MATLAB's fspecial('gaussian', S, sigma). It is separable, so the valid
part of the filtered source is two small matrix products.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from pydantic import Field

from vbench.api import Box, Params, Perturbation, PerturbationContext


class BlurParams(Params):
    """Blur strength."""

    sigma: float = Field(..., gt=0.0, le=50.0, description="standard deviation, px",
                         examples=[4.0])


def kernel_radius(sigma: float) -> int:
    return math.ceil(3.0 * sigma)


def gaussian_kernel(sigma: float) -> np.ndarray:
    """The normalised 1-D kernel of size 2 ceil(3 sigma) + 1."""
    radius = kernel_radius(sigma)
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    weights = np.exp(-(x * x) / (2.0 * sigma * sigma))
    kernel: np.ndarray = weights / weights.sum()
    return kernel


@lru_cache(maxsize=32)
def _band_matrix(sigma: float, length: int) -> np.ndarray:
    """The (length x length + 2r) matrix of the valid 1-D correlation with the kernel."""
    kernel = gaussian_kernel(sigma)
    size = kernel.size
    matrix = np.zeros((length, length + size - 1), dtype=np.float32)
    for row in range(length):
        matrix[row, row:row + size] = kernel
    matrix.setflags(write=False)
    return matrix


class GaussianBlur(Perturbation):
    """Blurs the right image; leaves the zero-disparity vergence where it is."""

    def __init__(self, sigma: float) -> None:
        self.sigma = float(sigma)
        self.radius = kernel_radius(self.sigma)

    @classmethod
    def from_params(cls, params: BlurParams, context: PerturbationContext) -> GaussianBlur:
        return cls(params.sigma)

    def source_box(self, box: Box) -> Box:
        return box.expand(self.radius)

    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        region = source.crop(image, box.expand(self.radius))
        rows = _band_matrix(self.sigma, box.height)
        cols = _band_matrix(self.sigma, box.width)
        blurred: np.ndarray = rows @ np.asarray(region, dtype=np.float32) @ cols.T
        return blurred
