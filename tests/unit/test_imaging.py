"""Grayscale conversion and the Gaussian pyramid (MATLAB's rgb2gray and impyramid), and
the seeded smooth noise."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
from scipy import ndimage

from vbench.api import no_texture_sets
from vbench.imaging import (
    PYRAMID_KERNEL,
    central_square,
    gaussian_pyramid,
    pyramid_reduce,
    reduction_matrix,
    smooth_noise,
    to_gray,
)
from vbench.scene import scene_texture
from vbench.testing import noise_texture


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


def test_smooth_noise_is_the_one_noise_of_scenes_and_the_kit() -> None:
    """The image of ``"noise:SEED"`` scenes in published runs: its bytes must not change."""
    pixels = smooth_noise(512, 7)
    assert pixels.dtype == np.float32 and pixels.shape == (512, 512)
    assert pixels.flags.c_contiguous and pixels.min() == 0.0 and pixels.max() == 1.0
    assert hashlib.sha256(pixels.tobytes()).hexdigest() == (
        "3eae9ed4ef25f29206b5221e479fc3ecfed6ac377828cc81317c93f461b97618")
    assert np.array_equal(noise_texture(512, seed=7).pixels, pixels)
    texture = scene_texture("noise:7", no_texture_sets)
    assert texture is not None and np.array_equal(texture.pixels, pixels)
    assert not np.array_equal(smooth_noise(512, 8), pixels)
