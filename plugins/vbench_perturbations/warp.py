"""Keys cubic convolution (a = -0.5, as MATLAB's bicubic) of an image through a homography."""

from __future__ import annotations

import math

import numba
import numpy as np

KEYS_A = -0.5
#: Border of ``fill`` around the source: a tap block clamped into it reads ``fill`` only.
PAD = 4


@numba.njit(cache=True, fastmath=True, inline="always")
def _near(x: float) -> float:
    """The Keys kernel for 0 <= x <= 1."""
    return ((KEYS_A + 2.0) * x - (KEYS_A + 3.0)) * x * x + 1.0


@numba.njit(cache=True, fastmath=True, inline="always")
def _far(x: float) -> float:
    """The Keys kernel for 1 <= x <= 2 (exactly 0 at 1 and at 2)."""
    return ((KEYS_A * x - 5.0 * KEYS_A) * x + 8.0 * KEYS_A) * x - 4.0 * KEYS_A


@numba.njit(cache=True, fastmath=True, inline="always")
def _row(texels: np.ndarray, at: int, x0: float, x1: float, x2: float, x3: float) -> float:
    """The four taps of a row from flat offset ``at`` (unsigned: numba then skips its
    negative-index wrapping), weighted."""
    one = numba.uint64(1)
    value: float = (x0 * texels[at] + x1 * texels[at + one] + x2 * texels[at + 2 * one]
                    + x3 * texels[at + 3 * one])
    return value


@numba.njit(cache=True, fastmath=True)
def warp_cubic(source: np.ndarray, sx0: int, sy0: int, out: np.ndarray, ox0: int, oy0: int,
               out_to_source: np.ndarray, fill: float) -> None:
    """out[i, j] = source sampled at out_to_source(ox0 + j, oy0 + i), Keys cubic.

    Coordinates are full-image pixel coordinates; ``source`` covers the box at
    (sx0, sy0). Taps outside ``source`` read ``fill`` (as a float32): the source is
    framed by ``PAD`` pixels of it and each 4x4 tap block clamped into the frame, so
    one branch-free expression serves the interior and the edges. A row's sample
    positions are computed first, then sampled (the split saves a third of the time).
    """
    h = out_to_source
    h00, h01, h02 = h[0, 0], h[0, 1], h[0, 2]
    h10, h11, h12 = h[1, 0], h[1, 1], h[1, 2]
    h20, h21, h22 = h[2, 0], h[2, 1], h[2, 2]
    rows, cols = out.shape
    height, width = source.shape
    framed = np.full((height + 2 * PAD, width + 2 * PAD), fill, dtype=np.float32)
    framed[PAD:PAD + height, PAD:PAD + width] = source
    texels = framed.ravel()
    stride = numba.uint64(width + 2 * PAD)
    xs = np.empty(cols)
    ys = np.empty(cols)
    for i in range(rows):
        v = float(oy0 + i)
        for j in range(cols):
            u = float(ox0 + j)
            w = 1.0 / (h20 * u + h21 * v + h22)
            xs[j] = (h00 * u + h01 * v + h02) * w - sx0
            ys[j] = (h10 * u + h11 * v + h12) * w - sy0
        for j in range(cols):
            xf = math.floor(xs[j])
            yf = math.floor(ys[j])
            fx = xs[j] - xf
            fy = ys[j] - yf
            c = min(max(int(xf) - 1, -PAD), width) + PAD
            r = min(max(int(yf) - 1, -PAD), height) + PAD
            x0, x1, x2, x3 = _far(1.0 + fx), _near(fx), _near(1.0 - fx), _far(2.0 - fx)
            at = numba.uint64(r) * stride + numba.uint64(c)
            out[i, j] = (_far(1.0 + fy) * _row(texels, at, x0, x1, x2, x3)
                         + _near(fy) * _row(texels, at + stride, x0, x1, x2, x3)
                         + _near(1.0 - fy) * _row(texels, at + 2 * stride, x0, x1, x2, x3)
                         + _far(2.0 - fy) * _row(texels, at + 3 * stride, x0, x1, x2, x3))
