"""Keys cubic convolution (a = -0.5, as MATLAB's bicubic) of an image through a homography."""

from __future__ import annotations

import math

import numba
import numpy as np

KEYS_A = -0.5


@numba.njit(cache=True, fastmath=True, inline="always")
def _keys(x: float) -> float:
    x = abs(x)
    if x <= 1.0:
        return ((KEYS_A + 2.0) * x - (KEYS_A + 3.0)) * x * x + 1.0
    if x < 2.0:
        return ((KEYS_A * x - 5.0 * KEYS_A) * x + 8.0 * KEYS_A) * x - 4.0 * KEYS_A
    return 0.0


@numba.njit(cache=True, fastmath=True)
def warp_cubic(source: np.ndarray, sx0: int, sy0: int, out: np.ndarray, ox0: int, oy0: int,
               out_to_source: np.ndarray, fill: float) -> None:
    """out[i, j] = source sampled at out_to_source(ox0 + j, oy0 + i), Keys cubic.

    Coordinates are full-image pixel coordinates; ``source`` covers the box at
    (sx0, sy0). Taps outside ``source`` read ``fill``.
    """
    h = out_to_source
    rows, cols = out.shape
    src_rows, src_cols = source.shape
    wx = np.empty(4)
    wy = np.empty(4)
    for i in range(rows):
        v = float(oy0 + i)
        for j in range(cols):
            u = float(ox0 + j)
            w = 1.0 / (h[2, 0] * u + h[2, 1] * v + h[2, 2])
            x = (h[0, 0] * u + h[0, 1] * v + h[0, 2]) * w - sx0
            y = (h[1, 0] * u + h[1, 1] * v + h[1, 2]) * w - sy0
            xf = math.floor(x)
            yf = math.floor(y)
            c0 = int(xf) - 1
            r0 = int(yf) - 1
            for k in range(4):
                wx[k] = _keys(x - (xf - 1.0 + k))
                wy[k] = _keys(y - (yf - 1.0 + k))
            total = 0.0
            if c0 >= 0 and c0 + 3 < src_cols and r0 >= 0 and r0 + 3 < src_rows:
                for a in range(4):
                    row = 0.0
                    for b in range(4):
                        row += wx[b] * source[r0 + a, c0 + b]
                    total += wy[a] * row
            else:
                for a in range(4):
                    rr = r0 + a
                    row = 0.0
                    for b in range(4):
                        cc = c0 + b
                        if 0 <= rr < src_rows and 0 <= cc < src_cols:
                            row += wx[b] * source[rr, cc]
                        else:
                            row += wx[b] * fill
                    total += wy[a] * row
            out[i, j] = total
