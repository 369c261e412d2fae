"""The planar backend's geometry: the views match at alpha*, 1 deg shows as f tan(1 deg) px."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from support import measure_shift, ncc

from vbench.api import Box, Texture
from vbench_planar import PlanarBackend, PlanarParams
from vbench_planar.sampler import render_general

DEPTHS = (0.5, 1.0, 2.0)


@pytest.fixture
def backend(natural) -> PlanarBackend:  # type: ignore[no-untyped-def]
    planar = PlanarBackend()
    planar.set_stimulus(natural.textures[5], 1.0)
    return planar


def stereo(backend: PlanarBackend, size: int = 128) -> tuple[np.ndarray, np.ndarray]:
    box = backend.camera.central_box(size, size)
    return backend.render("left", box), backend.render("right", box)


@pytest.mark.parametrize("depth", DEPTHS)
def test_central_windows_match_at_target_vergence(backend: PlanarBackend, natural,
                                                  depth: float) -> None:
    for texture in natural.textures[:6]:
        backend.set_stimulus(texture, depth)
        backend.set_vergence(backend.target_vergence_deg())
        left, right = stereo(backend, 32)
        assert ncc(left, right) > 0.99


@pytest.mark.parametrize("depth", DEPTHS)
@pytest.mark.parametrize("offset", [-1.0, 1.0])
def test_one_degree_of_vergence_error_is_f_tan_one_degree_of_disparity(
        backend: PlanarBackend, depth: float, offset: float) -> None:
    backend.set_stimulus(backend._texture, depth)  # type: ignore[arg-type]
    backend.set_vergence(backend.target_vergence_deg() + offset)
    left, right = stereo(backend)
    shift, peak = measure_shift(left, right)
    # under-converged (offset < 0): the fixated point lies left of centre in the right view
    expected = offset * 257.0 * math.tan(math.radians(1.0))
    assert peak > 0.9
    assert shift == pytest.approx(expected, abs=0.25)


def test_target_vergence_formula(backend: PlanarBackend) -> None:
    backend.set_stimulus(backend._texture, 0.5)  # type: ignore[arg-type]
    assert backend.target_vergence_deg() == pytest.approx(
        math.degrees(2 * math.atan(0.068 / 1.0)))
    assert backend.camera.target_vergence_deg(2.0) == pytest.approx(1.9478, abs=1e-3)


def test_vergence_is_clipped_to_its_range(backend: PlanarBackend) -> None:
    assert backend.set_vergence(35.0) == 20.0
    assert backend.set_vergence(-3.0) == 0.0


def test_separable_kernel_matches_the_general_homography(backend: PlanarBackend) -> None:
    for depth, offset in [(0.6, 0.0), (1.9, 3.0), (1.2, -5.0)]:
        backend.set_stimulus(backend._texture, depth)  # type: ignore[arg-type]
        backend.set_vergence(backend.target_vergence_deg() + offset)
        box = backend.camera.central_box(128, 128)
        fast = backend.render("right", box)
        inverse, separable = backend.image_to_texel("right")
        level, _ = backend._blend
        general = np.empty_like(fast)
        render_general(general, inverse, box.x0, box.y0, backend._levels[level], 0.5 ** level,
                       backend.params.background)
        assert separable
        np.testing.assert_allclose(fast, general, atol=1e-5)


def test_pixels_off_the_sensor_are_zero_and_off_the_plane_background(natural) -> None:
    planar = PlanarBackend(PlanarParams(background=0.25))
    planar.set_stimulus(natural.textures[0], 2.0)
    planar.set_vergence(planar.target_vergence_deg())
    image = planar.render("left", Box(-10, -10, 340, 260))
    assert np.all(image[:10, :] == 0.0) and np.all(image[:, :10] == 0.0)
    assert np.all(image[-10:, :] == 0.0)
    # at 2 m the 1 m plane spans ~128 px: the image corners show the background
    assert image[20, 20] == pytest.approx(0.25)
    inside = planar.render("left", planar.camera.central_box(64, 64))
    assert inside.std() > 0.01


def test_render_returns_the_requested_box(backend: PlanarBackend) -> None:
    box = Box(3, 7, 50, 20)
    image = backend.render("left", box)
    assert image.shape == (20, 50) and image.dtype == np.float32
    full = backend.render("left", backend.camera.sensor)
    np.testing.assert_array_equal(image, full[7:27, 3:53])


def test_both_eyes_sample_the_same_pyramid_level(backend: PlanarBackend) -> None:
    """Mipmapping never creates a disparity: at alpha* the windows still match at 2 m."""
    backend.set_stimulus(backend._texture, 2.0)  # type: ignore[arg-type]
    assert backend._blend[0] == 2
    backend.set_vergence(backend.target_vergence_deg())
    shift, peak = measure_shift(*stereo(backend))
    assert abs(shift) < 0.1 and peak > 0.99


@pytest.mark.parametrize("sampling", ["mipmap", "trilinear", "full"])
def test_sampling_modes_render(natural, sampling: str) -> None:
    planar = PlanarBackend(PlanarParams(sampling=sampling))
    planar.set_stimulus(natural.textures[1], 1.5)
    planar.set_vergence(planar.target_vergence_deg())
    left, right = stereo(planar, 32)
    assert ncc(left, right) > 0.98


def test_render_before_stimulus_is_an_error() -> None:
    with pytest.raises(Exception, match="set_stimulus"):
        PlanarBackend().render("left", Box(0, 0, 8, 8))


def test_non_square_texture_is_rejected() -> None:
    with pytest.raises(Exception, match="square"):
        PlanarBackend().set_stimulus(Texture("x", np.zeros((8, 9), np.float32)), 1.0)


def test_params_are_validated() -> None:
    with pytest.raises(ValidationError):
        PlanarParams(focal_px=-1)
    with pytest.raises(ValidationError, match="vergence_min_deg"):
        PlanarParams(vergence_min_deg=10, vergence_max_deg=5)
    with pytest.raises(ValidationError):
        PlanarParams(sampling="nearest")  # type: ignore[arg-type]


def test_closed_form_inverse_homography_matches_numerical_inversion(
        backend: PlanarBackend) -> None:
    for depth, vergence in [(0.5, 3.0), (1.7, 12.0), (1.0, 0.0)]:
        backend.set_stimulus(backend._texture, depth)  # type: ignore[arg-type]
        backend.set_vergence(vergence)
        for eye in ("left", "right"):
            inverse, separable = backend.image_to_texel(eye)
            numeric = np.linalg.inv(backend.texel_to_image(eye))
            np.testing.assert_allclose(inverse, numeric / numeric[2, 2], rtol=1e-10,
                                       atol=1e-12)
            assert separable


def test_the_gaze_follows_the_plane_and_the_surround_shows_beyond_it(natural) -> None:
    """gaze_hit is the plane at each new depth; the window's surfaces: the plane alone
    while it fills the view, then the gray surround beyond its 1 m side (at 3 m a 128 px
    window spans 2 * 3 * 64 / 257 = 1.49 m, of which the plane covers 1 m each way)."""
    backend = PlanarBackend()
    window = backend.camera.central_box(128, 128)
    for depth in (0.5, 1.5):
        backend.set_stimulus(natural.textures[0], depth)
        assert backend.gaze_hit().depth_m == depth and backend.gaze_hit().surface == "stimulus"
        backend.set_vergence(backend.target_vergence_deg())
        assert backend.surface_shares("left", window) == {"stimulus": 1.0}
    backend.set_stimulus(natural.textures[0], 3.0)
    backend.set_vergence(backend.target_vergence_deg())
    shares = backend.surface_shares("right", window, step=1)
    span = 2 * 3.0 * 64 / backend.camera.focal_px
    assert shares["stimulus"] == pytest.approx((1.0 / span) ** 2, abs=0.01)
    assert shares["surround"] == pytest.approx(1.0 - shares["stimulus"])
    with pytest.raises(ValueError, match="step"):
        backend.surface_shares("left", window, step=0)
