"""Scenes: textured planes, boxes and spheres for a backend that takes a ``scene`` parameter
(public; docs/backends.md#scenes says what a scene holds, docs/plugins.md how a backend
shows one).

The models here check a scene's values alone. Which texture sets exist is the registry's
to say: the core checks the sets a scene names when it validates a scenario, and a backend
loads them through its :class:`~vbench.api.BackendContext` (:func:`scene_texture`).
"""

from __future__ import annotations

import math
import re
import struct
from typing import Literal

import numpy as np
from pydantic import Field, ValidationInfo, field_validator, model_validator

from vbench.api.contexts import TextureResolver
from vbench.api.frames import Texture
from vbench.api.params import Params
from vbench.errors import ComponentError, VbenchError
from vbench.geometry import CameraModel
from vbench.imaging import smooth_noise

__all__ = ["SCENE_MAX_SIZE_M", "SCENE_MIN_SIZE_M", "SCENE_NEAR_M", "SCENE_PARAM",
           "SCENE_TEXTURES", "Scene", "SceneObject", "scene_texture", "texture_set_name"]

#: The backend parameter that holds a :class:`Scene`: a backend that can show scenes declares
#: ``scene: Scene | None = Field(None, description=...)`` under this name (and leaves it out
#: of its parameters' dump while it is None, so its other jobs keep their keys).
SCENE_PARAM = "scene"
#: The nearest any surface of a scene may come to the eyes (its nearest z, m).
SCENE_NEAR_M = 0.05
#: The least and the largest size of a scene object (its side or diameter), m.
SCENE_MIN_SIZE_M, SCENE_MAX_SIZE_M = 0.01, 1000.0
#: The texture references a scene object takes.
SCENE_TEXTURES = ('"stimulus" (the texture set_stimulus shows)', '"gray:LEVEL" (uniform, '
                  '0..1)', '"noise:SEED" (seeded smooth noise, 512 px)', '"SET[INDEX]" (texture '
                  'INDEX of a registered texture set, e.g. "natural-holdout[0]")')
#: The side of a ``"noise:SEED"`` texture, px.
NOISE_TEXTURE_PX = 512
_TEXTURE_REFERENCE = re.compile(
    r"^(?:stimulus|gray:(?P<gray>[0-9.eE+-]+)|noise:(?P<noise>\d+)|"
    r"(?P<set>[A-Za-z0-9_.-]+(?::[^\[\]]*)?)\[(?P<index>\d+)\])$")


def _texture_reference(value: str) -> str:
    """``value`` if it is a texture reference (syntax only: a set's name is not looked up)."""
    match = _TEXTURE_REFERENCE.match(value)
    if match is None:
        raise ValueError(f"unknown texture {value!r}: a scene object's texture is one of "
                         f"{', '.join(SCENE_TEXTURES)}")
    if match["gray"] is not None:
        try:
            level = float(match["gray"])
        except ValueError:
            level = -1.0
        if not 0.0 <= level <= 1.0:
            raise ValueError(f"texture {value!r}: a gray level is a number in [0, 1]")
    return value


def texture_set_name(reference: str) -> str | None:
    """The name of the texture set a texture reference draws from (``"natural[3]"``:
    ``"natural"``; ``"folder:/data[0]"``: ``"folder"``), None for the others."""
    match = _TEXTURE_REFERENCE.match(reference)
    if match is None or match["set"] is None:
        return None
    return match["set"].partition(":")[0]


