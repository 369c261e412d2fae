"""Pixel boxes, the pinhole camera model and the vergence geometry of a symmetric head."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Box:
    """An integer pixel box in full-image coordinates (x right, y down), half-open."""

    x0: int
    y0: int
    width: int
    height: int

    @property
    def x1(self) -> int:
        return self.x0 + self.width

    @property
    def y1(self) -> int:
        return self.y0 + self.height

    @property
    def shape(self) -> tuple[int, int]:
        """The (rows, columns) shape of an array holding this box."""
        return (self.height, self.width)

    def expand(self, margin: int) -> Box:
        return Box(self.x0 - margin, self.y0 - margin, self.width + 2 * margin,
                   self.height + 2 * margin)

    def contains(self, other: Box) -> bool:
        return (self.x0 <= other.x0 and self.y0 <= other.y0
                and other.x1 <= self.x1 and other.y1 <= self.y1)

    def crop(self, image: np.ndarray, inner: Box) -> np.ndarray:
        """The part of ``image`` (which covers this box) that covers ``inner``."""
        if not self.contains(inner):
            raise ValueError(f"{inner} is not inside {self}")
        dx, dy = inner.x0 - self.x0, inner.y0 - self.y0
        return image[dy:dy + inner.height, dx:dx + inner.width]

    @staticmethod
    def bounding(xs: np.ndarray, ys: np.ndarray, margin: int = 0) -> Box:
        """The smallest box holding every point (xs, ys), grown by ``margin`` pixels."""
        x0 = math.floor(float(np.min(xs))) - margin
        y0 = math.floor(float(np.min(ys))) - margin
        x1 = math.ceil(float(np.max(xs))) + 1 + margin
        y1 = math.ceil(float(np.max(ys))) + 1 + margin
        return Box(x0, y0, x1 - x0, y1 - y0)


def render_on_sensor(box: Box, sensor: Box, render_inside: Callable[[Box], np.ndarray]
                     ) -> np.ndarray:
    """The float32 pixels of ``box``: ``render_inside`` draws the part of it on the sensor,
    the rest is 0 (what :meth:`vbench.api.Backend.render` promises)."""
    x0, y0 = max(box.x0, sensor.x0), max(box.y0, sensor.y0)
    x1, y1 = min(box.x1, sensor.x1), min(box.y1, sensor.y1)
    if x1 <= x0 or y1 <= y0:
        return np.zeros(box.shape, dtype=np.float32)
    inner = Box(x0, y0, x1 - x0, y1 - y0)
    pixels = render_inside(inner)
    if inner == box:
        return pixels
    out = np.zeros(box.shape, dtype=np.float32)
    out[y0 - box.y0:y1 - box.y0, x0 - box.x0:x1 - box.x0] = pixels
    return out


@dataclass(frozen=True)
class CameraModel:
    """A pinhole camera pair: image size, focal length and interocular baseline.

    The principal point is the image centre, ((width - 1) / 2, (height - 1) / 2) in
    pixel-centre coordinates, so a central box of even size is exactly symmetric.
    """

    width: int = 320
    height: int = 240
    focal_px: float = 257.0
    baseline_m: float = 0.068

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2.0

    @property
    def cy(self) -> float:
        return (self.height - 1) / 2.0

    @property
    def intrinsics(self) -> np.ndarray:
        """The 3x3 matrix K."""
        return np.array([[self.focal_px, 0.0, self.cx],
                         [0.0, self.focal_px, self.cy],
                         [0.0, 0.0, 1.0]])

    @property
    def sensor(self) -> Box:
        return Box(0, 0, self.width, self.height)

    def central_box(self, width: int, height: int) -> Box:
        """The box of the given size centred on the principal point."""
        if width > self.width or height > self.height or width < 1 or height < 1:
            raise ValueError(f"a {width}x{height} window does not fit a "
                             f"{self.width}x{self.height} image")
        return Box((self.width - width) // 2, (self.height - height) // 2, width, height)

    def target_vergence_deg(self, depth_m: float) -> float:
        """alpha* = 2 atan(b / 2d): the vergence fixating a point straight ahead at ``depth_m``."""
        return math.degrees(2.0 * math.atan(self.baseline_m / (2.0 * depth_m)))

    def zero_disparity_vergence_deg(self, depth_m: float, right_ray_yaw_rad: float) -> float:
        """The vergence at which the left eye's centre ray and a right-eye ray meet on the plane.

        The right ray points ``right_ray_yaw_rad`` outward (away from the nose) of the right
        eye's optical axis; the two rays meet on the fronto-parallel plane at ``depth_m``
        when tan(alpha/2) + tan(alpha/2 - yaw) = b/d. With yaw = 0 this is alpha*.
        """
        k = self.baseline_m / depth_m
        # T = tan(alpha/2), q = tan(-yaw): q T^2 - (2 + k q) T + (k - q) = 0; the root near
        # (k - q) / 2, rationalised so that it also holds as q -> 0
        q = math.tan(-right_ray_yaw_rad)
        b = 2.0 + k * q
        half_tan = 2.0 * (k - q) / (b + math.sqrt(b * b - 4.0 * q * (k - q)))
        return math.degrees(2.0 * math.atan(half_tan))

    def disparity_to_vergence_deg(self, disparity_px: float) -> float:
        """The vergence change 2 atan(d / 2f) that cancels a horizontal disparity of d px."""
        return math.degrees(2.0 * math.atan(disparity_px / (2.0 * self.focal_px)))


def rotation_x(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def apply_homography(h: np.ndarray, xs: np.ndarray,
                     ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map pixel coordinates through the 3x3 homography ``h``."""
    w = h[2, 0] * xs + h[2, 1] * ys + h[2, 2]
    return ((h[0, 0] * xs + h[0, 1] * ys + h[0, 2]) / w,
            (h[1, 0] * xs + h[1, 1] * ys + h[1, 2]) / w)
