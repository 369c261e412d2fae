"""Grayscale conversion and the Gaussian pyramid (MATLAB's rgb2gray and impyramid)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from vbench.imaging import (
    PYRAMID_KERNEL,
    central_square,
    gaussian_pyramid,
    pyramid_reduce,
    reduction_matrix,
    to_gray,
)


def test_gray_uses_the_luma_weights_and_scales_integers() -> None:
    rgb = np.zeros((2, 2, 3), np.uint8)
    rgb[0, 0] = (255, 0, 0)
    rgb[0, 1] = (0, 255, 0)
    rgb[1, 0] = (0, 0, 255)
    rgb[1, 1] = (255, 255, 255)
    gray = to_gray(rgb)
    assert gray.dtype == np.float32
    np.testing.assert_allclose(gray, [[0.2989, 0.5870], [0.1140, 0.9999]], atol=1e-6)
    assert to_gray(np.ones((3, 3, 4))).shape == (3, 3)
    with pytest.raises(ValueError):
        to_gray(np.zeros(5))


def test_reduction_is_filter_then_keep_even_samples() -> None:
    rng = np.random.default_rng(0)
    image = rng.random((16, 12))
    filtered = ndimage.correlate1d(image, PYRAMID_KERNEL, axis=0, mode="reflect")
    filtered = ndimage.correlate1d(filtered, PYRAMID_KERNEL, axis=1, mode="reflect")
    np.testing.assert_allclose(pyramid_reduce(image), filtered[::2, ::2], atol=1e-6)
    assert reduction_matrix(7).shape == (4, 7)
    np.testing.assert_allclose(reduction_matrix(9).sum(axis=1), 1.0)


def test_three_reductions_take_128_to_16() -> None:
    image = np.random.default_rng(1).random((128, 128)).astype(np.float32)
    once = pyramid_reduce(pyramid_reduce(pyramid_reduce(image)))
    np.testing.assert_allclose(pyramid_reduce(image, 3), once, atol=1e-5)
    assert once.shape == (16, 16)


def test_pyramid_and_square_crop() -> None:
    levels = gaussian_pyramid(np.zeros((100, 100), np.float32), min_size=8)
    assert [level.shape[0] for level in levels] == [100, 50, 25, 13]
    assert central_square(np.zeros((4, 10))).shape == (4, 4)
