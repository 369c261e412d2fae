"""Rendering kernels: map each pixel through an image-to-texel homography, sample bilinearly.

Texel ``s`` of level 0 is ``s * scale`` in a pyramid level subsampled by 1/scale (a
reduction keeps the even samples, so sample i of level l sits at 2**l i). Texels off
the texture show ``background``. The kernels fill a box inside the sensor; the caller
zeroes what lies beyond it.

For eyes that turn about the vertical axis only and a fronto-parallel plane, the
texel column ``s`` and the homogeneous scale depend on the pixel column alone, so
:func:`render_separable` computes them once per column and does no division per
pixel; inside the texture it reads the texels by unsigned offsets, which spares numba's
negative-index checks (a quarter of its time). :func:`render_general` handles any
homography.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, fastmath=True)
def _texel(level: np.ndarray, row: int, col: int, background: float) -> float:
    if 0 <= row < level.shape[0] and 0 <= col < level.shape[1]:
        return float(level[row, col])
    return background


@numba.njit(cache=True, fastmath=True)
def _bilinear_edge(level: np.ndarray, s: float, t: float, background: float) -> float:
    """Bilinear sample where some of the four texels may be off the texture."""
    s0 = int(math.floor(s))
    t0 = int(math.floor(t))
    fs = s - s0
    ft = t - t0
    a = _texel(level, t0, s0, background)
    b = _texel(level, t0, s0 + 1, background)
    c = _texel(level, t0 + 1, s0, background)
    d = _texel(level, t0 + 1, s0 + 1, background)
    top = a + fs * (b - a)
    bottom = c + fs * (d - c)
    return top + ft * (bottom - top)


@numba.njit(cache=True, fastmath=True)
def _bilinear(level: np.ndarray, s: float, t: float, background: float) -> float:
    if 0.0 <= s < level.shape[1] - 1 and 0.0 <= t < level.shape[0] - 1:
        s0 = int(s)
        t0 = int(t)
        fs = s - s0
        ft = t - t0
        a = level[t0, s0]
        b = level[t0, s0 + 1]
        c = level[t0 + 1, s0]
        d = level[t0 + 1, s0 + 1]
        top = a + fs * (b - a)
        bottom = c + fs * (d - c)
        value: float = top + ft * (bottom - top)
        return value
    return _bilinear_edge(level, s, t, background)


@numba.njit(cache=True, fastmath=True)
def render_separable(out: np.ndarray, image_to_texel: np.ndarray, x0: int, y0: int,
                     level: np.ndarray, scale: float, background: float) -> None:
    """Fill ``out`` (the box at x0, y0) from one pyramid level; needs h[0,1] = h[2,1] = 0."""
    h = image_to_texel
    rows, cols = out.shape
    last_row = level.shape[0] - 1
    last_col = level.shape[1] - 1
    width = level.shape[1]
    texels = level.ravel()  # a view: row-major and contiguous
    col0 = np.empty(cols, np.int64)
    col_frac = np.empty(cols, np.float32)
    col_s = np.empty(cols, np.float64)
    row_base = np.empty(cols, np.float64)
    row_step = np.empty(cols, np.float64)
    col_inside = np.empty(cols, np.bool_)
    col_outside = np.empty(cols, np.bool_)
    for j in range(cols):
        u = float(x0 + j)
        w = scale / (h[2, 0] * u + h[2, 2])
        s = (h[0, 0] * u + h[0, 2]) * w
        col_s[j] = s
        col0[j] = int(math.floor(s))
        col_frac[j] = s - col0[j]
        row_base[j] = (h[1, 0] * u + h[1, 2]) * w
        row_step[j] = h[1, 1] * w
        col_inside[j] = 0 <= col0[j] < last_col
        col_outside[j] = col0[j] < -1 or col0[j] > last_col
    fill = np.float32(background)
    for i in range(rows):
        v = float(y0 + i)
        for j in range(cols):
            t = row_base[j] + row_step[j] * v
            if col_inside[j] and 0.0 <= t < last_row:
                t0 = int(t)
                ft = np.float32(t - t0)
                fs = col_frac[j]
                # unsigned: both are inside, and numba then skips negative-index wrapping
                at = numba.uint64(t0 * width + col0[j])
                a = texels[at]
                b = texels[at + numba.uint64(1)]
                c = texels[at + numba.uint64(width)]
                d = texels[at + numba.uint64(width + 1)]
                top = a + fs * (b - a)
                bottom = c + fs * (d - c)
                out[i, j] = top + ft * (bottom - top)
            elif col_outside[j] or t < -1.0 or t >= last_row + 1:
                out[i, j] = fill
            else:
                out[i, j] = _bilinear_edge(level, col_s[j], t, background)


@numba.njit(cache=True, fastmath=True)
def render_general(out: np.ndarray, image_to_texel: np.ndarray, x0: int, y0: int,
                   level: np.ndarray, scale: float, background: float) -> None:
    """Fill ``out`` (the box at x0, y0) from one pyramid level, for any homography."""
    h = image_to_texel
    rows, cols = out.shape
    for i in range(rows):
        v = float(y0 + i)
        for j in range(cols):
            u = float(x0 + j)
            w = scale / (h[2, 0] * u + h[2, 1] * v + h[2, 2])
            s = (h[0, 0] * u + h[0, 1] * v + h[0, 2]) * w
            t = (h[1, 0] * u + h[1, 1] * v + h[1, 2]) * w
            out[i, j] = _bilinear(level, s, t, background)
