"""vbench's own small model of the iCub eye chain, loadable by MuJoCo and pybullet.

One description (:class:`HeadModel`, a dataclass) is the source of truth; :func:`to_urdf`
writes it as a URDF string (pybullet) and :func:`to_mjcf` as an MJCF string (MuJoCo; the
backend may also build it with MjSpec from the same numbers). Nothing here imports a
simulator. The numbers are iCub's, from iKin's ``iCubEye`` (v2): the eyes tilt together
about a horizontal axis through both optical centres (iKin link 6: d = +-0.034 m, limits
[-35, 15] deg), then each eye pans about its own vertical axis through its optical centre
(iKin link 7, limits [-50, 50] deg); the optical centres are 0.068 m apart. The neck is
left out: vbench's head frame is the eyes' frame at zero neck angles.

Head frame (vbench's): x right, y down, z forward, origin midway between the optical
centres. A camera frame is the CV one (x right, y down, z along the optical axis). Joint
signs: ``eyes_tilt`` turns about +x (positive: look up), each pan about +y (positive:
turn toward +x, i.e. the head's right); vergence alpha puts the left eye at +alpha/2 and
the right at -alpha/2 (each eye turns inward by alpha/2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar
from xml.sax.saxutils import quoteattr

__all__ = [
    "EYE_LINKS",
    "HEAD_LINK",
    "TILT_LINK",
    "HeadModel",
    "Joint",
    "to_mjcf",
    "to_urdf",
]

HEAD_LINK = "head"
TILT_LINK = "eyes_tilt_link"
EYE_LINKS = {"left": "l_eye", "right": "r_eye"}
CAMERAS = {"left": "l_eye_camera", "right": "r_eye_camera"}


@dataclass(frozen=True)
class Joint:
    """A revolute joint: its name, the axis (in its parent's frame) and limits in degrees."""

    name: str
    axis: tuple[float, float, float]
    lower_deg: float
    upper_deg: float

    @property
    def limits_rad(self) -> tuple[float, float]:
        return math.radians(self.lower_deg), math.radians(self.upper_deg)


@dataclass(frozen=True)
class HeadModel:
    """The eye chain: head -> eyes_tilt -> {l_eye_pan, r_eye_pan}, cameras at the eyes.

    ``baseline_m`` is the distance between the optical centres; the cameras are pinholes
    of ``width`` x ``height`` px with focal length ``focal_px`` and the principal point
    at the image centre. ``head_geoms`` are optional boxes (centre, half sizes, in the
    head frame) standing for the head's shell: visual only, and kept out of the eye
    cameras (MuJoCo: geom group :attr:`HEAD_GROUP`, not rendered by the eyes; pybullet:
    loaded with URDF_IGNORE_VISUAL_SHAPES).
    """

    baseline_m: float = 0.068
    width: int = 320
    height: int = 240
    focal_px: float = 257.0
    tilt: Joint = field(default_factory=lambda: Joint("eyes_tilt", (1.0, 0.0, 0.0), -35.0, 15.0))
    left_pan: Joint = field(default_factory=lambda: Joint("l_eye_pan", (0.0, 1.0, 0.0),
                                                          -50.0, 50.0))
    right_pan: Joint = field(default_factory=lambda: Joint("r_eye_pan", (0.0, 1.0, 0.0),
                                                           -50.0, 50.0))
    head_geoms: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
        ((0.0, -0.02, -0.06), (0.06, 0.07, 0.05)),)

    HEAD_GROUP: ClassVar[int] = 3  # MuJoCo geom group of the head's shell (the eye cameras skip it)

    def __post_init__(self) -> None:
        if self.baseline_m <= 0 or self.focal_px <= 0 or self.width < 1 or self.height < 1:
            raise ValueError("baseline, focal length and image size must be positive")

    @property
    def pan_joints(self) -> dict[str, Joint]:
        return {"left": self.left_pan, "right": self.right_pan}

    def eye_offset(self, eye: str) -> tuple[float, float, float]:
        """The eye's optical centre in the tilt link's (= head's, at zero) frame."""
        half = self.baseline_m / 2.0
        return (-half if eye == "left" else half, 0.0, 0.0)

    @property
    def fovy_deg(self) -> float:
        """The vertical field of view of the whole image: 2 atan((h / 2) / f)."""
        return math.degrees(2.0 * math.atan(self.height / 2.0 / self.focal_px))

    @staticmethod
    def pan_for_vergence(vergence_deg: float, eye: str) -> float:
        """The pan angle (deg) of ``eye`` at vergence ``vergence_deg`` and version 0."""
        return vergence_deg / 2.0 if eye == "left" else -vergence_deg / 2.0

    def eye_pose(self, eye: str, tilt_deg: float, pan_deg: float
                 ) -> tuple[tuple[tuple[float, ...], ...], tuple[float, float, float]]:
        """The eye camera's camera-to-head rotation (rows) and centre in closed form:
        R = R_x(tilt) R_y(pan) (the tilt carries the pan axes), C = R_x(tilt) offset."""
        t, p = math.radians(tilt_deg), math.radians(pan_deg)
        ct, st, cp, sp = math.cos(t), math.sin(t), math.cos(p), math.sin(p)
        tilt = ((1.0, 0.0, 0.0), (0.0, ct, -st), (0.0, st, ct))
        pan = ((cp, 0.0, sp), (0.0, 1.0, 0.0), (-sp, 0.0, cp))
        rotation = tuple(tuple(sum(tilt[i][k] * pan[k][j] for k in range(3)) for j in range(3))
                         for i in range(3))
        offset = self.eye_offset(eye)
        centre = tuple(sum(tilt[i][k] * offset[k] for k in range(3)) for i in range(3))
        return rotation, (centre[0], centre[1], centre[2])

    def vergence_limits_deg(self) -> tuple[float, float]:
        """The vergence range the pan joints allow (each eye turns by half of it)."""
        lower = max(2.0 * self.left_pan.lower_deg, -2.0 * self.right_pan.upper_deg)
        upper = min(2.0 * self.left_pan.upper_deg, -2.0 * self.right_pan.lower_deg)
        return lower, upper


