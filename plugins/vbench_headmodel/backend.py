"""What the simulated-head backends (planar, mujoco, pybullet) share: one base class.

:class:`SimulatedHeadBackend` holds the state every one of them keeps (the camera, the
vergence range and the vergence, the stimulus' depth, the scene's objects, their fixed
textures and where they stand, the gaze ray's hit) and the plumbing around it: the
vergence clipped to the range, the stimulus checks, the scene placed and checked in
view, the ground truth (``depth_m``, :meth:`gaze_hit`), the render clipped to the
sensor, the closed state. A subclass draws: it implements :meth:`_render_inside` (a
box inside the sensor) and, for scenes, :meth:`_cast_gaze`, and reacts to a motion of
the eyes in :meth:`_eyes_moved`.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from collections import Counter
from typing import ClassVar, Generic, Self, TypeVar

import numpy as np

from vbench.api import (
    Backend,
    BackendContext,
    Box,
    ComponentError,
    Eye,
    GazeHit,
    Texture,
    TextureResolver,
    no_texture_sets,
)
from vbench.geometry import render_on_sensor
from vbench.scene import SceneObject, scene_texture
from vbench_headmodel import HeadModel
from vbench_headmodel.simulated import SimulatedHeadParams, simulated_head

#: The surface name of the stimulus plane (a scene's objects are ``scene.objects.<i>``).
STIMULUS = "stimulus"
#: What a line of sight that meets no surface shows (the gray beyond the stimulus).
SURROUND = "surround"

P = TypeVar("P", bound=SimulatedHeadParams)


def mip_level(texels_per_pixel: float, levels: int) -> float:
    """log2 of the texels per pixel, clamped to a chain of ``levels`` levels (planar's
    rule: the same for both eyes, so sampling creates no disparity)."""
    return min(max(math.log2(max(texels_per_pixel, 1e-9)), 0.0), levels - 1.0)


class SimulatedHeadBackend(Backend, Generic[P]):
    """A simulated head (see the module docstring); ``name`` prefixes its messages."""

    name: ClassVar[str]

    def __init__(self, params: P, head: HeadModel | None = None,
                 textures: TextureResolver = no_texture_sets) -> None:
        """``head`` replaces the head model built from the parameters (its baseline,
        image size and focal length must then agree with them); ``textures`` loads the
        texture sets a scene names (the context's)."""
        self.params = params
        self.camera, self.head, self.vergence_limits = simulated_head(self.name, params, head)
        self._depth = 1.0
        self._vergence = 0.5 * (self.vergence_limits[0] + self.vergence_limits[1])
        self._closed = False
        scene = params.scene
        self._objects: tuple[SceneObject, ...] = () if scene is None else scene.objects
        self._object_textures = [scene_texture(item.texture, textures,
                                               f"scene.objects.{i}.texture")
                                 for i, item in enumerate(self._objects)]
        self._plane = scene is None or scene.stimulus_plane
        self._placements: tuple[tuple[float, float, float], ...] = ()
        self._hit = GazeHit(self._depth, STIMULUS)

    @classmethod
    def create(cls, params: P, context: BackendContext | None = None) -> Self:
        """The registered factory: ``factory(params)`` or ``factory(params, context)``
        (the backend draws no random numbers: it takes the context's texture sets only)."""
        return cls(params, textures=context.textures if context else no_texture_sets)

    # --- hooks ---------------------------------------------------------------------

    def _eyes_moved(self) -> None:
        """The vergence changed: drop what depends on the eyes' pose."""

    def _has_stimulus(self) -> bool:
        """Whether a stimulus was set (a render needs one)."""
        return True

    @abstractmethod
    def _render_inside(self, eye: Eye, box: Box) -> np.ndarray:
        """The float32 pixels of ``box``, a box inside the sensor."""

    @abstractmethod
    def eye_pose(self, eye: Eye) -> tuple[np.ndarray, np.ndarray]:
        """The eye camera's camera-to-world rotation (x right, y down, z along the optical
        axis) and its centre, at the current vergence."""

    def _cast_gaze(self) -> GazeHit:
        """The first surface the cyclopean gaze ray meets (backends that show scenes)."""
        raise ComponentError(f"{self.name}: shows no scene")

    def _first_surfaces(self, origin: np.ndarray, directions: np.ndarray) -> list[str]:
        """The surface each ray (from ``origin``, rows of ``directions``) meets first,
        :data:`SURROUND` for none. Without a scene: the stimulus plane, a square of side
        ``plane_size_m`` at z = depth; a backend that shows scenes overrides this."""
        if self.params.scene is not None:
            raise ComponentError(f"{self.name}: cannot trace the lines of sight of a scene")
        half = self.params.plane_size_m / 2.0
        with np.errstate(divide="ignore", invalid="ignore"):
            along = (self._depth - origin[2]) / directions[:, 2]
        points = origin + along[:, None] * directions
        inside = ((along > 0.0) & (np.abs(points[:, 0]) <= half)
                  & (np.abs(points[:, 1]) <= half))
        return [STIMULUS if hit else SURROUND for hit in inside]

    def _release(self) -> None:
        """Free the simulator (once, on the first :meth:`close`)."""

    # --- stimulus and scene --------------------------------------------------------

    def _check_stimulus(self, texture: Texture, depth_m: float, depth_range_m: tuple[float, float]
                        ) -> None:
        """The backend is open, ``depth_m`` within the open range and the texture square."""
        self._check_open()
        low, high = depth_range_m
        if not low < depth_m < high:
            raise ComponentError(f"{self.name}: stimulus depth must be in ({low:g}, "
                                 f"{high:g}) m, got {depth_m}")
        self._check_texture(texture)

    def _check_texture(self, texture: Texture) -> None:
        pixels = texture.pixels
        if pixels.ndim != 2 or pixels.shape[0] != pixels.shape[1]:
            raise ComponentError(f"{self.name}: texture '{texture.name}' must be a square 2-D "
                                 "array")

    def _place(self, depth_m: float, far_m: float, far_note: str = ""
               ) -> tuple[tuple[float, float, float], ...]:
        """The objects' centres for a stimulus at ``depth_m``, each checked in view and
        nearer than ``far_m`` (``far_note`` says why that limit)."""
        scene = self.params.scene
        if scene is None:
            return ()
        problems = scene.view_problems(self.camera, self.vergence_limits, depth_m)
        placements = scene.placements(depth_m)
        for index, (item, centre) in enumerate(zip(scene.objects, placements, strict=True)):
            if centre[2] + item.half_extents_m[2] >= far_m:
                problems.append(f"objects.{index} reaches beyond z = {far_m:g} m{far_note}")
        if problems:
            raise ComponentError(f"{self.name}: at the stimulus depth "
                                 f"{depth_m:g} m: scene." + "; scene.".join(problems))
        return placements

    def _update_hit(self) -> None:
        """The ground truth of the stimulus just set: the gaze ray's hit with a scene."""
        self._hit = self._cast_gaze() if self.params.scene is not None else GazeHit(
            self._depth, STIMULUS)

    def _no_surface(self) -> ComponentError:
        return ComponentError(f"{self.name}: at the stimulus depth {self._depth:g} m the "
                              "cyclopean gaze ray meets no surface of the scene: add a "
                              "background")

    def _plane_texels_per_pixel(self, size: int) -> float:
        """Texels of a ``size``-texel stimulus texture per pixel at the stimulus' depth."""
        return self._depth * size / (self.camera.focal_px * self.params.plane_size_m)

    # --- state ---------------------------------------------------------------------

    def set_vergence(self, vergence_deg: float) -> float:
        lo, hi = self.vergence_limits
        self._vergence = float(min(max(vergence_deg, lo), hi))
        self._eyes_moved()
        return self._vergence

    @property
    def vergence_deg(self) -> float:
        return self._vergence

    @property
    def depth_m(self) -> float:
        return self._hit.depth_m if self.params.scene is not None else self._depth

    def gaze_hit(self) -> GazeHit:
        return self._hit if self.params.scene is not None else GazeHit(self._depth, STIMULUS)

    @property
    def placements(self) -> tuple[tuple[float, float, float], ...]:
        """Where the scene's objects stand for the current stimulus (head frame, m)."""
        return self._placements

    # --- what the eyes see ----------------------------------------------------------

    def surface_shares(self, eye: Eye, box: Box, step: int = 4) -> dict[str, float]:
        """Per surface, the share of ``box``'s sampled pixels (one in ``step`` each way,
        their centres) whose line of sight from ``eye`` meets it first."""
        self._check_open()
        if not self._has_stimulus():
            raise ComponentError(f"{self.name}: surface_shares called before set_stimulus")
        if step < 1:
            raise ValueError(f"step must be at least 1, got {step}")
        rotation, centre = self.eye_pose(eye)
        f, cx, cy = self.camera.focal_px, self.camera.cx, self.camera.cy
        xs, ys = np.meshgrid(np.arange(box.x0, box.x1, step, dtype=float),
                             np.arange(box.y0, box.y1, step, dtype=float))
        rays = np.stack([(xs.ravel() - cx) / f, (ys.ravel() - cy) / f,
                         np.ones(xs.size)], axis=1) @ rotation.T
        rays /= np.linalg.norm(rays, axis=1, keepdims=True)
        names = self._first_surfaces(np.asarray(centre, dtype=float), rays)
        counts = Counter(names)
        return {name: counts[name] / len(names) for name in sorted(counts)}

    # --- rendering and lifetime ----------------------------------------------------

    def render(self, eye: Eye, box: Box) -> np.ndarray:
        self._check_open()
        if not self._has_stimulus():
            raise ComponentError(f"{self.name}: render called before set_stimulus")
        return render_on_sensor(box, self.camera.sensor,
                                lambda inner: self._render_inside(eye, inner))

    def _check_open(self) -> None:
        if self._closed:
            raise ComponentError(f"{self.name}: the backend is closed")

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._release()
