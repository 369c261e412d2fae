"""The mujoco backend: vbench's head model and a textured plane, rendered by MuJoCo.

The scene is built with MjSpec from the head model's MJCF (:mod:`vbench_headmodel`):
the eye chain (``eyes_tilt`` -> ``l_eye_pan`` / ``r_eye_pan``, a camera at each optical
centre), the stimulus (a square mesh whose texture coordinates put texel (0, 0) at the
top-left as seen from the head, on a mocap body at the stimulus' depth) and a gray
background quad far behind it. The world frame is the head frame: x right, y down,
z forward.

Per step only the pose changes: ``qpos`` and the mocap position, then ``mj_kinematics``
and ``mj_camlight`` (no ``mj_forward``). A texture swap writes ``tex_data`` and uploads
it with ``mjr_uploadTexture``; the model is recompiled only when a texture of another
size comes. A render draws exactly the requested pixel box: the scene's GL camera is
given the off-centre frustum of that box (its edges through the box's outer pixel
edges, for the pinhole with focal length f and principal point ((w-1)/2, (h-1)/2)), so
a window costs its own pixels only.

Lighting is a pure ambient headlight (ambient 1, no diffuse, no specular), so a pixel
shows the texture's gray level (8 bits: the texture is uploaded as RGB bytes and the
image read back as bytes). Texture sampling differs from planar's: MuJoCo's GL
mip-maps the texture (the driver's box-filtered chain) and picks and blends levels per
pixel from the screen-space derivatives, where planar (``sampling = "mipmap"``)
samples bilinearly one Gaussian pyramid level chosen from the depth, the same for both
eyes. So beyond ~0.7 m the images are a little sharper than planar's (std ~3-4 %
higher) and the level can differ by a hair between the eyes. They agree on where
things are: over the 24 natural textures at 0.5 / 1 / 2 m and alpha*, alpha* +- 1 deg
the central 128 px windows match planar's within 0.25 px (texture position, median
0.01-0.03 px) and 0.13 px (disparity); they match planar's ``trilinear`` sampling
closer still (tests/unit/backends).

Scenes (``scene`` parameter, :class:`vbench.scene.Scene`): each object is a mocap body
holding its textured mesh (:mod:`vbench_headmodel.scene`, geom group 0) and the exact
primitive it stands for (a box, a sphere, a plane as a 20 um thick box; group 2, never
drawn). Its textures are uploaded once, beside the stimulus texture, which every surface
textured ``"stimulus"`` shares. Per stimulus the objects move to
:meth:`~vbench.scene.Scene.placements` and ``mj_ray`` casts the cyclopean gaze ray (from
the head's origin along +z) at the group-2 primitives: the distance to the first one is
``depth_m``, whose vergence is the target. The gray background quad (group 1) is drawn
but not ray-tested.

Threads: Mesa's llvmpipe rasterizes with ``LP_NUM_THREADS`` threads, set to 1 here
(``render_threads``) unless the environment says otherwise: vbench runs one job per
core, and a 128 px window is too small to gain from more (measured: the same speed).
"""

from __future__ import annotations

import importlib
import math
from typing import Any, Literal

import numpy as np
from pydantic import Field

from vbench.api import Box, ComponentError, Eye, GazeHit, Texture, TextureResolver, no_texture_sets
from vbench_headmodel import CAMERAS, HeadModel, to_mjcf
from vbench_headmodel.backend import STIMULUS, SURROUND, SimulatedHeadBackend
from vbench_headmodel.scene import PLANE_HALF_THICKNESS_M, object_mesh
from vbench_headmodel.simulated import SimulatedHeadParams
from vbench_mujoco import gl

# The near and far clipping planes (m) and where the background quad hangs.
NEAR_M = 0.01
FAR_M = 1000.0

# Geom groups: what the eyes draw, the background (drawn, not ray-tested), the primitives
# the gaze ray is cast at (never drawn); the head's shell is HeadModel.HEAD_GROUP.
DRAWN_GROUP, BACKGROUND_GROUP, RAY_GROUP = 0, 1, 2

