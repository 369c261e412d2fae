"""The baselines' numba kernels: ZNCC along the row and the zero-disparity filter's scores.

Both slide the central fovea of the left image over the right image's row band, one
shift of -search..+search px at a time. What does not depend on the shift is computed
once: the template's mean and energy, the right band's column sums (so each shift's
mean and energy are window sums, not passes over the patch), and the fovea's weights.
The loops run shift-innermost: each fovea pixel meets a contiguous run of the right row,
which vectorises.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, fastmath=True)
def ncc_profile(left: np.ndarray, right: np.ndarray, size: int, search: int,
                out: np.ndarray) -> None:
    """out[k] = ZNCC of the central left patch with the right patch shifted by k - search."""
    rows, cols = left.shape
    r0 = (rows - size) // 2
    c0 = (cols - size) // 2
    n = size * size
    template = np.empty((size, size), np.float64)
    total = 0.0
    for i in range(size):
        for j in range(size):
            total += left[r0 + i, c0 + j]
    mean_l = total / n
    var_l = 0.0
    for i in range(size):
        for j in range(size):
            d = left[r0 + i, c0 + j] - mean_l
            template[i, j] = d
            var_l += d * d
    band = size + 2 * search  # the right image's columns c0 - search .. c0 + size + search
    first = c0 - search
    column_sum = np.zeros(band, np.float64)
    column_energy = np.zeros(band, np.float64)
    for i in range(size):
        for c in range(band):
            v = np.float64(right[r0 + i, first + c])
            column_sum[c] += v
            column_energy[c] += v * v
    window_sum = 0.0
    window_energy = 0.0
    for c in range(size):
        window_sum += column_sum[c]
        window_energy += column_energy[c]
    shifts = 2 * search + 1
    cross = np.zeros(shifts, np.float64)
    for i in range(size):
        row = right[r0 + i]
        for j in range(size):
            t = template[i, j]
            window = row[first + j:first + j + shifts]
            for k in range(shifts):
                cross[k] += t * window[k]
    for k in range(shifts):
        if k > 0:
            window_sum += column_sum[k + size - 1] - column_sum[k - 1]
            window_energy += column_energy[k + size - 1] - column_energy[k - 1]
        var_r = max(window_energy - window_sum * window_sum / n, 0.0)
        denominator = np.sqrt(var_l * var_r)
        out[k] = cross[k] / denominator if denominator > 1e-12 else 0.0


@numba.njit(cache=True, fastmath=True)
def horopter_scores(left: np.ndarray, right: np.ndarray, size: int, search: int,
                    tolerance: float, weights: np.ndarray, out: np.ndarray) -> None:
    """out[k] = weighted fraction of textured fovea pixels matching at shift k - search."""
    rows, cols = left.shape
    r0 = (rows - size) // 2
    c0 = (cols - size) // 2
    total = 0.0
    for i in range(size):
        for j in range(size):
            total += weights[i, j]
    if total <= 0.0:
        out[:] = 0.0
        return
    limit = np.float32(tolerance)
    shifts = 2 * search + 1
    matched = np.zeros(shifts, np.float32)
    for i in range(size):
        row = right[r0 + i]
        for j in range(size):
            weight = weights[i, j]
            if weight == 0.0:
                continue
            reference = left[r0 + i, c0 + j]
            window = row[c0 + j - search:c0 + j - search + shifts]
            for k in range(shifts):
                matched[k] += weight * np.float32(abs(reference - window[k]) < limit)
    for k in range(shifts):
        out[k] = matched[k] / total


@numba.njit(cache=True, fastmath=True)
def _difference(values: np.ndarray, index: int, last: int) -> float:
    """The gradient of ``values`` at ``index``, as numpy.gradient: central inside, one-sided
    at the ends."""
    if index == 0:
        return float(values[1] - values[0])
    if index == last:
        return float(values[last] - values[last - 1])
    return 0.5 * float(values[index + 1] - values[index - 1])


@numba.njit(cache=True, fastmath=True)
def textured_centre(left: np.ndarray, size: int, centre: np.ndarray,
                    weights: np.ndarray) -> float:
    """The central fovea's contrast (its standard deviation); ``weights`` = ``centre`` where
    the fovea's gradient exceeds a quarter of it, 0 elsewhere (all 0 on a flat fovea)."""
    rows, cols = left.shape
    r0 = (rows - size) // 2
    c0 = (cols - size) // 2
    fovea = left[r0:r0 + size, c0:c0 + size]
    total = 0.0
    for i in range(size):
        for j in range(size):
            total += fovea[i, j]
    mean = total / (size * size)
    spread = 0.0
    for i in range(size):
        for j in range(size):
            d = fovea[i, j] - mean
            spread += d * d
    contrast: float = math.sqrt(spread / (size * size))
    weights[:, :] = 0.0
    if contrast < 1e-6:
        return contrast
    threshold = 0.25 * contrast
    last = size - 1
    for i in range(size):
        for j in range(size):
            gy = _difference(fovea[:, j], i, last)
            gx = _difference(fovea[i], j, last)
            if math.sqrt(gx * gx + gy * gy) > threshold:
                weights[i, j] = centre[i, j]
    return contrast
