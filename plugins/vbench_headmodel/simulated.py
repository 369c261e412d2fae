"""What the simulator backends of the head share: their common parameters (a scene among
them), and the camera, head model and vergence range those give."""

from __future__ import annotations

from pydantic import Field, ValidationInfo, field_validator, model_validator

from vbench.api import CameraModel, ComponentError, Params
from vbench.scene import Scene
from vbench_headmodel import HeadModel


class SimulatedHeadParams(Params):
    """The head, the stimulus plane and the vergence range (defaults: the iCub of the
    paper, as planar)."""

    width: int = Field(320, ge=16, le=4096, description="image width, px")
    height: int = Field(240, ge=16, le=4096, description="image height, px")
    focal_px: float = Field(257.0, gt=0, description="focal length, px")
    baseline_m: float = Field(0.068, gt=0, le=1.0, description="interocular distance, m")
    plane_size_m: float = Field(1.0, gt=0, description="side of the textured square, m")
    background: float = Field(0.5, ge=0.0, le=1.0,
                              description="gray level around the plane (sensor fill is 0)")
    vergence_min_deg: float = Field(0.0, ge=-10.0, le=90.0, description="lowest vergence")
    vergence_max_deg: float = Field(20.0, ge=-10.0, le=90.0, description="highest vergence")
    scene: Scene | None = Field(
        None, description="textured objects (planes, boxes, spheres) replacing the stimulus "
        "plane or in front of it (vbench.scene.Scene; docs/backends.md#scenes); the ground "
        "truth is the surface the cyclopean gaze ray meets first. None: the stimulus plane "
        "alone")

    @model_validator(mode="after")
    def _check_range(self) -> SimulatedHeadParams:
        if self.vergence_min_deg >= self.vergence_max_deg:
            raise ValueError("vergence_min_deg must be below vergence_max_deg")
        return self

    @field_validator("scene")
    @classmethod
    def _check_view(cls, scene: Scene | None, info: ValidationInfo) -> Scene | None:
        """Objects fixed in the head frame must show in an eye at some vergence."""
        data = info.data
        needed = ("width", "height", "focal_px", "baseline_m", "vergence_min_deg",
                  "vergence_max_deg")
        if scene is None or not all(key in data for key in needed):
            return scene
        camera = CameraModel(data["width"], data["height"], data["focal_px"],
                             data["baseline_m"])
        problems = scene.view_problems(camera, (data["vergence_min_deg"],
                                                data["vergence_max_deg"]))
        if problems:
            raise ValueError("; ".join(problems))
        return scene


def simulated_head(backend: str, params: SimulatedHeadParams, head: HeadModel | None
                   ) -> tuple[CameraModel, HeadModel, tuple[float, float]]:
    """The camera, the head model (``head``, whose cameras must agree with the parameters,
    or one built from them) and the vergence range: vbench's and the joints', intersected."""
    p = params
    camera = CameraModel(p.width, p.height, p.focal_px, p.baseline_m)
    model = head or HeadModel(baseline_m=p.baseline_m, width=p.width, height=p.height,
                              focal_px=p.focal_px)
    if (model.baseline_m, model.width, model.height, model.focal_px) != (
            p.baseline_m, p.width, p.height, p.focal_px):
        raise ComponentError(f"{backend}: the head model's cameras differ from the parameters")
    low, high = model.vergence_limits_deg()
    limits = (max(p.vergence_min_deg, low), min(p.vergence_max_deg, high))
    if limits[0] >= limits[1]:
        raise ComponentError(f"{backend}: the vergence range {p.vergence_min_deg}.."
                             f"{p.vergence_max_deg} is outside the eyes' joint limits")
    return camera, model, limits
