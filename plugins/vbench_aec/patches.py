"""Pre-processing (paper 2.1.1): central windows -> normalised stereo patches.

Each 8x8 left and right patch is made zero-mean and unit-norm on its own (a flat patch
stays zero), and a stereo patch is the 128-vector [left; right].
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from vbench.imaging import pyramid_matrix


@numba.njit(cache=True, fastmath=True, inline="always")
def _normalise_into(image: np.ndarray, row: int, col: int, size: int, out: np.ndarray,
                    offset: int) -> None:
    n = size * size
    total = np.float32(0.0)
    for i in range(size):
        for j in range(size):
            total += image[row + i, col + j]
    mean = total / np.float32(n)
    energy = np.float32(0.0)
    for i in range(size):
        for j in range(size):
            value = image[row + i, col + j] - mean
            out[offset + i * size + j] = value
            energy += value * value
    norm = np.sqrt(energy)
    scale = np.float32(1.0) / norm if norm > 1e-6 else np.float32(0.0)
    for k in range(n):
        out[offset + k] *= scale


@numba.njit(cache=True, fastmath=True)
def stereo_patches(left: np.ndarray, right: np.ndarray, size: int, stride: int,
                   out: np.ndarray) -> None:
    """Fill ``out`` (patches x 2 size^2) with the normalised stereo patches, row-major."""
    per_row = (left.shape[1] - size) // stride + 1
    per_col = (left.shape[0] - size) // stride + 1
    dims = size * size
    for a in range(per_col):
        for b in range(per_row):
            p = a * per_row + b
            _normalise_into(left, a * stride, b * stride, size, out[p], 0)
            _normalise_into(right, a * stride, b * stride, size, out[p], dims)


@dataclass(frozen=True)
class Scale:
    """One scale of the model: a central window, its reduction, and its patch grid."""

    name: str
    window: int
    levels: int
    patch: int
    stride: int

    @property
    def reduced(self) -> int:
        return int(pyramid_matrix(self.window, self.levels).shape[0])

    @property
    def patches(self) -> int:
        return ((self.reduced - self.patch) // self.stride + 1) ** 2

    def foveal_weights(self, sigma: float) -> np.ndarray:
        """Per patch (row-major, as :meth:`extract` orders them): exp(-r^2 / 2 sigma^2),
        r the patch centre's distance from the window's centre over the grid's half-width
        (a corner patch: r = sqrt 2), scaled to a mean of 1."""
        per_row = (self.reduced - self.patch) // self.stride + 1
        along = np.linspace(-1.0, 1.0, per_row) if per_row > 1 else np.zeros(1)
        rows, cols = np.meshgrid(along, along, indexing="ij")
        weights = np.exp(-(rows ** 2 + cols ** 2) / (2.0 * sigma ** 2)).ravel()
        return np.asarray(weights / weights.mean(), dtype=np.float32)

    def extract(self, left: np.ndarray, right: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The stereo patches of the central ``window`` of two square frames."""
        rows = slice((left.shape[0] - self.window) // 2, (left.shape[0] + self.window) // 2)
        cols = slice((left.shape[1] - self.window) // 2, (left.shape[1] + self.window) // 2)
        left_window = left[rows, cols]
        right_window = right[rows, cols]
        if self.levels:
            reduce = pyramid_matrix(self.window, self.levels)
            left_window = reduce @ left_window @ reduce.T
            right_window = reduce @ right_window @ reduce.T
        stereo_patches(np.ascontiguousarray(left_window), np.ascontiguousarray(right_window),
                       self.patch, self.stride, out)
        return out
