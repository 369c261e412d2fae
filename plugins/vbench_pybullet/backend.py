"""The pybullet backend: vbench's head model and a textured plane, in pybullet's TinyRenderer.

pybullet runs in DIRECT mode (no GUI, no GL): ``ER_TINY_RENDERER`` rasterizes on the
CPU. The head is loaded from the head model's URDF (:mod:`vbench_headmodel`) with
``URDF_IGNORE_VISUAL_SHAPES`` (its shell never shows in the eye cameras); the stimulus
is a textured square mesh whose texture coordinates put texel (0, 0) at the top-left as
seen from the head. The world frame is the head frame (x right, y down, z forward).
A camera's pose is read from the eye link (``getLinkState`` after ``resetJointState``),
its view matrix built from it, and its projection matrix from f and the principal point
so that an image of box size shows exactly that box of the full image.

TinyRenderer samples a pixel at its corner, not its centre (a half-pixel shift along
each axis, measured against planar); the projection matrix takes it back. Lighting is
ambient only, so a pixel shows the texture's gray level (8 bits). Pixels that see no
body are set to the background gray from the segmentation mask.

Texture sampling is nearest-texel, with no mip-mapping: to keep it from aliasing beyond
~1 m, ``sampling = "mipmap"`` (the default) shows the level of a box-filtered mip chain
that planar's rule picks for the depth (log2 of the texels per pixel at the fixation
point, rounded: the same level for both eyes, so it creates no disparity). Each
(texture, level) is loaded once (handed over as an uncompressed BMP: ~4 ms), then
swapped with ``changeVisualShape``. Nearest-texel sampling costs accuracy: over the 24
natural textures at 0.5 / 1 / 2 m and alpha*, alpha* +- 1 deg the central 128 px windows
match planar's within ~0.55 px (texture position) and ~0.45 px (disparity); medians
0.03-0.07 and 0.01-0.17 px (tests/unit/backends).

Scenes (``scene`` parameter, :class:`vbench.scene.Scene`): each object is a static body
whose visual shape is its textured mesh (:mod:`vbench_headmodel.scene`) and whose
collision shape is the exact primitive it stands for (a box, a sphere, a plane as a
2 cm slab behind it), so ``rayTest`` sees what MuJoCo's ``mj_ray`` sees. Each surface shows
the mip level planar's rule picks for its own distance and texture. Per stimulus the
objects move to :meth:`~vbench.scene.Scene.placements` and the cyclopean gaze ray (from the
head's origin along +z) is cast: the distance to the first body is ``depth_m``, whose
vergence is the target (on a sphere, which Bullet's cast misses by up to ~3 mm, the
distance is solved exactly once ``rayTest`` has named it).
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import math
import os
import sys
import tempfile
from collections.abc import Iterator
from typing import Any, Literal

import numpy as np
from PIL import Image
from pydantic import Field

from vbench.api import (
    Box,
    CameraModel,
    ComponentError,
    Eye,
    GazeHit,
    Texture,
    TextureResolver,
    no_texture_sets,
)
from vbench.scene import SceneObject
from vbench_headmodel import EYE_LINKS, HeadModel, to_urdf
from vbench_headmodel.backend import STIMULUS, SimulatedHeadBackend, mip_level
from vbench_headmodel.scene import object_mesh, texels_per_pixel
from vbench_headmodel.simulated import SimulatedHeadParams

PIP_HINT = "install the pybullet extra: pip install 'vbench[pybullet]'"
# A plane's collision shape: a slab this half thick just behind it (Bullet's ray cast
# misses a very thin box by its ~1 mm margin)
PLANE_SLAB_M = 0.01
NEAR_M = 0.01
FAR_M = 100.0

# Where TinyRenderer samples pixel (i, j) of a viewport, in OpenGL's pixel-centre
# coordinates of that viewport (x right, y down): at (i - 0.5, j + 0.5), measured
TINY_SAMPLE_OFFSET = (-0.5, 0.5)


class PybulletParams(SimulatedHeadParams):
    """Parameters of the pybullet backend (defaults: the iCub of the paper, as planar)."""

    sampling: Literal["mipmap", "full"] = Field(
        "mipmap", description="the texture level shown (nearest-texel sampled): the mip level "
        "planar's rule picks for the depth (mipmap), or always the full-resolution texture "
        "(full: aliases beyond ~1 m)")


def mip_chain(pixels: np.ndarray) -> list[np.ndarray]:
    """Level 0 and its area-averaged reductions to n / 2**k texels a side, down to 8.

    Each level is resampled from level 0 over the whole square (PIL's box filter), so an
    odd size loses no row and shifts nothing: texel k of a level of m texels is centred
    at (k + 0.5) / m of the side at every level.
    """
    base = np.asarray(pixels, dtype=np.float32)
    levels = [base]
    image = Image.fromarray(base, mode="F")
    size = base.shape[0] // 2
    while size >= 8:
        reduced = image.resize((size, size), Image.Resampling.BOX)
        levels.append(np.asarray(reduced, dtype=np.float32))
        size //= 2
    return levels


def projection_matrix(camera: CameraModel, box: Box) -> list[float]:
    """The OpenGL projection (column-major) that maps ``box`` of the pinhole image onto a
    viewport of the box's size, TinyRenderer's sampling point included."""
    f, width, height = camera.focal_px, box.width, box.height
    dx, dy = TINY_SAMPLE_OFFSET
    # the normalised device coordinates that put full-image point (u, v) where
    # TinyRenderer samples box pixel (u - x0, v - y0):
    # x = (2 (u - x0 + dx) + 1) / W - 1, y = 1 - (2 (v - y0 + dy) + 1) / H
    a = (2.0 * (camera.cx - box.x0 + dx) + 1.0) / width - 1.0
    b = 1.0 - (2.0 * (camera.cy - box.y0 + dy) + 1.0) / height
    depth = (FAR_M + NEAR_M) / (NEAR_M - FAR_M), 2.0 * FAR_M * NEAR_M / (NEAR_M - FAR_M)
    matrix = np.array([[2.0 * f / width, 0.0, -a, 0.0],
                       [0.0, 2.0 * f / height, -b, 0.0],
                       [0.0, 0.0, depth[0], depth[1]],
                       [0.0, 0.0, -1.0, 0.0]])
    values: list[float] = matrix.T.reshape(-1).tolist()
    return values


def view_matrix(rotation: np.ndarray, centre: np.ndarray) -> list[float]:
    """The OpenGL view matrix (column-major) of a CV camera (x right, y down, z forward)
    with camera-to-world ``rotation`` at ``centre``."""
    view = np.eye(4)
    view[:3, :3] = rotation.T
    view[:3, 3] = -rotation.T @ centre
    view = np.diag([1.0, -1.0, -1.0, 1.0]) @ view  # GL's camera looks along -z, y up
    values: list[float] = view.T.reshape(-1).tolist()
    return values


@contextlib.contextmanager
def _quiet_stdout() -> Iterator[None]:
    """File descriptors 1 and 2 pointed at /dev/null for the duration: pybullet's C code
    prints a banner on connecting, which would land in a run's log."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    try:
        with open(os.devnull, "wb") as null:
            os.dup2(null.fileno(), 1)
            os.dup2(null.fileno(), 2)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C's buffered streams, before the descriptors return
        for descriptor, copy in enumerate(saved, start=1):
            os.dup2(copy, descriptor)
            os.close(copy)


def import_pybullet() -> Any:
    """The pybullet module (imported when a backend is first built, its banner dropped)."""
    try:
        with _quiet_stdout():
            return importlib.import_module("pybullet")
    except ImportError as error:
        raise ComponentError(f"pybullet backend: the pybullet package is not installed "
                             f"({error}): {PIP_HINT}") from error


class PybulletBackend(SimulatedHeadBackend[PybulletParams]):
    """Renders any pixel box of either eye of the head model with pybullet's TinyRenderer."""

    name = "pybullet"

    def __init__(self, params: PybulletParams | None = None, head: HeadModel | None = None,
                 textures: TextureResolver = no_texture_sets) -> None:
        super().__init__(params or PybulletParams(), head, textures)
        self._pb = pb = import_pybullet()
        with _quiet_stdout():
            self._client = int(pb.connect(pb.DIRECT))
        if self._client < 0:
            raise ComponentError("pybullet: cannot connect a DIRECT physics client")
        self._numpy = bool(pb.isNumpyEnabled())
        self._robot = self._load_head()
        self._joints, self._links = self._index_joints()
        self._stimulus = self._make_stimulus() if self._plane else -1
        self._bodies = [self._make_object(item) for item in self._objects]
        self._surface_of = {body: f"scene.objects.{i}" for i, body in enumerate(self._bodies)}
        self._surface_of[self._stimulus] = STIMULUS
        self._object_shown: list[tuple[int, int] | None] = [None] * len(self._objects)
        # by the identity of the pixels (names need not be unique), which are held here
        self._pixels: dict[int, np.ndarray] = {}
        self._mips: dict[int, list[np.ndarray]] = {}
        self._textures: dict[tuple[int, int], int] = {}
        self._shown: tuple[int, int] | None = None
        self._texture: Texture | None = None
        self._views: dict[str, list[float]] = {}
        self._projections: dict[Box, list[float]] = {}

    # --- scene ---------------------------------------------------------------------

    def _load_head(self) -> int:
        pb = self._pb
        handle, path = tempfile.mkstemp(suffix=".urdf", prefix="vbench_head_")
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as stream:
                stream.write(to_urdf(self.head))
            robot = int(pb.loadURDF(path, useFixedBase=True,
                                    flags=pb.URDF_IGNORE_VISUAL_SHAPES,
                                    physicsClientId=self._client))
        finally:
            os.unlink(path)
        return robot

    def _index_joints(self) -> tuple[dict[str, int], dict[str, int]]:
        pb = self._pb
        joints: dict[str, int] = {}
        links: dict[str, int] = {}
        for index in range(pb.getNumJoints(self._robot, physicsClientId=self._client)):
            info = pb.getJointInfo(self._robot, index, physicsClientId=self._client)
            joints[info[1].decode()] = index
            links[info[12].decode()] = index
        return joints, links

    def _make_stimulus(self) -> int:
        pb = self._pb
        half = self.params.plane_size_m / 2.0
        vertices = [[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0],
                    [-half, half, 0.0]]
        # TinyRenderer's v runs bottom-up in the image file: texel (0, 0) at v = 1
        uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]
        shape = pb.createVisualShape(pb.GEOM_MESH, vertices=vertices, indices=[0, 2, 1, 0, 3, 2],
                                     uvs=uvs, normals=[[0.0, 0.0, -1.0]] * 4,
                                     rgbaColor=[1.0, 1.0, 1.0, 1.0],
                                     physicsClientId=self._client)
        collision = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[half, half, PLANE_SLAB_M],
            collisionFramePosition=[0.0, 0.0, PLANE_SLAB_M], physicsClientId=self._client)
        return int(pb.createMultiBody(baseMass=0.0, baseVisualShapeIndex=shape,
                                      baseCollisionShapeIndex=collision,
                                      basePosition=[0.0, 0.0, 1.0],
                                      physicsClientId=self._client))

    def _make_object(self, item: SceneObject) -> int:
        """A scene object: its textured mesh to draw, its exact primitive for the ray."""
        pb, client = self._pb, self._client
        mesh = object_mesh(item)
        uvs = mesh.uvs.copy()
        uvs[:, 1] = 1.0 - uvs[:, 1]  # TinyRenderer's v runs bottom-up
        visual = pb.createVisualShape(pb.GEOM_MESH, vertices=mesh.vertices.tolist(),
                                      indices=mesh.faces.reshape(-1).tolist(),
                                      uvs=uvs.tolist(), normals=mesh.normals.tolist(),
                                      rgbaColor=[1.0, 1.0, 1.0, 1.0], physicsClientId=client)
        hx, hy, hz = item.half_extents_m
        if item.kind == "sphere":
            collision = pb.createCollisionShape(pb.GEOM_SPHERE, radius=hx,
                                                physicsClientId=client)
        elif item.kind == "plane":
            collision = pb.createCollisionShape(
                pb.GEOM_BOX, halfExtents=[hx, hy, PLANE_SLAB_M],
                collisionFramePosition=[0.0, 0.0, PLANE_SLAB_M], physicsClientId=client)
        else:
            collision = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[hx, hy, hz],
                                                physicsClientId=client)
        return int(pb.createMultiBody(baseMass=0.0, baseVisualShapeIndex=visual,
                                      baseCollisionShapeIndex=collision,
                                      basePosition=list(item.position_m),
                                      physicsClientId=client))

    def _load_texture(self, pixels: np.ndarray) -> int:
        handle, path = tempfile.mkstemp(suffix=".bmp", prefix="vbench_texture_")
        os.close(handle)
        try:
            gray = (np.clip(pixels, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
            Image.fromarray(gray).convert("RGB").save(path)
            texture = int(self._pb.loadTexture(path, physicsClientId=self._client))
        finally:
            os.unlink(path)
        if texture < 0:
            raise ComponentError("pybullet: loadTexture failed")
        return texture

    # --- state ---------------------------------------------------------------------

    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        self._check_stimulus(texture, depth_m, (NEAR_M * 10, FAR_M / 2))
        pixels = texture.pixels
        placements = self._place(float(depth_m), FAR_M / 2)
        ident = self._chain(pixels)
        self._texture = texture
        self._depth = float(depth_m)
        self._placements = placements
        if self._plane:
            key = (ident, self.level())
            self._show(self._stimulus, key)
            self._shown = key
            self._pb.resetBasePositionAndOrientation(self._stimulus, [0.0, 0.0, self._depth],
                                                     [0.0, 0.0, 0.0, 1.0],
                                                     physicsClientId=self._client)
        for index, (item, fixed, centre) in enumerate(zip(
                self._objects, self._object_textures, placements, strict=True)):
            shown = pixels if fixed is None else fixed.pixels
            chain = self._mips[self._chain(shown)]
            key = (id(shown), self._level(chain, texels_per_pixel(
                item, shown.shape[1], centre[2], self.camera.focal_px)))
            if key != self._object_shown[index]:
                self._show(self._bodies[index], key)
                self._object_shown[index] = key
            self._pb.resetBasePositionAndOrientation(self._bodies[index], list(centre),
                                                     [0.0, 0.0, 0.0, 1.0],
                                                     physicsClientId=self._client)
        self._update_hit()

    def _chain(self, pixels: np.ndarray) -> int:
        """The mip chain of ``pixels``, made once (by identity: names need not be unique)."""
        ident = id(pixels)
        if ident not in self._mips:
            self._pixels[ident] = pixels
            self._mips[ident] = mip_chain(pixels) if self.params.sampling == "mipmap" \
                else [np.asarray(pixels, dtype=np.float32)]
        return ident

    def _show(self, body: int, key: tuple[int, int]) -> None:
        """Put level ``key[1]`` of the chain ``key[0]`` on ``body`` (loaded once)."""
        if key not in self._textures:
            self._textures[key] = self._load_texture(self._mips[key[0]][key[1]])
        self._pb.changeVisualShape(body, -1, textureUniqueId=self._textures[key],
                                   physicsClientId=self._client)

    def _cast_gaze(self) -> GazeHit:
        """``rayTest`` from the head's origin along +z: the first body and its distance."""
        hit = self._pb.rayTest([0.0, 0.0, 0.0], [0.0, 0.0, FAR_M],
                               physicsClientId=self._client)[0]
        body = int(hit[0])
        if body < 0 or body not in self._surface_of:
            raise self._no_surface()
        distance = float(hit[2]) * FAR_M
        surface = self._surface_of[body]
        if surface != STIMULUS:  # Bullet casts at a sphere within ~3 mm: solve it exactly
            index = self._bodies.index(body)
            item, (x, y, z) = self._objects[index], self._placements[index]
            radius = item.half_extents_m[0]
            if item.kind == "sphere" and x * x + y * y < radius * radius:
                distance = z - math.sqrt(radius * radius - x * x - y * y)
        return GazeHit(distance, surface)

    def level(self) -> int:
        """The mip level shown: planar's rule, log2 of the texels per pixel at the fixation
        point, rounded and clamped to the chain."""
        if self._texture is None:
            raise ComponentError("pybullet: no stimulus yet")
        chain = self._mips[id(self._texture.pixels)]
        return self._level(chain, self._plane_texels_per_pixel(self._texture.pixels.shape[0]))

    @staticmethod
    def _level(chain: list[np.ndarray], texels_per_pixel: float) -> int:
        """log2 of the texels per pixel, rounded and clamped to the chain."""
        if len(chain) == 1:
            return 0
        return round(mip_level(texels_per_pixel, len(chain)))

    def _eyes_moved(self) -> None:
        self._views.clear()

    def eye_pose(self, eye: Eye) -> tuple[np.ndarray, np.ndarray]:
        """The eye camera's camera-to-world rotation (CV axes: x right, y down, z along the
        optical axis) and centre, from the eye link's pose after setting the joints
        (planar's ``eye_pose``)."""
        self._check_open()
        pb, client = self._pb, self._client
        if not self._views:
            pb.resetJointState(self._robot, self._joints[self.head.tilt.name], 0.0,
                               physicsClientId=client)
            for side, joint in self.head.pan_joints.items():
                angle = math.radians(self.head.pan_for_vergence(self._vergence, side))
                pb.resetJointState(self._robot, self._joints[joint.name], angle,
                                   physicsClientId=client)
        state = pb.getLinkState(self._robot, self._links[EYE_LINKS[eye]],
                                computeForwardKinematics=True, physicsClientId=client)
        rotation = np.array(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return rotation, np.asarray(state[4], dtype=float)

    def _view(self, eye: Eye) -> list[float]:
        """The eye's view matrix (cached until the eyes move)."""
        view = self._views.get(eye)
        if view is None:
            view = self._views[eye] = view_matrix(*self.eye_pose(eye))
        return view

    # --- rendering -----------------------------------------------------------------

    def _has_stimulus(self) -> bool:
        return self._texture is not None

    def _render_inside(self, eye: Eye, box: Box) -> np.ndarray:
        pb = self._pb
        projection = self._projections.get(box)
        if projection is None:
            projection = self._projections[box] = projection_matrix(self.camera, box)
        _, _, rgba, _, segmentation = pb.getCameraImage(
            box.width, box.height, self._view(eye), projection, renderer=pb.ER_TINY_RENDERER,
            shadow=0, lightAmbientCoeff=1.0, lightDiffuseCoeff=0.0, lightSpecularCoeff=0.0,
            physicsClientId=self._client)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(box.height, box.width, 4)
        mask = np.asarray(segmentation).reshape(box.height, box.width)
        gray: np.ndarray = rgba[:, :, 0].astype(np.float32)
        gray *= np.float32(1.0 / 255.0)
        gray[mask < 0] = self.params.background
        return gray

    # --- lifetime ------------------------------------------------------------------

    def provenance(self) -> dict[str, str]:
        """pybullet's renderer: TinyRenderer, in software on the CPU (no GL)."""
        return {"renderer": "pybullet TinyRenderer (software, CPU)"}

    def _release(self) -> None:
        self._pb.disconnect(physicsClientId=self._client)