# The backend whose GL context is current in this thread (several may live in a process).
_current: list[object] = [None]


class MujocoParams(SimulatedHeadParams):
    """Parameters of the mujoco backend (defaults: the iCub of the paper, as planar)."""

    background_distance_m: float = Field(
        100.0, gt=1.0, le=500.0,
        description="depth of the uniform gray quad behind the stimulus, m; stimuli must "
        "be nearer than half of it")
    gl: Literal["egl", "osmesa", "glfw"] = Field(
        "egl", description="MuJoCo's OpenGL platform (MUJOCO_GL; an MUJOCO_GL already in the "
        "environment wins): egl renders headless")
    render_threads: int | None = Field(
        1, ge=1, le=64, description="llvmpipe rasterizer threads (LP_NUM_THREADS, unless "
        "already set in the environment): 1 suits one job per core; None leaves Mesa's "
        "default (all cores)")
    probe_timeout_s: float = Field(
        30.0, gt=0.0, le=600.0,
        description="time allowed to the first GL context, made in a subprocess to turn a "
        "missing EGL into an error instead of a crash or a hang")


def import_mujoco(params: MujocoParams) -> Any:
    """The mujoco module, after the GL environment is set and probed."""
    gl.configure_environment(params.gl, params.render_threads)
    try:
        module = importlib.import_module("mujoco")
    except ImportError as error:
        raise ComponentError(f"mujoco backend: the mujoco package is not installed "
                             f"({error}): {gl.PIP_HINT}") from error
    gl.probe(params.probe_timeout_s)
    return module


