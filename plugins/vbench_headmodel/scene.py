"""A :class:`~vbench.scene.Scene`'s surfaces as textured triangle meshes, for both simulators.

Each object becomes one mesh in its own frame (centred on the object, axes of the head
frame: x right, y down, z forward) with texture coordinates in the image convention:
(u, v) = (0, 0) at texel (0, 0), the top-left of the texture, u along its columns and v
down its rows (MuJoCo's; pybullet's v runs the other way). Triangles wind so that their
normals point out of the object (toward the head for a plane).

The simulators draw these meshes and find the ground truth by casting the cyclopean gaze
ray at the exact primitive (a box, a sphere, a plane as a thin box): a sphere's
tessellation (:data:`SPHERE_SEGMENTS`) stays within 0.25 % of its radius of the sphere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vbench.scene import SceneObject

#: Segments around a sphere (and half as many from pole to pole).
SPHERE_SEGMENTS = 48
#: Half the thickness of the primitive a plane is ray-tested as, m.
PLANE_HALF_THICKNESS_M = 1e-5


@dataclass(frozen=True)
class Mesh:
    """Vertices (n, 3), per-vertex normals (n, 3), texture coordinates (n, 2: the image
    convention) and triangles (m, 3) of an object, in its own frame."""

    vertices: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    faces: np.ndarray


def _quad(centre: np.ndarray, u: np.ndarray, v: np.ndarray, start: int
          ) -> tuple[list[np.ndarray], list[tuple[float, float]], list[tuple[int, int, int]]]:
    """A face: ``centre`` +- ``u`` (texture columns) +- ``v`` (rows), normal v x u."""
    corners = [centre - u - v, centre + u - v, centre + u + v, centre - u + v]
    uvs = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    faces = [(start, start + 2, start + 1), (start, start + 3, start + 2)]
    return corners, uvs, faces


def object_mesh(item: SceneObject) -> Mesh:
    """The object's surface as a textured mesh (see the module's conventions)."""
    if item.kind == "sphere":
        return sphere_mesh(item.half_extents_m[0])
    hx, hy, hz = item.half_extents_m
    x, y, z = np.eye(3)
    # (outward normal, texture u axis, texture v axis) per face, u = n x v
    if item.kind == "plane":
        frames = [(-z, x, y)]
    else:
        frames = [(-z, x, y), (z, -x, y), (x, z, y), (-x, -z, y), (-y, -x, z), (y, -x, -z)]
    half = np.array([hx, hy, hz])
    vertices: list[np.ndarray] = []
    normals: list[np.ndarray] = []
    uvs: list[tuple[float, float]] = []
    faces: list[tuple[int, int, int]] = []
    for normal, u, v in frames:
        corners, face_uvs, triangles = _quad(normal * half, u * half, v * half, len(vertices))
        vertices += corners
        normals += [normal] * 4
        uvs += face_uvs
        faces += triangles
    return Mesh(np.array(vertices), np.array(normals), np.array(uvs), np.array(faces))


def sphere_mesh(radius: float, segments: int = SPHERE_SEGMENTS) -> Mesh:
    """A UV sphere: column u = 0.5 of the texture faces the head (-z), row 0 at the top."""
    rings = segments // 2
    theta = np.linspace(0.0, math.pi, rings + 1)[:, None]      # from the top (-y) down
    u = np.linspace(0.0, 1.0, segments + 1)[None, :]
    phi = 2.0 * math.pi * (u - 0.5)
    normals = np.stack(np.broadcast_arrays(np.sin(theta) * np.sin(phi), -np.cos(theta),
                                           -np.sin(theta) * np.cos(phi)), axis=-1)
    uvs = np.stack(np.broadcast_arrays(u, theta / math.pi), axis=-1)
    faces = []
    width = segments + 1
    for i in range(rings):
        for j in range(segments):
            a, b, c, d = i * width + j, i * width + j + 1, (i + 1) * width + j + 1, \
                (i + 1) * width + j
            if i > 0:
                faces.append((a, c, b))
            if i < rings - 1:
                faces.append((a, d, c))
    flat = normals.reshape(-1, 3)
    return Mesh(radius * flat, flat, uvs.reshape(-1, 2), np.array(faces))


def texels_per_pixel(item: SceneObject, texture_size: int, distance_m: float,
                     focal_px: float) -> float:
    """How many texels of the object's texture one pixel spans at ``distance_m`` (on the
    face toward the head: the texture covers the face's width; a sphere's circumference)."""
    hx = item.half_extents_m[0]
    span = 2.0 * math.pi * hx if item.kind == "sphere" else 2.0 * hx
    return distance_m * texture_size / (focal_px * span)
