"""The contracts between the vbench core and its plugins.

A plugin implements one of the component classes below (:class:`Backend`,
:class:`Perturbation`, :class:`Controller`, a :class:`TextureSet` factory, an
:class:`Executor`), describes its parameters as a :class:`Params` model, and registers a
factory ``factory(params, context)`` through a registration hook
(:mod:`vbench.hookspecs`) with the typed registrar of its kind. What a controller ever
sees is a :class:`StereoFrame`; the ground truth stays with the protocol.

Besides this module a plugin may use the helpers of :mod:`vbench.imaging` and
:mod:`vbench.geometry`, and test itself with :mod:`vbench.testing`.
"""

from __future__ import annotations

import difflib
import math
import re
import struct
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol, TypeVar

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from vbench.errors import ComponentError, VbenchError
from vbench.geometry import Box, CameraModel
from vbench.numerics import pinned_variables

__all__ = [
    "COMMAND_PROBE",
    "PAPER_ACTIONS_DEG",
    "SCENE_MAX_SIZE_M",
    "SCENE_MIN_SIZE_M",
    "SCENE_NEAR_M",
    "SCENE_PARAM",
    "SCENE_TEXTURES",
    "THREAD_VARIABLES",
    "Backend",
    "BackendContext",
    "BackendRegistrar",
    "Box",
    "CameraModel",
    "ComponentError",
    "Controller",
    "ControllerContext",
    "ControllerRegistrar",
    "Executor",
    "ExecutorContext",
    "ExecutorRegistrar",
    "Eye",
    "GazeHit",
    "JobOutcome",
    "JobReporter",
    "NoParams",
    "Params",
    "Perturbation",
    "PerturbationContext",
    "PerturbationRegistrar",
    "ProgressSink",
    "RunnableJob",
    "Scene",
    "SceneObject",
    "StartsFrom",
    "StereoFrame",
    "Texture",
    "TextureSet",
    "TextureSetContext",
    "TextureSetRegistrar",
    "VbenchError",
    "pinned_variables",
    "scene_texture",
]

Eye = Literal["left", "right"]

#: The paper's 11 relative vergence actions, in degrees (log-spaced, coarse and fine).
PAPER_ACTIONS_DEG: tuple[float, ...] = (-8.0, -4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0,
                                        8.0)

#: The :meth:`Controller.probe` key of the relative vergence change (deg) the controller
#: would command for the frame: ``vbench landscape`` finds where a command comes to rest.
COMMAND_PROBE = "command_deg"


# --- parameters ----------------------------------------------------------------------------

