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


@numba.njit(cache=True, fastmath=True, inline="always")
def _weights(f: float) -> tuple[float, float, float, float]:
    """Keys weights of the taps at -1, 0, 1, 2 for a fractional position f in [0, 1)."""
    return _keys(1.0 + f), _keys(f), _keys(1.0 - f), _keys(2.0 - f)


@numba.njit(cache=True, fastmath=True, inline="always")
def _tap(source: np.ndarray, row: int, col: int, fill: float) -> float:
    if 0 <= row < source.shape[0] and 0 <= col < source.shape[1]:
        return float(source[row, col])
    return fill


@numba.njit(cache=True, fastmath=True, inline="always")
def _row(source: np.ndarray, r: int, c: int, x0: float, x1: float, x2: float,
         x3: float) -> float:
    return (x0 * source[r, c] + x1 * source[r, c + 1] + x2 * source[r, c + 2]
            + x3 * source[r, c + 3])


@numba.njit(cache=True, fastmath=True, inline="always")
def _row_edge(source: np.ndarray, r: int, c: int, x0: float, x1: float, x2: float, x3: float,
              fill: float) -> float:
    return (x0 * _tap(source, r, c, fill) + x1 * _tap(source, r, c + 1, fill)
            + x2 * _tap(source, r, c + 2, fill) + x3 * _tap(source, r, c + 3, fill))


@numba.njit(cache=True, fastmath=True)
def warp_cubic(source: np.ndarray, sx0: int, sy0: int, out: np.ndarray, ox0: int, oy0: int,
               out_to_source: np.ndarray, fill: float) -> None:
    """out[i, j] = source sampled at out_to_source(ox0 + j, oy0 + i), Keys cubic.

    Coordinates are full-image pixel coordinates; ``source`` covers the box at
    (sx0, sy0). Taps outside ``source`` read ``fill``.
    """
    h = out_to_source
    h00, h01, h02 = h[0, 0], h[0, 1], h[0, 2]
    h10, h11, h12 = h[1, 0], h[1, 1], h[1, 2]
    h20, h21, h22 = h[2, 0], h[2, 1], h[2, 2]
    rows, cols = out.shape
    last_row = source.shape[0] - 3
    last_col = source.shape[1] - 3
    for i in range(rows):
        v = float(oy0 + i)
        for j in range(cols):
            u = float(ox0 + j)
            w = 1.0 / (h20 * u + h21 * v + h22)
            x = (h00 * u + h01 * v + h02) * w - sx0
            y = (h10 * u + h11 * v + h12) * w - sy0
            xf = math.floor(x)
            yf = math.floor(y)
            c0 = int(xf) - 1
            r0 = int(yf) - 1
            x0, x1, x2, x3 = _weights(x - xf)
            y0, y1, y2, y3 = _weights(y - yf)
            if 0 <= c0 < last_col and 0 <= r0 < last_row:
                out[i, j] = (y0 * _row(source, r0, c0, x0, x1, x2, x3)
                             + y1 * _row(source, r0 + 1, c0, x0, x1, x2, x3)
                             + y2 * _row(source, r0 + 2, c0, x0, x1, x2, x3)
                             + y3 * _row(source, r0 + 3, c0, x0, x1, x2, x3))
            else:
                out[i, j] = (y0 * _row_edge(source, r0, c0, x0, x1, x2, x3, fill)
                             + y1 * _row_edge(source, r0 + 1, c0, x0, x1, x2, x3, fill)
                             + y2 * _row_edge(source, r0 + 2, c0, x0, x1, x2, x3, fill)
                             + y3 * _row_edge(source, r0 + 3, c0, x0, x1, x2, x3, fill))