class MujocoBackend(SimulatedHeadBackend[MujocoParams]):
    """Renders any pixel box of either eye of the head model with MuJoCo's OpenGL renderer."""

    name = "mujoco"

    def __init__(self, params: MujocoParams | None = None, head: HeadModel | None = None,
                 textures: TextureResolver = no_texture_sets) -> None:
        super().__init__(params or MujocoParams(), head, textures)
        p = self.params
        self._mj = import_mujoco(p)
        try:
            self._context: Any = self._mj.GLContext(2 * p.width, p.height)
            self._context.make_current()
        except Exception as error:  # the probe passed, yet this process has no GL
            raise ComponentError(f"mujoco backend: cannot create an OpenGL context ({error}); "
                                 f"apt-get install {gl.APT_PACKAGES}") from error
        _current[0] = self
        self._gl = gl.gl_strings()
        self._model: Any = None
        self._data: Any = None
        self._render: Any = None
        self._scene: Any = None
        self._texture_size = 0
        self._shown: np.ndarray | None = None  # the pixels on the GPU (by identity)
        self._posed = False
        self._buffers: dict[tuple[int, int], np.ndarray] = {}
        self._version = 0  # counts the changes of pose or stimulus
        self._pair_box: Box | None = None  # the box of the last right-eye request
        self._paired: tuple[Box, int, np.ndarray] | None = None  # a right image rendered early

    # --- scene ---------------------------------------------------------------------

    def _make_current(self) -> None:
        if _current[0] is not self:
            self._context.make_current()
            _current[0] = self

    def _build(self, size: int) -> None:
        """Compile the scene for square textures of ``size`` texels and set up rendering."""
        mj, p = self._mj, self.params
        self._make_current()
        spec = mj.MjSpec.from_string(to_mjcf(self.head))
        spec.stat.extent = 1.0  # so that znear / zfar below are in metres
        spec.stat.center = [0.0, 0.0, 0.0]
        spec.visual.map.znear = NEAR_M
        spec.visual.map.zfar = FAR_M
        spec.visual.global_.offwidth = 2 * p.width  # room for both eyes side by side
        spec.visual.quality.offsamples = 0  # no multisampling: edges only, and slower
        spec.visual.headlight.ambient = [1.0, 1.0, 1.0]
        spec.visual.headlight.diffuse = [0.0, 0.0, 0.0]
        spec.visual.headlight.specular = [0.0, 0.0, 0.0]
        gray = [0.5, 0.5, 0.5]
        spec.add_texture(name="stimulus", type=mj.mjtTexture.mjTEXTURE_2D, width=size,
                         height=size, nchannel=3, builtin=mj.mjtBuiltin.mjBUILTIN_FLAT,
                         rgb1=gray, rgb2=gray)
        material = spec.add_material(name="stimulus", specular=0.0, shininess=0.0,
                                     reflectance=0.0, emission=0.0)
        material.textures[mj.mjtTextureRole.mjTEXROLE_RGB] = "stimulus"
        half = p.plane_size_m / 2.0
        # texel (0, 0) is texture coordinate (0, 0): the top-left corner (-x, -y)
        spec.add_mesh(name="stimulus", uservert=[-half, -half, 0.0, half, -half, 0.0,
                                                 half, half, 0.0, -half, half, 0.0],
                      usertexcoord=[0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0],
                      userface=[0, 2, 1, 0, 3, 2],
                      inertia=mj.mjtMeshInertia.mjMESH_INERTIA_SHELL)
        surfaces: list[str] = []  # the mocap bodies, in order: the stimulus plane, the objects
        if self._plane:
            body = spec.worldbody.add_body(name=STIMULUS, mocap=True,
                                           pos=[0.0, 0.0, self._depth])
            body.add_geom(name=STIMULUS, type=mj.mjtGeom.mjGEOM_MESH, meshname="stimulus",
                          material="stimulus", contype=0, conaffinity=0, group=DRAWN_GROUP)
            body.add_geom(name=f"{STIMULUS}/ray", type=mj.mjtGeom.mjGEOM_BOX,
                          size=[half, half, PLANE_HALF_THICKNESS_M], contype=0,
                          conaffinity=0, group=RAY_GROUP)
            surfaces.append(STIMULUS)
        fixed = self._add_objects(spec, surfaces)
        distance = p.background_distance_m
        spec.worldbody.add_geom(
            name="background", type=mj.mjtGeom.mjGEOM_BOX, pos=[0.0, 0.0, distance],
            size=[10.0 * distance, 10.0 * distance, 0.01], contype=0, conaffinity=0,
            group=BACKGROUND_GROUP, rgba=[p.background, p.background, p.background, 1.0])
        try:
            model = spec.compile()
        except ValueError as error:  # MuJoCo's compiler names the element it refused
            raise ComponentError(f"mujoco: cannot compile the scene: {error}") from None
        for name, pixels in fixed.items():  # before the render context uploads them
            texture_id = mj.mj_name2id(model, mj.mjtObj.mjOBJ_TEXTURE, name)
            start, count = int(model.tex_adr[texture_id]), pixels.size * 3
            model.tex_data[start:start + count] = np.repeat(_bytes(pixels).reshape(-1), 3)
        if self._render is not None:
            self._render.free()
        self._model, self._data = model, mj.MjData(model)
        self._render = mj.MjrContext(model, mj.mjtFontScale.mjFONTSCALE_100)
        mj.mjr_setBuffer(mj.mjtFramebuffer.mjFB_OFFSCREEN, self._render)
        self._scene = mj.MjvScene(model, maxgeom=16 + len(surfaces))
        self._option = mj.MjvOption()
        self._option.geomgroup[:] = 0
        self._option.geomgroup[DRAWN_GROUP] = 1  # the head's shell (HEAD_GROUP) stays out,
        self._option.geomgroup[BACKGROUND_GROUP] = 1  # and the ray's primitives
        self._ray_groups = np.zeros(6, np.uint8)
        self._ray_groups[RAY_GROUP] = 1
        self._ray_geom = np.zeros(1, np.int32)
        body_ids = [mj.mj_name2id(model, mj.mjtObj.mjOBJ_BODY, name) for name in surfaces]
        self._mocap = {name: int(model.body_mocapid[body]) for name, body in
                       zip(surfaces, body_ids, strict=True)}
        self._surface_of = {int(geom): surfaces[body_ids.index(int(model.geom_bodyid[geom]))]
                            for geom in range(model.ngeom)
                            if model.geom_group[geom] == RAY_GROUP}
        self._camera = mj.MjvCamera()
        self._camera.type = mj.mjtCamera.mjCAMERA_FIXED
        self._perturb = mj.MjvPerturb()
        self._camera_ids = {eye: mj.mj_name2id(model, mj.mjtObj.mjOBJ_CAMERA, name)
                            for eye, name in CAMERAS.items()}
        self._qpos = {name: int(model.jnt_qposadr[mj.mj_name2id(model, mj.mjtObj.mjOBJ_JOINT,
                                                                name)])
                      for name in (self.head.tilt.name, self.head.left_pan.name,
                                   self.head.right_pan.name)}
        self._texture_size = size
        self._shown = None
        self._posed = False
        self._version += 1

    def _add_objects(self, spec: Any, surfaces: list[str]) -> dict[str, np.ndarray]:
        """The scene's objects as mocap bodies: a drawn mesh and the primitive the gaze ray
        is cast at; returns the fixed textures to write (by texture name)."""
        mj = self._mj
        fixed: dict[str, np.ndarray] = {}
        for index, (item, texture) in enumerate(zip(self._objects, self._object_textures,
                                                    strict=True)):
            name = f"scene.objects.{index}"
            material = "stimulus"
            if texture is not None:
                material = f"{name}/texture"
                size = texture.pixels.shape
                spec.add_texture(name=material, type=mj.mjtTexture.mjTEXTURE_2D,
                                 width=size[1], height=size[0], nchannel=3,
                                 builtin=mj.mjtBuiltin.mjBUILTIN_FLAT, rgb1=[0.5] * 3,
                                 rgb2=[0.5] * 3)
                made = spec.add_material(name=material, specular=0.0, shininess=0.0,
                                         reflectance=0.0, emission=0.0)
                made.textures[mj.mjtTextureRole.mjTEXROLE_RGB] = material
                fixed[material] = texture.pixels
            mesh = object_mesh(item)
            spec.add_mesh(name=name, uservert=mesh.vertices.reshape(-1).tolist(),
                          usertexcoord=mesh.uvs.reshape(-1).tolist(),
                          userface=mesh.faces.reshape(-1).tolist(),
                          inertia=mj.mjtMeshInertia.mjMESH_INERTIA_SHELL)
            body = spec.worldbody.add_body(name=name, mocap=True, pos=list(item.position_m))
            body.add_geom(name=name, type=mj.mjtGeom.mjGEOM_MESH, meshname=name,
                          material=material, contype=0, conaffinity=0, group=DRAWN_GROUP)
            hx, hy, hz = item.half_extents_m
            if item.kind == "sphere":
                kind, size3 = mj.mjtGeom.mjGEOM_SPHERE, [hx, 0.0, 0.0]
            else:
                kind, size3 = mj.mjtGeom.mjGEOM_BOX, [hx, hy, max(hz, PLANE_HALF_THICKNESS_M)]
            body.add_geom(name=f"{name}/ray", type=kind, size=size3, contype=0, conaffinity=0,
                          group=RAY_GROUP)
            surfaces.append(name)
        return fixed

    # --- state ---------------------------------------------------------------------

    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        limit = self.params.background_distance_m / 2.0
        self._check_stimulus(texture, depth_m, (NEAR_M * 10, limit))
        pixels = texture.pixels
        placements = self._place(float(depth_m), limit, " (half the background_distance_m)")
        self._depth = float(depth_m)
        self._placements = placements
        size = int(pixels.shape[0])
        if size != self._texture_size:
            self._build(size)
        if pixels is not self._shown:  # by identity: names need not be unique
            self._upload(pixels)
            self._shown = pixels
        self._posed = False
        self._version += 1
        self._update_hit()

    def _cast_gaze(self) -> GazeHit:
        """``mj_ray`` from the head's origin along +z at the surfaces' primitives."""
        if not self._posed:
            self._pose()
        mj = self._mj
        distance = mj.mj_ray(self._model, self._data, np.zeros(3), np.array([0.0, 0.0, 1.0]),
                             self._ray_groups, 1, -1, self._ray_geom)
        if distance < 0:
            raise self._no_surface()
        return GazeHit(float(distance), self._surface_of[int(self._ray_geom[0])])

    def _first_surfaces(self, origin: np.ndarray, directions: np.ndarray) -> list[str]:
        """``mj_multiRay`` along every direction at once, at the surfaces' primitives (the
        gaze ray's groups)."""
        if self.params.scene is None:
            return super()._first_surfaces(origin, directions)
        if not self._posed:
            self._pose()
        count = len(directions)
        geoms = np.empty(count, np.int32)
        distances = np.empty(count, np.float64)
        self._mj.mj_multiRay(self._model, self._data, origin,
                             np.ascontiguousarray(directions, dtype=np.float64).ravel(),
                             self._ray_groups, 1, -1, geoms, distances, None, count,
                             np.inf)
        return [self._surface_of[int(geom)] if geom >= 0 else SURROUND for geom in geoms]

    def _upload(self, pixels: np.ndarray) -> None:
        model = self._model
        start = int(model.tex_adr[0])
        count = self._texture_size * self._texture_size * 3
        model.tex_data[start:start + count] = np.repeat(_bytes(pixels).reshape(-1), 3)
        self._make_current()
        self._mj.mjr_uploadTexture(model, self._render, 0)

    def _eyes_moved(self) -> None:
        self._posed = False
        self._version += 1

    def _pose(self) -> None:
        """Joint angles and the stimulus' place, then the kinematics of the cameras only."""
        mj, data = self._mj, self._data
        data.qpos[self._qpos[self.head.tilt.name]] = 0.0
        for eye, joint in self.head.pan_joints.items():
            data.qpos[self._qpos[joint.name]] = math.radians(
                self.head.pan_for_vergence(self._vergence, eye))
        if self._plane:
            data.mocap_pos[self._mocap[STIMULUS]] = (0.0, 0.0, self._depth)
        for index, centre in enumerate(self._placements):
            data.mocap_pos[self._mocap[f"scene.objects.{index}"]] = centre
        mj.mj_kinematics(self._model, data)
        mj.mj_camlight(self._model, data)
        self._posed = True

    def eye_pose(self, eye: Eye) -> tuple[np.ndarray, np.ndarray]:
        """The eye camera's camera-to-world rotation (CV axes: x right, y down, z along the
        optical axis) and centre, as MuJoCo's kinematics put it (planar's ``eye_pose``)."""
        if self._model is None:
            raise ComponentError("mujoco: eye_pose called before set_stimulus")
        if not self._posed:
            self._pose()
        camera_id = self._camera_ids[eye]
        frame = np.asarray(self._data.cam_xmat[camera_id], dtype=float).reshape(3, 3)
        rotation: np.ndarray = frame @ np.diag([1.0, -1.0, -1.0])  # MuJoCo: y up, looks -z
        return rotation, np.array(self._data.cam_xpos[camera_id], dtype=float)

    # --- rendering -----------------------------------------------------------------

    def _has_stimulus(self) -> bool:
        return self._model is not None

    def _render_inside(self, eye: Eye, box: Box) -> np.ndarray:
        """One eye's box inside the sensor.

        A left box within the last right one (the right eye's source box of the
        controller's window: the window itself, or larger through an insult) renders both
        eyes over that right box in one pass (side by side: one GL round trip instead of
        two), crops the left box from it and keeps the right image for the right eye's
        request that follows, at the same pose. A pixel may then differ by 1/255 from a
        render of its box alone (GL rounding); the same requests give the same images.
        """
        if eye == "right":
            paired, self._paired = self._paired, None
            self._pair_box = box
            if paired is not None and paired[0] == box and paired[1] == self._version:
                return paired[2]
            return self._draw(box, ("right",))[0]
        pair_box = self._pair_box
        if pair_box is not None and pair_box.contains(box):
            left, right = self._draw(pair_box, ("left", "right"))
            self._paired = (pair_box, self._version, right)
            return left if pair_box == box else np.ascontiguousarray(pair_box.crop(left, box))
        return self._draw(box, ("left",))[0]

    def _draw(self, box: Box, eyes: tuple[Eye, ...]) -> list[np.ndarray]:
        """Render ``box`` of each of ``eyes`` (one or two, side by side) in one pass."""
        mj, scene, data = self._mj, self._scene, self._data
        self._make_current()
        if not self._posed:
            self._pose()
        self._camera.fixedcamid = self._camera_ids[eyes[0]]
        mj.mjv_updateScene(self._model, data, self._option, self._perturb, self._camera,
                           mj.mjtCatBit.mjCAT_ALL, scene)
        scene.stereo = (mj.mjtStereo.mjSTEREO_SIDEBYSIDE if len(eyes) == 2
                        else mj.mjtStereo.mjSTEREO_NONE)
        # the frustum through the box's outer pixel edges, at the near plane
        f, cx, cy = self.camera.focal_px, self.camera.cx, self.camera.cy
        left, right = (box.x0 - 0.5 - cx) / f, (box.x1 - 0.5 - cx) / f
        top, bottom = (cy - box.y0 + 0.5) / f, (cy - box.y1 + 0.5) / f
        for index, gl_camera in enumerate(scene.camera):
            # the eye camera's own pose (MuJoCo would offset stereo cameras by an ipd)
            camera_id = self._camera_ids[eyes[min(index, len(eyes) - 1)]]
            frame = data.cam_xmat[camera_id]
            gl_camera.pos = data.cam_xpos[camera_id]
            gl_camera.forward = (-frame[2], -frame[5], -frame[8])
            gl_camera.up = (frame[1], frame[4], frame[7])
            near = gl_camera.frustum_near
            gl_camera.frustum_center = near * (left + right) / 2.0
            gl_camera.frustum_width = near * (right - left) / 2.0
            gl_camera.frustum_top = near * top
            gl_camera.frustum_bottom = near * bottom
        width = box.width * len(eyes)
        rect = mj.MjrRect(0, 0, width, box.height)
        mj.mjr_render(rect, scene, self._render)
        rgb = self._buffers.get((box.height, width))
        if rgb is None:
            rgb = self._buffers[(box.height, width)] = np.empty((box.height, width, 3), np.uint8)
        mj.mjr_readPixels(rgb, None, rect, self._render)
        # GL's rows run bottom-up; the texture is gray, so one channel holds the image
        gray: np.ndarray = rgb[::-1, :, 0].astype(np.float32)
        gray *= np.float32(1.0 / 255.0)
        if len(eyes) == 1:
            return [gray]
        return [np.ascontiguousarray(gray[:, k * box.width:(k + 1) * box.width])
                for k in range(len(eyes))]

    # --- lifetime ------------------------------------------------------------------

    def provenance(self) -> dict[str, str]:
        """GL_VENDOR, GL_RENDERER and GL_VERSION of the context (software GL shows)."""
        return dict(self._gl)

    def _release(self) -> None:
        self._make_current()
        if self._render is not None:
            self._render.free()
            self._render = None
        self._context.free()
        _current[0] = None


def _bytes(pixels: np.ndarray) -> np.ndarray:
    """Gray levels in [0, 1] as bytes (rounded)."""
    gray = np.clip(np.asarray(pixels, dtype=np.float32), 0.0, 1.0) * 255.0 + 0.5
    return gray.astype(np.uint8)
