"""Gaussian blur of the right image (an out-of-focus or dirty lens).

A rotationally symmetric Gaussian of standard deviation sigma px on an S x S support,
S = 2 ceil(k sigma) + 1 with k = ``support`` (3 by default: Table 1 of the paper, which
would give the size, is missing from our copy), normalised to sum 1, as MATLAB's
fspecial('gaussian', S, sigma). A smaller support truncates the tails and blurs less.
It is separable, so the valid part of the filtered source is two small matrix products.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Annotated

import numpy as np
from pydantic import Field

from vbench.api import AddedLater, Box, Params, Perturbation, PerturbationContext


class BlurParams(Params):
    """Blur strength."""

    sigma: float = Field(..., gt=0.0, le=50.0, description="standard deviation, px",
                         examples=[4.0])
    support: Annotated[float, AddedLater()] = Field(
        3.0, gt=0.0, le=10.0, description="the kernel's half-width in sigmas: the kernel is "
                                          "2 ceil(support sigma) + 1 px wide")


def kernel_radius(sigma: float, support: float = 3.0) -> int:
    return math.ceil(support * sigma)


def gaussian_kernel(sigma: float, support: float = 3.0) -> np.ndarray:
    """The normalised 1-D kernel of size 2 ceil(support sigma) + 1."""
    radius = kernel_radius(sigma, support)
    x = np.arange(-radius, radius + 1, dtype=np.float64)
    weights = np.exp(-(x * x) / (2.0 * sigma * sigma))
    kernel: np.ndarray = weights / weights.sum()
    return kernel


@lru_cache(maxsize=32)
def _band_matrix(sigma: float, support: float, length: int) -> np.ndarray:
    """The (length x length + 2r) matrix of the valid 1-D correlation with the kernel."""
    kernel = gaussian_kernel(sigma, support)
    size = kernel.size
    matrix = np.zeros((length, length + size - 1), dtype=np.float32)
    for row in range(length):
        matrix[row, row:row + size] = kernel
    matrix.setflags(write=False)
    return matrix


class GaussianBlur(Perturbation):
    """Blurs the right image; leaves the zero-disparity vergence where it is."""

    def __init__(self, sigma: float, support: float = 3.0) -> None:
        self.sigma = float(sigma)
        self.support = float(support)
        self.radius = kernel_radius(self.sigma, self.support)

    @classmethod
    def from_params(cls, params: BlurParams, context: PerturbationContext) -> GaussianBlur:
        return cls(params.sigma, params.support)

    def source_box(self, box: Box) -> Box:
        return box.expand(self.radius)

    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        region = source.crop(image, box.expand(self.radius))
        rows = _band_matrix(self.sigma, self.support, box.height)
        cols = _band_matrix(self.sigma, self.support, box.width)
        blurred: np.ndarray = rows @ np.asarray(region, dtype=np.float32) @ cols.T
        return blurred
