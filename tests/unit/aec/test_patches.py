"""Pre-processing: windows, the pyramid, the patch grid and the per-eye normalisation."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from vbench.imaging import pyramid_reduce
from vbench_aec.patches import Scale

COARSE = Scale("coarse", 128, 3, 8, 1)
FINE = Scale("fine", 72, 0, 8, 8)


def frames(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return (rng.random((128, 128)).astype(np.float32), rng.random((128, 128)).astype(np.float32))


def normalise(patch: np.ndarray) -> np.ndarray:
    centred = patch - patch.mean()
    return centred / np.linalg.norm(centred)


def test_both_scales_have_81_patches_of_128() -> None:
    assert COARSE.reduced == 16 and COARSE.patches == 81
    assert FINE.reduced == 72 and FINE.patches == 81


def test_coarse_patches_are_the_reduced_window_at_stride_1() -> None:
    left, right = frames()
    out = COARSE.extract(left, right, np.empty((81, 128), np.float32))
    small_left, small_right = pyramid_reduce(left, 3), pyramid_reduce(right, 3)
    windows_left = sliding_window_view(small_left, (8, 8)).reshape(81, 64)
    windows_right = sliding_window_view(small_right, (8, 8)).reshape(81, 64)
    for p in (0, 8, 40, 80):
        np.testing.assert_allclose(out[p, :64], normalise(windows_left[p]), atol=1e-5)
        np.testing.assert_allclose(out[p, 64:], normalise(windows_right[p]), atol=1e-5)


def test_fine_patches_tile_the_central_72_window() -> None:
    left, right = frames(1)
    out = FINE.extract(left, right, np.empty((81, 128), np.float32))
    central = left[28:100, 28:100]
    for p in (0, 4, 80):
        r, c = divmod(p, 9)
        patch = central[8 * r:8 * r + 8, 8 * c:8 * c + 8].ravel()
        np.testing.assert_allclose(out[p, :64], normalise(patch), atol=1e-5)


def test_each_half_is_zero_mean_unit_norm_and_a_flat_patch_stays_zero() -> None:
    left, right = frames(2)
    right[:] = 0.5  # a textureless right eye
    out = FINE.extract(left, right, np.empty((81, 128), np.float32))
    np.testing.assert_allclose(out[:, :64].mean(axis=1), 0.0, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(out[:, :64], axis=1), 1.0, atol=1e-5)
    assert not out[:, 64:].any()


@pytest.mark.parametrize("scale", [COARSE, FINE])
def test_identical_eyes_give_identical_halves(scale: Scale) -> None:
    left, _ = frames(3)
    out = scale.extract(left, left.copy(), np.empty((81, 128), np.float32))
    np.testing.assert_array_equal(out[:, :64], out[:, 64:])


def test_foveal_weights_peak_at_the_centre_and_average_one() -> None:
    from vbench_aec.patches import Scale

    for scale in (Scale("coarse", 128, 3, 8, 1), Scale("fine", 72, 0, 8, 8)):
        weights = scale.foveal_weights(0.5).reshape(9, 9)
        assert weights.mean() == pytest.approx(1.0)
        assert weights[4, 4] == weights.max() and weights[0, 0] == weights.min()
        assert weights[0, 0] / weights[4, 4] == pytest.approx(np.exp(-4.0), rel=1e-5)
        np.testing.assert_allclose(weights, weights.T)
