"""Rotations of the right camera about its optical centre: the homography H = K R K^-1.

R = R_x(r_x) R_y(r_y) R_z(r_z), as the appendix of the paper, with r_x = tilt,
r_y = -pan, r_z = roll. A pixel at p moves to H p; the output samples the input at
H^-1 p' by cubic convolution, 0 outside the sensor. Conventions (x right, y down):

- a positive tilt moves the image content up by f tan(tilt) px at the centre;
- a positive pan turns the right camera outward (away from the nose): the content
  moves left by f tan(pan) px, and the eyes must converge about ``pan`` degrees
  more to null the disparity at the fixation point (so a pan of a few degrees keeps
  the target inside the vergence range [0, 20] at every depth of the protocol; the
  protocol finds the target from :meth:`CameraRotation.source_point`, exactly, for any
  combination of angles);
- a positive roll turns the content clockwise on screen about the centre.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import Field

from vbench.api import Box, CameraModel, Params, Perturbation, PerturbationContext
from vbench.geometry import apply_homography, rotation_x, rotation_y, rotation_z

MAX_ANGLE_DEG = 45.0


class AngleParams(Params):
    """One rotation angle."""

    angle: float = Field(..., ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, description="degrees",
                         examples=[2.0])


class RotationParams(Params):
    """The three rotation angles of the right camera, in degrees."""

    tilt: float = Field(0.0, ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, description="about x, deg")
    pan: float = Field(0.0, ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, description="about y, deg")
    roll: float = Field(0.0, ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG, description="about z, deg")


class CameraRotation(Perturbation):
    """The right image warped as if its camera were rotated by (tilt, pan, roll)."""

    def __init__(self, camera: CameraModel, tilt_deg: float = 0.0, pan_deg: float = 0.0,
                 roll_deg: float = 0.0) -> None:
        self.camera = camera
        self.tilt_deg, self.pan_deg, self.roll_deg = tilt_deg, pan_deg, roll_deg
        rotation = (rotation_x(math.radians(tilt_deg)) @ rotation_y(math.radians(-pan_deg))
                    @ rotation_z(math.radians(roll_deg)))
        k = camera.intrinsics
        self.homography = k @ rotation @ np.linalg.inv(k)
        self.inverse = np.linalg.inv(self.homography)
        from vbench_perturbations.warp import warp_cubic  # numba loads with the first insult

        self._warp = warp_cubic

    @classmethod
    def from_params(cls, params: RotationParams, context: PerturbationContext
                    ) -> CameraRotation:
        return cls(context.camera, params.tilt, params.pan, params.roll)

    @classmethod
    def tilt(cls, params: AngleParams, context: PerturbationContext) -> CameraRotation:
        return cls(context.camera, tilt_deg=params.angle)

    @classmethod
    def pan(cls, params: AngleParams, context: PerturbationContext) -> CameraRotation:
        return cls(context.camera, pan_deg=params.angle)

    @classmethod
    def roll(cls, params: AngleParams, context: PerturbationContext) -> CameraRotation:
        return cls(context.camera, roll_deg=params.angle)

    def source_box(self, box: Box) -> Box:
        xs = np.array([box.x0, box.x1 - 1, box.x0, box.x1 - 1], dtype=float)
        ys = np.array([box.y0, box.y0, box.y1 - 1, box.y1 - 1], dtype=float)
        sx, sy = apply_homography(self.inverse, xs, ys)
        return Box.bounding(sx, sy, margin=2)

    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        out = np.empty(box.shape, dtype=np.float32)
        self._warp(np.ascontiguousarray(image, dtype=np.float32), source.x0, source.y0, out,
                   box.x0, box.y0, self.inverse, 0.0)
        return out

    def source_point(self, x: float, y: float) -> tuple[float, float]:
        """Where output pixel (x, y) samples the input: H^-1 (x, y)."""
        sx, sy = apply_homography(self.inverse, np.array([x]), np.array([y]))
        return float(sx[0]), float(sy[0])