class SceneObject(Params):
    """A textured surface of a :class:`Scene`: a fronto-parallel plane, a box or a sphere.

    Head frame (x right, y down, z forward, origin between the eyes), metres. The texture
    covers each face of a plane or box once (texel (0, 0) at the face's top-left as seen
    from outside; on the face toward the head as on planar's plane), and a sphere once
    around (its centre column faces the head).
    """

    kind: Literal["plane", "box", "sphere"] = Field(
        examples=["box"], description="the surface: a fronto-parallel plane, an axis-aligned "
        "box or a sphere")
    size_m: tuple[float, ...] = Field(
        (0.3,), description="plane: (width, height) or (side,); box: (x, y, z) or (side,); "
        "sphere: (diameter,); m")
    anchor: Literal["head", "stimulus"] = Field(
        "head", description="head: position_m is in the head frame; stimulus: relative to the "
        "stimulus point (0, 0, d), d the depth set_stimulus gives (the protocol's draw), so "
        "the object moves in depth with each stimulus")
    jitter_m: tuple[float, float, float] = Field(
        (0.0, 0.0, 0.0), description="each stimulus moves the object by a uniform draw in "
        "+-jitter_m along x, y, z (keyed by the stimulus: see Scene.placements), m")
    texture: str = Field("stimulus", description="what the surface shows: "
                         + "; ".join(SCENE_TEXTURES))
    position_m: tuple[float, float, float] = Field(
        (0.0, 0.0, 1.0), description="the centre (see anchor), m")

    @field_validator("size_m")
    @classmethod
    def _check_size(cls, size: tuple[float, ...], info: ValidationInfo) -> tuple[float, ...]:
        kind = info.data.get("kind")
        counts = {"plane": (1, 2), "box": (1, 3), "sphere": (1,)}.get(str(kind), (1, 2, 3))
        if len(size) not in counts:
            raise ValueError(f"a {kind} takes {' or '.join(map(str, counts))} size(s), got "
                             f"{len(size)}")
        if not all(math.isfinite(s) and SCENE_MIN_SIZE_M <= s <= SCENE_MAX_SIZE_M for s in size):
            raise ValueError(f"sizes are {SCENE_MIN_SIZE_M:g} to {SCENE_MAX_SIZE_M:g} m, got "
                             f"{list(size)}")
        return size

    @field_validator("jitter_m")
    @classmethod
    def _check_jitter(cls, jitter: tuple[float, float, float]) -> tuple[float, float, float]:
        if not all(math.isfinite(j) and j >= 0 for j in jitter):
            raise ValueError(f"jitters are >= 0, got {list(jitter)}")
        return jitter

    @field_validator("texture")
    @classmethod
    def _check_texture(cls, texture: str) -> str:
        return _texture_reference(texture)

    @field_validator("position_m")
    @classmethod
    def _check_position(cls, position: tuple[float, float, float], info: ValidationInfo
                        ) -> tuple[float, float, float]:
        if not all(math.isfinite(p) for p in position):
            raise ValueError(f"a position is finite, got {list(position)}")
        if info.data.get("anchor") == "head" and "size_m" in info.data and \
                "jitter_m" in info.data and "kind" in info.data:
            nearest = position[2] - info.data["jitter_m"][2] - _half_extents(
                info.data["kind"], info.data["size_m"])[2]
            if nearest <= SCENE_NEAR_M:
                raise ValueError(f"the {info.data['kind']} at z = {position[2]:g} m reaches z = "
                                 f"{nearest:.3g} m: behind the eyes or at them (every surface "
                                 f"must lie beyond z = {SCENE_NEAR_M} m)")
        return position

    @property
    def half_extents_m(self) -> tuple[float, float, float]:
        """Half the object's extent along x, y, z (a plane's z: 0)."""
        return _half_extents(self.kind, self.size_m)


def _half_extents(kind: str, size: tuple[float, ...]) -> tuple[float, float, float]:
    if kind == "sphere":
        return (size[0] / 2.0,) * 3
    if kind == "plane":
        width, height = (size[0], size[-1])
        return width / 2.0, height / 2.0, 0.0
    x, y, z = (size * 3)[:3] if len(size) == 1 else size
    return x / 2.0, y / 2.0, z / 2.0


class Scene(Params):
    """Textured objects replacing the stimulus plane, or in front of it
    (``stimulus_plane = true``), for a backend that takes a ``scene`` parameter.

    The protocol drives a scene through :meth:`Backend.set_stimulus` unchanged: its depth
    anchors the objects with ``anchor = "stimulus"``, its texture shows on the surfaces
    whose texture is ``"stimulus"``, and it keys each object's jitter
    (:meth:`placements`). The ground truth is the surface the cyclopean gaze ray meets
    first (:meth:`Backend.gaze_hit`).
    """

    objects: tuple[SceneObject, ...] = Field(
        examples=[[{"kind": "plane", "size_m": [4.0], "position_m": [0, 0, 3],
                                  "texture": "noise:1"}]],
        description="the scene's objects (one at least)")
    stimulus_plane: bool = Field(
        False, description="keep the stimulus plane (planar's textured square at the stimulus "
        "depth) behind or among the objects")
    seed: int = Field(0, ge=0, description="keys the jitter draws with the stimulus (change it "
                      "for other placements of the same stimuli)")

    @field_validator("objects")
    @classmethod
    def _check_objects(cls, objects: tuple[SceneObject, ...]) -> tuple[SceneObject, ...]:
        if not objects:
            raise ValueError("a scene holds one object at least")
        return objects

    @model_validator(mode="after")
    def _check_gaze_is_covered(self) -> Scene:
        if self.stimulus_plane or any(_covers_gaze(o) for o in self.objects):
            return self
        raise ValueError("no surface meets the cyclopean gaze ray (straight ahead) for every "
                         "placement, so some stimuli would have no depth to fixate: add a "
                         "background (a plane or box wide enough around x = y = 0 beyond "
                         "its jitter) or set stimulus_plane = true")

    def placements(self, stimulus_depth_m: float) -> tuple[tuple[float, float, float], ...]:
        """Every object's centre (head frame, m) for the stimulus at ``stimulus_depth_m``.

        The jitter of object ``i`` is drawn from ``default_rng([seed, i, *bits])``, ``bits``
        the two 32-bit halves of the depth's float64: a function of the stimulus (drawn from
        the job's seeded schedule), so one schedule gives one sequence of scenes, and every
        job of a scenario sees the same test scenes, whatever it ran before.
        """
        low, high = struct.unpack("<II", struct.pack("<d", float(stimulus_depth_m)))
        out = []
        for index, item in enumerate(self.objects):
            x, y, z = item.position_m
            if item.anchor == "stimulus":
                z += float(stimulus_depth_m)
            if any(item.jitter_m):
                draw = np.random.default_rng([self.seed, index, low, high]).uniform(-1.0, 1.0, 3)
                x, y, z = (x + draw[0] * item.jitter_m[0], y + draw[1] * item.jitter_m[1],
                           z + draw[2] * item.jitter_m[2])
            out.append((float(x), float(y), float(z)))
        return tuple(out)

    def view_problems(self, camera: CameraModel, vergence_limits: tuple[float, float],
                      stimulus_depth_m: float | None = None) -> list[str]:
        """``"objects.N: ..."`` for each object behind the eyes or outside both eyes' view
        at every vergence in ``vergence_limits`` (tilt 0): objects anchored to the stimulus
        only when ``stimulus_depth_m`` is given (at that depth, with their jitter's reach)."""
        problems = []
        for index, item in enumerate(self.objects):
            if item.anchor == "stimulus" and stimulus_depth_m is None:
                continue
            x, y, z = item.position_m
            if item.anchor == "stimulus":
                z += float(stimulus_depth_m or 0.0)
            hx, hy, hz = item.half_extents_m
            jx, jy, jz = item.jitter_m
            nearest = z - jz - hz
            where = f"objects.{index} (a {item.kind} centred at ({x:g}, {y:g}, {z:g}) m)"
            if nearest <= SCENE_NEAR_M:
                problems.append(f"{where} reaches z = {nearest:.3g} m: behind the eyes or at "
                                f"them (every surface must lie beyond z = {SCENE_NEAR_M} m)")
                continue
            reach = math.sqrt((hx + jx) ** 2 + (hy + jy) ** 2 + (hz + jz) ** 2)
            if not _in_view(camera, vergence_limits, (x, y, z), reach):
                problems.append(f"{where} lies outside both eyes' view at every vergence in "
                                f"{vergence_limits[0]:g}..{vergence_limits[1]:g} deg")
        return problems


