"""Small image helpers shared by plugins: grayscale conversion, the Gaussian pyramid and
seeded smooth noise."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: ITU-R BT.601 luma weights, as MATLAB's rgb2gray.
GRAY_WEIGHTS = (0.2989, 0.5870, 0.1140)

#: The 5-tap binomial kernel of a Gaussian pyramid reduction (Burt and Adelson, a = 0.375).
PYRAMID_KERNEL = np.array([1.0, 4.0, 6.0, 4.0, 1.0]) / 16.0


def to_gray(image: np.ndarray) -> np.ndarray:
    """An RGB(A) or gray image of any integer or float type -> float32 gray in [0, 1]."""
    array = np.asarray(image)
    if np.issubdtype(array.dtype, np.integer):
        scale = float(np.iinfo(array.dtype).max)
        array = array.astype(np.float64) / scale
    else:
        array = array.astype(np.float64)
    if array.ndim == 3:
        if array.shape[2] < 3:
            array = array[..., 0]
        else:
            r, g, b = GRAY_WEIGHTS
            array = r * array[..., 0] + g * array[..., 1] + b * array[..., 2]
    if array.ndim != 2:
        raise ValueError(f"expected a 2-D gray or 3-D colour image, got shape {array.shape}")
    return np.ascontiguousarray(array, dtype=np.float32)


def central_square(image: np.ndarray) -> np.ndarray:
    """The largest centred square crop of a 2-D image."""
    rows, cols = image.shape[:2]
    side = min(rows, cols)
    r0, c0 = (rows - side) // 2, (cols - side) // 2
    return image[r0:r0 + side, c0:c0 + side]


@lru_cache(maxsize=64)
def reduction_matrix(size: int) -> np.ndarray:
    """The (ceil(size/2) x size) matrix of one pyramid reduction along an axis.

    Filtering with :data:`PYRAMID_KERNEL` under half-sample symmetric padding, then
    keeping every other sample from the first (as MATLAB's ``impyramid(I, 'reduce')``).
    """
    out = (size + 1) // 2
    matrix = np.zeros((out, size))
    for row in range(out):
        centre = 2 * row
        for tap, weight in zip(range(-2, 3), PYRAMID_KERNEL, strict=True):
            col = centre + tap
            if col < 0:
                col = -col - 1
            elif col >= size:
                col = 2 * size - col - 1
            matrix[row, col] += weight
    matrix.setflags(write=False)
    return matrix


@lru_cache(maxsize=64)
def pyramid_matrix(size: int, levels: int) -> np.ndarray:
    """The matrix of ``levels`` successive reductions along an axis of ``size`` samples."""
    matrix = np.eye(size)
    current = size
    for _ in range(levels):
        matrix = reduction_matrix(current) @ matrix
        current = (current + 1) // 2
    out = np.ascontiguousarray(matrix, dtype=np.float32)
    out.setflags(write=False)
    return out


def pyramid_reduce(image: np.ndarray, levels: int = 1) -> np.ndarray:
    """Reduce a 2-D image ``levels`` times by the Gaussian pyramid (float32)."""
    rows = pyramid_matrix(image.shape[0], levels)
    cols = pyramid_matrix(image.shape[1], levels)
    result: np.ndarray = rows @ np.asarray(image, dtype=np.float32) @ cols.T
    return result


def gaussian_pyramid(image: np.ndarray, min_size: int = 8) -> list[np.ndarray]:
    """The image and its successive reductions, down to ``min_size`` pixels on a side."""
    levels = [np.ascontiguousarray(image, dtype=np.float32)]
    while min(levels[-1].shape) // 2 >= min_size:
        levels.append(np.ascontiguousarray(pyramid_reduce(levels[-1])))
    return levels


def smooth_noise(size: int, seed: int = 0, smooth: int = 3) -> np.ndarray:
    """Seeded noise, box-smoothed over ``2 smooth + 1`` pixels along each axis, stretched to
    [0, 1]: a square float32 image with contrast at every scale a window sees.

    The scenes' ``"noise:SEED"`` (512 px) and the test kit's ``noise_texture`` are this
    image: one seed, one image, on every machine.
    """
    image = np.random.default_rng(seed).random((size, size))
    kernel = np.ones(2 * smooth + 1) / (2 * smooth + 1)
    for axis in (0, 1):
        image = np.apply_along_axis(lambda row: np.convolve(row, kernel, mode="same"), axis,
                                    image)
    image = (image - image.min()) / (image.max() - image.min())
    return np.ascontiguousarray(image, dtype=np.float32)