def _vec(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.9g}" for v in values)


def to_urdf(model: HeadModel, name: str = "vbench_head") -> str:
    """The chain as URDF. The world frame of the loading simulator is the head frame.

    Every link has a tiny inertia (pybullet wants one); only the head has visuals.
    """
    inertial = ('<inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.01"/>'
                '<inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>'
                '</inertial>')
    lines = [f"<robot name={quoteattr(name)}>"]
    visuals = "".join(
        f'<visual><origin xyz="{_vec(centre)}" rpy="0 0 0"/><geometry><box size='
        f'"{_vec(tuple(2 * s for s in half))}"/></geometry></visual>'
        for centre, half in model.head_geoms)
    lines.append(f'<link name="{HEAD_LINK}">{inertial}{visuals}</link>')
    lines.append(f'<link name="{TILT_LINK}">{inertial}</link>')
    lower, upper = model.tilt.limits_rad
    lines.append(
        f'<joint name="{model.tilt.name}" type="revolute"><parent link="{HEAD_LINK}"/>'
        f'<child link="{TILT_LINK}"/><origin xyz="0 0 0" rpy="0 0 0"/>'
        f'<axis xyz="{_vec(model.tilt.axis)}"/>'
        f'<limit lower="{lower:.9g}" upper="{upper:.9g}" effort="1" velocity="10"/></joint>')
    for eye, joint in model.pan_joints.items():
        link = EYE_LINKS[eye]
        lower, upper = joint.limits_rad
        lines.append(f'<link name="{link}">{inertial}</link>')
        lines.append(
            f'<joint name="{joint.name}" type="revolute"><parent link="{TILT_LINK}"/>'
            f'<child link="{link}"/><origin xyz="{_vec(model.eye_offset(eye))}" rpy="0 0 0"/>'
            f'<axis xyz="{_vec(joint.axis)}"/>'
            f'<limit lower="{lower:.9g}" upper="{upper:.9g}" effort="1" velocity="10"/>'
            '</joint>')
    lines.append("</robot>")
    return "\n".join(lines)


# MuJoCo's camera looks along its -z with +y up; the CV eye frame looks along +z with +y
# down: the camera sits in the eye body turned by pi about x (quaternion w x y z).
MJ_CAMERA_QUAT = (0.0, 1.0, 0.0, 0.0)


def to_mjcf(model: HeadModel, name: str = "vbench_head") -> str:
    """The chain as an MJCF string (world frame = head frame), with a camera per eye.

    The cameras' intrinsics are the model's (``focal_pixel``, ``principal_pixel`` 0 =
    image centre, ``resolution``); the head's shell is in geom group ``HEAD_GROUP``.
    """
    tilt_lo, tilt_hi = model.tilt.lower_deg, model.tilt.upper_deg
    pixel = 1e-5  # a nominal pixel pitch (m): MuJoCo wants a sensor size in length units
    sensor = (model.width * pixel, model.height * pixel)
    lines = [f"<mujoco model={quoteattr(name)}>",
             '<compiler angle="degree"/>',
             f'<visual><global offwidth="{model.width}" offheight="{model.height}"/></visual>',
             "<worldbody>",
             f'<body name="{HEAD_LINK}">']
    for centre, half in model.head_geoms:
        lines.append(f'<geom type="box" pos="{_vec(centre)}" size="{_vec(half)}" '
                     f'contype="0" conaffinity="0" group="{model.HEAD_GROUP}" '
                     'rgba="0.9 0.9 0.9 1"/>')
    lines.append(f'<body name="{TILT_LINK}">')
    lines.append(f'<joint name="{model.tilt.name}" type="hinge" axis="{_vec(model.tilt.axis)}" '
                 f'range="{tilt_lo:.9g} {tilt_hi:.9g}" limited="true"/>')
    lines.append('<inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>')
    for eye, joint in model.pan_joints.items():
        lines.append(f'<body name="{EYE_LINKS[eye]}" pos="{_vec(model.eye_offset(eye))}">')
        lines.append(f'<joint name="{joint.name}" type="hinge" axis="{_vec(joint.axis)}" '
                     f'range="{joint.lower_deg:.9g} {joint.upper_deg:.9g}" limited="true"/>')
        lines.append('<inertial pos="0 0 0" mass="0.01" diaginertia="1e-6 1e-6 1e-6"/>')
        lines.append(
            f'<camera name="{CAMERAS[eye]}" pos="0 0 0" quat="{_vec(MJ_CAMERA_QUAT)}" '
            f'resolution="{model.width} {model.height}" '
            f'sensorsize="{_vec(sensor)}" focalpixel="{model.focal_px:.9g} '
            f'{model.focal_px:.9g}" principalpixel="0 0"/>')
        lines.append("</body>")
    lines.extend(["</body>", "</body>", "</worldbody>", "</mujoco>"])
    return "\n".join(lines)
