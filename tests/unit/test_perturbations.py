"""Blur, roll, tilt and pan of the right camera (docs/model.md), and their composition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from scipy import ndimage
from support import measure_shift

from vbench._engine.observation import Eyes, ScheduledPerturbation
from vbench._engine.schedules import InsultSchedule
from vbench.api import Box, CameraModel
from vbench.geometry import apply_homography
from vbench_perturbations import AngleParams, BlurParams, CameraRotation, GaussianBlur
from vbench_perturbations.blur import gaussian_kernel
from vbench_perturbations.warp import warp_cubic
from vbench_planar import PlanarBackend

CAMERA = CameraModel()
F = CAMERA.focal_px


@pytest.fixture
def backend(natural) -> PlanarBackend:  # type: ignore[no-untyped-def]
    planar = PlanarBackend()
    planar.set_stimulus(natural.textures[7], 0.8)
    planar.set_vergence(planar.target_vergence_deg())
    return planar


def right_views(backend: PlanarBackend, perturbation, window=None):  # type: ignore[no-untyped-def]
    plain = Eyes(backend, [], window)
    bent = Eyes(backend, [ScheduledPerturbation("p", perturbation)], window)
    if window is None:
        return plain.full_frame().right, bent.full_frame().right
    return plain.observe().right, bent.observe().right


@pytest.mark.parametrize("tilt", [2.0, 6.0, 16.0])
def test_tilt_moves_the_centre_up_by_f_tan_t(backend: PlanarBackend, tilt: float) -> None:
    reference, tilted = right_views(backend, CameraRotation(CAMERA, tilt_deg=tilt))
    shift, peak = measure_shift(reference, tilted, size=24, search=90, axis=0)
    assert peak > 0.9
    assert shift == pytest.approx(-F * math.tan(math.radians(tilt)), abs=0.5)
    if tilt <= 6.0:  # a strong tilt shears the patch too much for a sideways check
        sideways, _ = measure_shift(reference, tilted, size=24, search=5, axis=1)
        assert abs(sideways) < 0.5


def test_tilt_homography_maps_the_centre_exactly() -> None:
    rotation = CameraRotation(CAMERA, tilt_deg=6.0)
    x, y = apply_homography(rotation.homography, np.array([CAMERA.cx]), np.array([CAMERA.cy]))
    assert x[0] == pytest.approx(CAMERA.cx)
    assert y[0] == pytest.approx(CAMERA.cy - F * math.tan(math.radians(6.0)))


@pytest.mark.parametrize("roll", [5.0, 15.0, 25.0])
def test_roll_rotates_about_the_centre(roll: float) -> None:
    rotation = CameraRotation(CAMERA, roll_deg=roll)
    xs = np.array([CAMERA.cx, CAMERA.cx + 60.0])
    ys = np.array([CAMERA.cy, CAMERA.cy])
    x, y = apply_homography(rotation.homography, xs, ys)
    assert (x[0], y[0]) == pytest.approx((CAMERA.cx, CAMERA.cy))
    angle = math.radians(roll)
    assert (x[1], y[1]) == pytest.approx((CAMERA.cx + 60 * math.cos(angle),
                                          CAMERA.cy + 60 * math.sin(angle)))
    # and the warped image agrees: a bright dot 60 px right of centre turns clockwise
    image = np.zeros((CAMERA.height, CAMERA.width), np.float32)
    image[119:121, 219:221] = 1.0  # centred on (cx + 60, cy) = (219.5, 119.5)
    sensor = CAMERA.sensor
    out = rotation.apply(image, sensor, sensor)
    rows, cols = np.mgrid[0:CAMERA.height, 0:CAMERA.width]
    weight = np.clip(out, 0, None)
    cx, cy = (weight * cols).sum() / weight.sum(), (weight * rows).sum() / weight.sum()
    assert cx == pytest.approx(CAMERA.cx + 60 * math.cos(angle), abs=0.3)
    assert cy == pytest.approx(CAMERA.cy + 60 * math.sin(angle), abs=0.3)


def test_roll_keeps_the_centre_patch_in_place(backend: PlanarBackend) -> None:
    reference, rolled = right_views(backend, CameraRotation(CAMERA, roll_deg=5.0), (128, 128))
    for axis in (0, 1):
        shift, _ = measure_shift(reference, rolled, size=16, search=4, axis=axis)
        assert abs(shift) < 0.3


@pytest.mark.parametrize(("pan", "depth"), [(2.0, 0.5), (2.0, 2.0), (4.0, 0.5), (4.0, 1.2),
                                            (4.0, 2.0), (-3.0, 0.5)])
def test_pan_is_compensated_by_vergence(backend: PlanarBackend, pan: float,
                                        depth: float) -> None:
    """At the declared target the centre disparity vanishes; a positive pan raises it."""
    backend.set_stimulus(backend._texture, depth)  # type: ignore[arg-type]
    eyes = Eyes(backend, [ScheduledPerturbation("pan", CameraRotation(CAMERA, pan_deg=pan))],
                (128, 128))
    target, nominal = eyes.target_vergence_deg()
    assert nominal == pytest.approx(backend.target_vergence_deg())
    assert target - nominal == pytest.approx(pan, abs=0.02)
    backend.set_vergence(target)
    frame = eyes.observe()
    shift, peak = measure_shift(frame.left, frame.right)
    assert abs(shift) < 0.25 and peak > 0.98
    backend.set_vergence(nominal)
    frame = eyes.observe()
    shift, _ = measure_shift(frame.left, frame.right, search=25)
    assert shift == pytest.approx(-pan * F * math.tan(math.radians(1.0)), rel=0.1)


def target_of(backend: PlanarBackend, *perturbations) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    eyes = Eyes(backend, [ScheduledPerturbation("p", p) for p in perturbations], (128, 128))
    return eyes.target_vergence_deg()


def test_tilt_roll_and_blur_alone_leave_the_target_at_alpha_star(
        backend: PlanarBackend) -> None:
    for insult in (CameraRotation(CAMERA, tilt_deg=6.0), CameraRotation(CAMERA, roll_deg=15),
                   GaussianBlur(4.0)):
        target, nominal = target_of(backend, insult)
        assert target == pytest.approx(nominal, abs=1e-9)
    assert GaussianBlur(4.0).source_point(10.0, 20.0) == (10.0, 20.0)


def test_chained_and_combined_rotations_move_the_target_as_the_centre_ray(
        backend: PlanarBackend) -> None:
    """Two pans of 2 deg act as one of 4; a tilt with a roll moves the centre sideways."""
    twice, nominal = target_of(backend, CameraRotation(CAMERA, pan_deg=2.0),
                               CameraRotation(CAMERA, pan_deg=2.0))
    once, _ = target_of(backend, CameraRotation(CAMERA, pan_deg=4.0))
    assert twice == pytest.approx(once, abs=0.01) and once - nominal == pytest.approx(4, abs=0.02)
    combined = CameraRotation(CAMERA, tilt_deg=6.0, roll_deg=15.0)
    target, nominal = target_of(backend, combined)
    x, _ = combined.source_point(CAMERA.cx, CAMERA.cy)
    assert abs(x - CAMERA.cx) > 5.0  # the warped centre shows a point off to the side
    yaw = math.atan((x - CAMERA.cx) / F)
    assert target == pytest.approx(CAMERA.zero_disparity_vergence_deg(backend.depth_m, yaw))
    assert abs(target - nominal) > 1.0


@pytest.mark.parametrize(("sigma", "support"), [(1.0, 3.0), (4.0, 3.0), (16.0, 3.0),
                                                (4.0, 2.0), (4.0, 1.5)])
def test_blur_kernel_is_a_normalised_gaussian_of_size_2_ceil_k_sigma_plus_1(
        sigma: float, support: float) -> None:
    kernel = gaussian_kernel(sigma, support)
    assert kernel.size == 2 * math.ceil(support * sigma) + 1
    assert kernel.sum() == pytest.approx(1.0)
    x = np.arange(kernel.size) - kernel.size // 2
    np.testing.assert_allclose(kernel / kernel.max(), np.exp(-x ** 2 / (2 * sigma ** 2)))


@pytest.mark.parametrize(("sigma", "support"), [(1.0, 3.0), (4.0, 3.0), (4.0, 2.0)])
def test_blur_equals_a_direct_2d_filter(sigma: float, support: float) -> None:
    rng = np.random.default_rng(3)
    blur = GaussianBlur(sigma, support)
    box = Box(40, 30, 50, 40)
    source = blur.source_box(box)
    image = rng.random(source.shape).astype(np.float32)
    kernel_1d = gaussian_kernel(sigma, support)
    kernel_2d = np.outer(kernel_1d, kernel_1d)  # fspecial('gaussian', S, sigma)
    expected = ndimage.correlate(image.astype(np.float64), kernel_2d, mode="constant")
    r = blur.radius
    np.testing.assert_allclose(blur.apply(image, source, box), expected[r:-r, r:-r], atol=1e-5)


def test_a_shorter_support_truncates_the_blur_and_keeps_the_default_bits() -> None:
    rng = np.random.default_rng(4)
    image = rng.random((120, 120)).astype(np.float32)
    box = Box(30, 30, 40, 40)

    def blurred(blur: GaussianBlur) -> np.ndarray:
        source = blur.source_box(box)
        return blur.apply(source.crop(image, source), source, box)
    assert np.array_equal(blurred(GaussianBlur(4.0)), blurred(GaussianBlur(4.0, 3.0)))
    short = GaussianBlur(4.0, 2.0)
    assert short.radius == 8 and short.source_box(box) == box.expand(8)
    assert not np.allclose(blurred(short), blurred(GaussianBlur(4.0)), atol=1e-4)


def test_cubic_warp_with_identity_reproduces_the_image() -> None:
    rng = np.random.default_rng(0)
    image = rng.random((30, 40)).astype(np.float32)
    out = np.empty((20, 30), np.float32)
    warp_cubic(image, 0, 0, out, 5, 4, np.eye(3), 0.0)
    np.testing.assert_allclose(out, image[4:24, 5:35], atol=1e-6)


def test_cubic_warp_reproduces_a_quadratic_under_a_subpixel_shift() -> None:
    rows, cols = np.mgrid[0:30, 0:30].astype(np.float64)
    image = (0.01 * cols ** 2 + 0.3 * rows).astype(np.float32)
    shift = np.array([[1.0, 0.0, 0.37], [0.0, 1.0, -0.21], [0.0, 0.0, 1.0]])
    out = np.empty((10, 10), np.float32)
    warp_cubic(image, 0, 0, out, 10, 10, shift, 0.0)
    r, c = np.mgrid[10:20, 10:20].astype(np.float64)
    np.testing.assert_allclose(out, 0.01 * (c + 0.37) ** 2 + 0.3 * (r - 0.21), atol=2e-4)


def test_perturbations_compose_in_order(backend: PlanarBackend) -> None:
    blur, tilt = GaussianBlur(2.0), CameraRotation(CAMERA, tilt_deg=4.0)
    eyes = Eyes(backend, [ScheduledPerturbation("blur", blur),
                          ScheduledPerturbation("tilt", tilt)], (64, 64))
    composed = eyes.observe().right
    window = CAMERA.central_box(64, 64)
    tilt_source = tilt.source_box(window)
    blur_source = blur.source_box(tilt_source)
    manual = tilt.apply(blur.apply(backend.render("right", blur_source), blur_source,
                                   tilt_source), tilt_source, window)
    np.testing.assert_array_equal(composed, manual)
    assert composed.shape == (64, 64)


def test_onset_switches_a_perturbation_on(backend: PlanarBackend) -> None:
    eyes = Eyes(backend, [ScheduledPerturbation("blur", GaussianBlur(4.0), InsultSchedule(100))],
                (32, 32))
    eyes.set_iteration(99)
    sharp = eyes.observe().right
    eyes.set_iteration(100)
    blurred = eyes.observe().right
    assert blurred.std() < sharp.std()
    eyes.set_iteration(None)
    np.testing.assert_array_equal(eyes.observe().right, blurred)


def test_parameters_are_validated() -> None:
    with pytest.raises(ValidationError):
        BlurParams(sigma=0)
    with pytest.raises(ValidationError):
        AngleParams(angle=90)
    with pytest.raises(ValidationError):
        AngleParams()  # type: ignore[call-arg]
