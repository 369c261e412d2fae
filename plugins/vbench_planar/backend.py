"""The planar backend: a fronto-parallel textured square seen by two verging pinhole eyes.

Head frame: x right, y down, z forward, origin between the eyes; the plane is Z = d.
The left eye sits at (-b/2, 0, 0) and turns toward +x by alpha/2 (camera-to-world
rotation R_y(+alpha/2)); the right eye is its mirror image. A texel (s, t) of the
texture maps to the image by the plane-induced homography H = K R^T (M - C e3^T),
where M maps texel coordinates onto the plane and C is the eye's centre. Rendering
inverts H per pixel, so it is exact up to the texture sampling (bilinear, from the
pyramid level nearest the minification at the stimulus' depth: the same for both eyes).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import Field, field_validator

from vbench.api import Box, ComponentError, Eye, Texture, TextureResolver, no_texture_sets
from vbench.geometry import rotation_y
from vbench.imaging import gaussian_pyramid
from vbench_headmodel.backend import SimulatedHeadBackend, mip_level
from vbench_headmodel.simulated import SimulatedHeadParams


class PlanarParams(SimulatedHeadParams):
    """Parameters of the planar backend (defaults: the iCub of the paper)."""

    sampling: Literal["mipmap", "trilinear", "full"] = Field(
        "mipmap", description="texture sampling: the pyramid level nearest the depth's "
        "minification (mipmap), a blend of the two nearest (trilinear), or always the "
        "full-resolution texture (full: aliases beyond ~1 m)")
    scene: None = Field(
        None, description="not supported: planar renders one fronto-parallel "
        "plane; a scene of objects needs backend 'mujoco' or 'pybullet'")

    @field_validator("scene", mode="before")
    @classmethod
    def _no_scene(cls, value: object) -> None:
        if value is not None:
            raise ValueError("planar renders one fronto-parallel textured plane and shows no "
                             "scene of objects: use backend 'mujoco' or 'pybullet' for a "
                             "scene (docs/backends.md#scenes)")
        return None


class PlanarBackend(SimulatedHeadBackend[PlanarParams]):
    """Renders any pixel box of either eye by an exact plane-induced homography."""

    name = "planar"

    def __init__(self, params: PlanarParams | None = None,
                 textures: TextureResolver = no_texture_sets) -> None:
        super().__init__(params or PlanarParams(), textures=textures)
        self._pyramids: dict[str, list[np.ndarray]] = {}
        self._texture: Texture | None = None
        self._levels: list[np.ndarray] = []
        self._image_to_texel: dict[str, tuple[np.ndarray, bool]] = {}
        self._blend: tuple[int, float] = (0, 0.0)
        from vbench_planar import sampler  # numba loads with the first backend built

        self._kernels = (sampler.render_separable, sampler.render_general)

    # --- state ---------------------------------------------------------------------

    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        if depth_m <= 0:
            raise ComponentError(f"planar: stimulus depth must be positive, got {depth_m}")
        self._check_texture(texture)
        if texture.name not in self._pyramids:
            self._pyramids[texture.name] = gaussian_pyramid(texture.pixels)
        self._texture = texture
        self._levels = self._pyramids[texture.name]
        self._depth = float(depth_m)
        self._image_to_texel.clear()
        self._blend = self._level_blend()

    def _eyes_moved(self) -> None:
        self._image_to_texel.clear()

    # --- geometry ------------------------------------------------------------------

    def eye_pose(self, eye: Eye) -> tuple[np.ndarray, np.ndarray]:
        """The eye's camera-to-world rotation and centre."""
        half = math.radians(self._vergence) / 2.0
        b = self.camera.baseline_m
        if eye == "left":
            return rotation_y(+half), np.array([-b / 2.0, 0.0, 0.0])
        return rotation_y(-half), np.array([+b / 2.0, 0.0, 0.0])

    def texel_to_image(self, eye: Eye) -> np.ndarray:
        """The homography from level-0 texel coordinates to the eye's pixel coordinates."""
        step, offset = self._texel_geometry()
        plane = np.array([[step, 0.0, offset], [0.0, step, offset], [0.0, 0.0, self._depth]])
        rotation, centre = self.eye_pose(eye)
        plane[:, 2] -= centre
        homography: np.ndarray = self.camera.intrinsics @ rotation.T @ plane
        return homography

    def _texel_geometry(self) -> tuple[float, float]:
        """(metres per texel, plane coordinate of texel 0's centre): M's entries."""
        n = self._texture_size()
        side = self.params.plane_size_m
        return side / n, side * (0.5 / n - 0.5)

    def _texture_size(self) -> int:
        if self._texture is None:
            raise ComponentError("planar: render called before set_stimulus")
        return int(self._texture.pixels.shape[0])

    def _level_blend(self) -> tuple[int, float]:
        """The pyramid level (and blend weight of the next) for the current depth.

        The level is log2 of the texels per pixel at the fixation point: the same for
        both eyes, so sampling never creates a disparity.
        """
        sampling = self.params.sampling
        if sampling == "full" or len(self._levels) == 1:
            return 0, 0.0
        level = mip_level(self._plane_texels_per_pixel(self._texture_size()), len(self._levels))
        if sampling == "mipmap":
            return round(level), 0.0
        lower = min(int(level), len(self._levels) - 2)
        return lower, level - lower

    # --- rendering -----------------------------------------------------------------

    def image_to_texel(self, eye: Eye) -> tuple[np.ndarray, bool]:
        """The inverse homography (pixel -> level-0 texel) and whether it is separable.

        In closed form, H^-1 = P^-1 R K^-1 with P = M - C e3^T: no matrix inversion in
        the loop. Cached until the pose or the stimulus changes.
        """
        cached = self._image_to_texel.get(eye)
        if cached is None:
            f, cx, cy = self.camera.focal_px, self.camera.cx, self.camera.cy
            step, offset = self._texel_geometry()
            half = math.radians(self._vergence) / 2.0
            sign = 1.0 if eye == "left" else -1.0
            c, s = math.cos(half), sign * math.sin(half)  # R = R_y(+-half)
            eye_x = -sign * self.camera.baseline_m / 2.0
            d = self._depth
            # R K^-1, row by row; then P^-1 = [[1/step, 0, -(offset - eye_x)/(step d)],
            # [0, 1/step, -offset/(step d)], [0, 0, 1/d]] on the left
            # (written out in scalars: this runs for each eye at every step)
            r00, r02 = c / f, -c * cx / f + s
            r11, r12 = 1.0 / f, -cy / f
            r20, r22 = -s / f, s * cx / f + c
            a0, a1 = -(offset - eye_x) / d, -offset / d
            last = r22 / d  # normalised in floats: each step the eyes move, so per render
            top = ((r00 + a0 * r20) / step / last, (0.0 + a0 * 0.0) / step / last,
                   (r02 + a0 * r22) / step / last)
            middle = ((0.0 + a1 * r20) / step / last, (r11 + a1 * 0.0) / step / last,
                      (r12 + a1 * r22) / step / last)
            bottom = (r20 / d / last, 0.0 / d / last, last / last)
            inverse = np.array((top, middle, bottom))
            separable = top[1] == 0.0 and bottom[1] == 0.0
            cached = (inverse, separable)
            self._image_to_texel[eye] = cached
        return cached

    def _has_stimulus(self) -> bool:
        return self._texture is not None

    def _render_inside(self, eye: Eye, box: Box) -> np.ndarray:
        inverse, separable = self.image_to_texel(eye)
        lower, weight = self._blend
        out = self._render_level(inverse, separable, box, lower)
        if weight > 0.0:
            coarse = self._render_level(inverse, separable, box, lower + 1)
            out += np.float32(weight) * (coarse - out)
        return out

    def _render_level(self, inverse: np.ndarray, separable: bool, box: Box,
                      level: int) -> np.ndarray:
        kernel = self._kernels[0] if separable else self._kernels[1]
        out = np.empty(box.shape, dtype=np.float32)
        kernel(out, inverse, box.x0, box.y0, self._levels[level], 0.5 ** level,
               self.params.background)
        return out
