"""Boxes and the camera model: windows, targets and the zero-disparity solver."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vbench.api import Box, CameraModel


def test_central_box_is_symmetric_about_the_principal_point() -> None:
    camera = CameraModel()
    box = camera.central_box(128, 128)
    assert (box.x0, box.y0, box.x1, box.y1) == (96, 56, 224, 184)
    assert (box.x0 + box.x1 - 1) / 2 == camera.cx and (box.y0 + box.y1 - 1) / 2 == camera.cy
    with pytest.raises(ValueError, match="does not fit"):
        camera.central_box(400, 10)


def test_box_helpers() -> None:
    box = Box(2, 3, 10, 5)
    assert box.shape == (5, 10) and box.expand(1) == Box(1, 2, 12, 7)
    assert Box.bounding(np.array([1.2, 4.0]), np.array([0.5, 2.5])) == Box(1, 0, 4, 4)
    image = np.arange(12 * 7).reshape(7, 12)
    np.testing.assert_array_equal(box.expand(1).crop(image, box), image[1:6, 1:11])
    with pytest.raises(ValueError):
        box.crop(image, box.expand(1))


def test_zero_disparity_vergence() -> None:
    camera = CameraModel()
    for depth in (0.5, 1.0, 2.0):
        assert camera.zero_disparity_vergence_deg(depth, 0.0) == pytest.approx(
            camera.target_vergence_deg(depth))
        for yaw in (math.radians(3.0), math.radians(-1.5)):
            alpha = math.radians(camera.zero_disparity_vergence_deg(depth, yaw))
            left = -0.034 + depth * math.tan(alpha / 2)
            right = 0.034 - depth * math.tan(alpha / 2 - yaw)
            assert left == pytest.approx(right, abs=1e-12)  # the rays meet on the plane
    assert camera.disparity_to_vergence_deg(257 * math.tan(math.radians(1.0))) == \
        pytest.approx(2 * math.degrees(math.atan(math.tan(math.radians(1.0)) / 2)))


def test_render_on_sensor_draws_only_the_sensor_part() -> None:
    from vbench.geometry import Box, render_on_sensor

    asked: list[Box] = []

    def draw(inner: Box) -> np.ndarray:
        asked.append(inner)
        return np.ones(inner.shape, np.float32)

    sensor = Box(0, 0, 320, 240)
    out = render_on_sensor(Box(-4, -2, 10, 6), sensor, draw)
    assert asked == [Box(0, 0, 6, 4)] and out.shape == (6, 10)
    assert out[2:, 4:].all() and not out[:2].any() and not out[:, :4].any()
    assert not render_on_sensor(Box(400, 0, 5, 5), sensor, draw).any() and len(asked) == 1