def _covers_gaze(item: SceneObject) -> bool:
    """Whether the object meets the z axis wherever its jitter puts it (and ahead)."""
    x, y, _ = item.position_m
    hx, hy, _ = item.half_extents_m
    jx, jy, _ = item.jitter_m
    if item.kind == "sphere":
        return math.hypot(abs(x) + jx, abs(y) + jy) < hx
    return abs(x) + jx < hx and abs(y) + jy < hy


def _in_view(camera: CameraModel, limits: tuple[float, float],
             centre: tuple[float, float, float], radius: float) -> bool:
    """Whether a ball may show in either eye's image at some vergence of ``limits``."""
    x, y, z = centre
    half_w = math.atan(camera.width / 2.0 / camera.focal_px)
    half_h = math.atan(camera.height / 2.0 / camera.focal_px)
    low, high = (math.radians(v) / 2.0 for v in limits)
    for eye_x, yaws in ((-camera.baseline_m / 2.0, (low, high)),
                        (camera.baseline_m / 2.0, (-high, -low))):
        distance = math.sqrt((x - eye_x) ** 2 + y * y + z * z)
        if distance <= radius:
            return True
        spread = math.asin(min(radius / distance, 1.0))
        azimuth = math.atan2(x - eye_x, z)
        elevation = math.atan2(abs(y), math.hypot(x - eye_x, z))
        if (yaws[0] - half_w - spread <= azimuth <= yaws[1] + half_w + spread
                and elevation - spread <= half_h):
            return True
    return False



def scene_texture(reference: str, textures: TextureResolver, key: str = "texture"
                  ) -> Texture | None:
    """The texture a scene object's ``texture`` names; None for ``"stimulus"`` (whatever
    set_stimulus shows). ``textures`` loads a named set (a backend passes its context's
    :attr:`~vbench.api.BackendContext.textures`); ``key`` (the dotted key, for messages)
    names the reference in errors."""
    match = _TEXTURE_REFERENCE.match(reference)
    if match is None:
        raise ComponentError(f"{key}: unknown texture {reference!r}: one of "
                             f"{', '.join(SCENE_TEXTURES)}")
    if reference == "stimulus":
        return None
    if match["gray"] is not None:
        level = float(match["gray"])
        return Texture(reference, np.full((16, 16), level, dtype=np.float32))
    if match["noise"] is not None:
        return Texture(reference, smooth_noise(NOISE_TEXTURE_PX, int(match["noise"])))
    try:
        texture_set = textures(match["set"])
    except VbenchError as error:
        raise ComponentError(f"{key}: {error}") from None
    index = int(match["index"])
    if index >= len(texture_set):
        raise ComponentError(f"{key}: texture set '{match['set']}' has {len(texture_set)} "
                             f"textures, no [{index}]")
    return texture_set.textures[index]
