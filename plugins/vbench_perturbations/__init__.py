"""Insults to the right camera: blur, roll, tilt and pan (Lonini et al. 2013, section 2.2)."""

from __future__ import annotations

from vbench import hookimpl
from vbench.api import PerturbationRegistrar
from vbench_perturbations.blur import BlurParams, GaussianBlur
from vbench_perturbations.rotation import (
    AngleParams,
    CameraRotation,
    RotationParams,
)

__all__ = ["AngleParams", "BlurParams", "CameraRotation", "GaussianBlur", "RotationParams"]


@hookimpl
def vbench_register_perturbations(register: PerturbationRegistrar) -> None:
    register("blur", GaussianBlur.from_params, params=BlurParams,
             description="rotationally symmetric Gaussian blur, kernel 2 ceil(3 sigma) + 1")
    register("roll", CameraRotation.roll, params=AngleParams,
             description="in-plane rotation of the right camera (about the optical axis)")
    register("tilt", CameraRotation.tilt, params=AngleParams,
             description="vertical rotation of the right camera (about its x axis)")
    register("pan", CameraRotation.pan, params=AngleParams,
             description="horizontal rotation of the right camera (about its y axis)")
    register("rotation", CameraRotation.from_params, params=RotationParams,
             description="tilt, pan and roll of the right camera in one homography")