class Params(BaseModel):
    """Base class of a component's parameter model: frozen, unknown keys are errors.

    Give every field a ``description`` and a default, or (for a required field) an
    ``examples=[...]`` value the conformance kit can build the component with; ranges
    with ``Field(gt=..., le=...)``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoParams(Params):
    """For components that take no parameters."""


@dataclass(frozen=True)
class StartsFrom:
    """Marks a ``str | None`` field of a :class:`Params` model as a file the component
    starts from (e.g. a learned state), as ``Annotated[str | None, StartsFrom()]``.

    The core checks at validation that the file exists for every seed (``{seed}`` in the
    path stands for the seed index), hands the component the path with ``{seed}``
    expanded, and sets the field to None when it rebuilds a finished run to load the
    run's own stored state instead: the component simply loads what the field names.
    """


# --- what a controller sees, and what a backend shows ----------------------------------------

@dataclass(frozen=True)
class StereoFrame:
    """The two central windows (float32 gray, same shape): all a controller sees."""

    left: np.ndarray
    right: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.left.shape[0]), int(self.left.shape[1]))


@dataclass(frozen=True)
class Texture:
    """A square float32 gray image in [0, 1] to paint on the stimulus plane."""

    name: str
    pixels: np.ndarray


@dataclass(frozen=True)
class TextureSet:
    """A named, ordered set of textures, with where they come from."""

    name: str
    textures: tuple[Texture, ...]
    source: str = ""

    def __len__(self) -> int:
        return len(self.textures)


# --- scenes ----------------------------------------------------------------------------------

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
_TEXTURE_REFERENCE = re.compile(
    r"^(?:stimulus|gray:(?P<gray>[0-9.eE+-]+)|noise:(?P<noise>\d+)|"
    r"(?P<set>[A-Za-z0-9_.-]+(?::[^\[\]]*)?)\[(?P<index>\d+)\])$")


def _texture_reference(value: str) -> str:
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
    if match["set"] is not None:
        _known_texture_set(match["set"].partition(":")[0])
    return value


def _known_texture_set(name: str) -> None:
    """An unknown texture set is an error at validation (when the plugins can be loaded)."""
    from vbench.plugins import default_registry  # lazy: the plugin host imports this module

    try:
        registry = default_registry()
    except Exception:  # no registry here: the backend checks at build
        return
    known = registry.components.get("texture_set", {})
    if known and name not in known:
        close = difflib.get_close_matches(name, list(known), n=1)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        raise ValueError(f"unknown texture set {name!r}{hint} (available: "
                         f"{', '.join(sorted(known))})")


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


def _noise_pixels(seed: int, size: int = 512, smooth: int = 3) -> np.ndarray:
    """Seeded, box-smoothed noise in [0, 1] (the conformance kit's ``noise_texture``)."""
    image = np.random.default_rng(seed).random((size, size))
    kernel = np.ones(2 * smooth + 1) / (2 * smooth + 1)
    for axis in (0, 1):
        image = np.apply_along_axis(lambda row: np.convolve(row, kernel, mode="same"), axis,
                                    image)
    image = (image - image.min()) / (image.max() - image.min())
    return np.ascontiguousarray(image, dtype=np.float32)


def scene_texture(reference: str, key: str = "texture") -> Texture | None:
    """The texture a scene object's ``texture`` names; None for ``"stimulus"`` (whatever
    set_stimulus shows). ``key`` (the dotted key, for messages) names it in errors."""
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
        return Texture(reference, _noise_pixels(int(match["noise"])))
    from vbench.plugins import default_registry  # lazy: the plugin host imports this module
    from vbench.textures import load_texture_set

    try:
        texture_set = load_texture_set(default_registry(), match["set"])
    except VbenchError as error:
        raise ComponentError(f"{key}: {error}") from None
    index = int(match["index"])
    if index >= len(texture_set):
        raise ComponentError(f"{key}: texture set '{match['set']}' has {len(texture_set)} "
                             f"textures, no [{index}]")
    return texture_set.textures[index]


@dataclass(frozen=True)
class GazeHit:
    """Where the cyclopean gaze ray (from midway between the eyes, straight ahead of the
    head) first meets a surface: its distance (= its depth, m) and which surface it is
    (``"stimulus"``: the stimulus plane; ``"scene.objects.N"``: object N of the scene)."""

    depth_m: float
    surface: str


# --- components ------------------------------------------------------------------------------

class Backend(ABC):
    """A simulated or real binocular head looking at a textured plane (or, for a backend
    with a ``scene`` parameter, at a :class:`Scene`).

    Vergence is the full angle between the optical axes, in degrees; each eye turns
    inward by half of it. :meth:`render` returns any pixel box of an eye's image
    (pixels outside the sensor are 0), so a caller renders only what it needs.
    """

    camera: CameraModel
    vergence_limits: tuple[float, float] = (0.0, 20.0)

    @abstractmethod
    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        """Show ``texture`` on the fronto-parallel plane at ``depth_m`` metres."""

    @abstractmethod
    def set_vergence(self, vergence_deg: float) -> float:
        """Move the eyes (clipped to :attr:`vergence_limits`); return the vergence reached."""

    @property
    @abstractmethod
    def vergence_deg(self) -> float:
        """The current vergence."""

    @property
    @abstractmethod
    def depth_m(self) -> float:
        """The depth of the current stimulus (ground truth: the protocol's, not a controller's).

        A backend showing a :class:`Scene` reports the depth of the surface the cyclopean
        gaze ray meets first (:meth:`gaze_hit`), so the target and the protocol's scoring
        follow whatever the eyes look at."""

    @abstractmethod
    def render(self, eye: Eye, box: Box) -> np.ndarray:
        """The float32 gray pixels of ``box`` of one eye's image, shape ``box.shape``."""

    def target_vergence_deg(self) -> float:
        """alpha*: the vergence fixating the centre of the current stimulus (with a scene,
        the point where the cyclopean gaze ray meets its first surface: ``depth_m``)."""
        return self.camera.target_vergence_deg(self.depth_m)

    def gaze_hit(self) -> GazeHit:
        """The surface the cyclopean gaze ray meets first, and how far (the ground truth of a
        scene; a backend without scenes: the stimulus plane at ``depth_m``)."""
        return GazeHit(self.depth_m, "stimulus")

    def provenance(self) -> Mapping[str, str]:
        """What a run records of what rendered its images (e.g. ``gl_renderer``: software GL
        must show), beside the versions; call after a render."""
        return {}

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the simulator or the robot."""


class Perturbation(ABC):
    """An insult to the right camera: a transformation of its image.

    To produce the pixels of an output box, :meth:`apply` needs the input image over
    :meth:`source_box` of it (e.g. a blur margin, or where a rotation samples from).
    """

    def source_box(self, box: Box) -> Box:
        """The input box needed to produce the output ``box``."""
        return box

    @abstractmethod
    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        """Transform ``image`` (covering ``source``) into the pixels of ``box``."""

    def source_point(self, x: float, y: float) -> tuple[float, float]:
        """The input pixel that output pixel (x, y) shows (full-image coordinates).

        The protocol follows the fixation point (the image centre) back through the
        chain to find where the right eye really looks, and so the vergence that nulls
        the disparity there: a blur leaves it, a pan moves it. The default is the
        identity, right for any insult that does not move the image.
        """
        return x, y


class Controller(ABC):
    """A vergence controller: sees a :class:`StereoFrame`, returns a vergence change.

    :attr:`observation_size` is the (width, height) of the central window it needs,
    or None if it looks at nothing (the random policy).
    """

    observation_size: tuple[int, int] | None = None

    @abstractmethod
    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        """Choose a relative vergence change in degrees (and learn, when training).

        ``new_stimulus`` is True on the first step after the stimulus changed, when
        no learning update must connect the old stimulus to the new one.
        """

    def set_training(self, training: bool) -> None:  # noqa: B027 - optional hook
        """Switch between training (learn, explore) and testing (frozen, greedy)."""

    def diagnostics(self) -> Mapping[str, float]:
        """Scalars of the last step to record as per-iteration series (e.g. the reward)."""
        return {}

    def probe(self, frame: StereoFrame) -> Mapping[str, float]:
        """What the controller makes of a frame, without acting on it or learning from it.

        ``vbench landscape`` plots these against the vergence offset from the target
        (e.g. :data:`COMMAND_PROBE`, the command it would give; an AEC's reconstruction
        errors); none: no plot.
        """
        return {}

    def save_state(self, path: Path) -> None:  # noqa: B027 - optional hook
        """Write the learned state to ``path`` (a controller without state writes nothing)."""

    def load_state(self, path: Path) -> None:
        """Restore a state written by :meth:`save_state`."""
        raise ComponentError(f"{type(self).__name__} has no state to load")

    def artifacts(self, directory: Path) -> Sequence[Path]:
        """Write figures or files about what it learned into ``directory``; return their paths."""
        return ()

    def summary(self) -> Mapping[str, float]:
        """Scalars about what it learned, taken at the end of the run (e.g. the share of an
        AEC's bases that are binocular); stored with the run's metrics as ``learned/<name>``
        and tabled by the leaderboard beside the scores."""
        return {}


# --- what each factory gets besides its parameters -----------------------------------------

@dataclass(frozen=True)
class BackendContext:
    """A backend's seed (its own stream of the job's seed) and the job's seed index."""

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class PerturbationContext:
    """The camera whose images the perturbation transforms, and its own seed stream."""

    camera: CameraModel
    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class ControllerContext:
    """A controller's random generator and the seed it is built from.

    ``rng`` is ``default_rng(seed)``; a controller that needs more independent streams
    takes them from ``seed.spawn(n)`` (not ``default_rng(seed)``, which repeats ``rng``).
    ``seed_index`` is the job's seed number (0 .. seeds - 1).
    """

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class TextureSetContext:
    """How the scenario named the set (``"name"`` or ``"name:argument"``): for messages."""

    reference: str


@dataclass(frozen=True)
class ExecutorContext:
    """Command-line settings every executor honours: ``workers`` is ``--jobs``."""

    workers: int = 1


# --- executors -------------------------------------------------------------------------------

class JobReporter(Protocol):
    """Where a running job reports its progress (iterations done of a phase)."""

    def __call__(self, phase: str, done: int, total: int) -> None: ...


class RunnableJob(Protocol):
    """What an executor needs to know of a job: its key (and it must pickle)."""

    @property
    def key(self) -> str: ...


@dataclass(frozen=True)
class JobOutcome:
    """What an executor hands back for one job: a result or an error."""

    key: str
    result: Any | None = None
    error: str | None = None
    traceback: str | None = None


#: ``on_progress(key, phase, done, total)``.
ProgressSink = Callable[[str, str, int, int], None]

#: The environment variables an executor sets to "1" in its workers before they import
#: numpy or numba: one job, one thread (results must not depend on the executor).
THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                     "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
#: ``pinned_variables()``: the environment that pins this machine's numeric kernels (see
#: vbench.numerics); an executor whose workers do not inherit the driver's environment
#: passes it to them, so a seed gives the same numbers on every node.

JobT = TypeVar("JobT", bound=RunnableJob)


class Executor(ABC):
    """Runs jobs and hands back each outcome as soon as it is known.

    ``run_job(job, reporter)`` never raises for a failing job (it returns an outcome with
    the error); it must run with one BLAS thread. An executor that runs jobs in this
    process (``in_process = True``) is given a ``run_job`` bound to the caller's plugin
    registry; others rebuild the registry from the installed entry points in each worker.
    """

    in_process: bool = False

    @abstractmethod
    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        """Call ``run_job`` for every job; report each outcome exactly once, and progress.

        Take a job from ``jobs`` only when a worker is free to run it: taking it claims it
        in the results store (several runs of one scenario split its jobs that way).
        ``on_outcome`` is called in the caller's process. On KeyboardInterrupt, stop
        promptly, hand back what had finished, and re-raise.
        """


# --- registration ------------------------------------------------------------------------

P = TypeVar("P", bound=Params)


class BackendRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for backends."""

    def __call__(self, name: str, factory: Callable[[P, BackendContext], Backend], *,
                 params: type[P], description: str = "") -> None: ...


class PerturbationRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for perturbations."""

    def __call__(self, name: str, factory: Callable[[P, PerturbationContext], Perturbation],
                 *, params: type[P], description: str = "") -> None: ...


class ControllerRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for controllers."""

    def __call__(self, name: str, factory: Callable[[P, ControllerContext], Controller], *,
                 params: type[P], description: str = "") -> None: ...


class TextureSetRegistrar(Protocol):
    """``register(name, factory, params=Model, description=..., argument=field)``.

    ``argument`` names the field that ``"name:VALUE"`` in a scenario sets (e.g. a
    folder's ``path``); a set without one takes no argument.
    """

    def __call__(self, name: str, factory: Callable[[P, TextureSetContext], TextureSet], *,
                 params: type[P], description: str = "", argument: str | None = None
                 ) -> None: ...


class ExecutorRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for executors."""

    def __call__(self, name: str, factory: Callable[[P, ExecutorContext], Executor], *,
                 params: type[P], description: str = "") -> None: ...
