"""mujoco and pybullet see what planar sees: the central disparity agrees to a fraction of
a pixel, for every natural texture, at 0.5 / 1 / 2 m and at alpha* and alpha* +- 1 deg,
with and without the right camera's insults (applied as the protocol does, through
vbench.testing.Viewer: the core's Eyes)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from simulators import SIMULATORS, build, simulator_fixture
from support import measure_shift, ncc, require

from vbench._host.plugins import Registry
from vbench.api import Backend, Perturbation, TextureSet
from vbench.testing import Viewer
from vbench_perturbations import CameraRotation

require("mujoco", "mujoco")
require("pybullet", "pybullet")

DEPTHS = (0.5, 1.0, 2.0)
OFFSETS_DEG = (-1.0, 0.0, 1.0)
WINDOW = (128, 128)
#: the largest residual allowed (px): mujoco samples bilinearly from mip-maps, pybullet
#: takes the nearest texel
TOLERANCE_PX = {"mujoco": 0.25, "pybullet": 0.75}


@pytest.fixture(scope="module", params=SIMULATORS)
def simulator(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    yield from simulator_fixture(request, registry)


@pytest.fixture(scope="module")
def planar(registry: Registry) -> Iterator[Backend]:
    backend = build(registry, "planar")
    yield backend
    backend.close()


def horizontal_disparity(left: np.ndarray, right: np.ndarray, search: int = 12) -> float:
    """The sub-pixel horizontal shift of the centre from left to right, after taking out the
    vertical one (a tilt moves the right image vertically) by a 2-D integer search."""
    rows, cols = left.shape
    cy, cx = rows // 2, cols // 2
    reference = left[cy - 16:cy + 16, cx - 16:cx + 16]
    scores = {(dy, dx): ncc(reference, right[cy - 16 + dy:cy + 16 + dy, cx - 16 + dx:cx + 16 + dx])
              for dy in range(-search, search + 1) for dx in range(-search, search + 1)}
    dy, _ = max(scores, key=scores.__getitem__)
    return float(measure_shift(left, np.roll(right, -dy, axis=0), search=search)[0])


def residuals(simulator: Backend, planar: Backend,
              perturbations: tuple[Perturbation, ...] = ()) -> tuple[float, float, float]:
    """(left vs planar's left, right vs planar's right, disparity minus planar's), px,
    of the central window as the controller sees it."""
    frame = Viewer(simulator, WINDOW, perturbations).observe()
    reference = Viewer(planar, WINDOW, perturbations).observe()
    left, left_peak = measure_shift(reference.left, frame.left)
    right, right_peak = measure_shift(reference.right, frame.right)
    assert min(left_peak, right_peak) > 0.75
    measure = horizontal_disparity if perturbations else (
        lambda a, b: measure_shift(a, b)[0])
    disparity = measure(frame.left, frame.right)
    planar_disparity = measure(reference.left, reference.right)
    return left, right, disparity - planar_disparity


def pose(backends: tuple[Backend, ...], texture_index: int, natural: TextureSet, depth: float,
         vergence: float | None = None, offset: float = 0.0) -> None:
    for backend in backends:
        backend.set_stimulus(natural.textures[texture_index], depth)
        backend.set_vergence((backend.target_vergence_deg() if vergence is None else vergence)
                             + offset)


@pytest.mark.parametrize("depth", DEPTHS)
def test_central_disparity_agrees_with_planar(simulator: Backend, planar: Backend,
                                              natural: TextureSet, depth: float) -> None:
    name = type(simulator).__name__.removesuffix("Backend").lower()
    tolerance = TOLERANCE_PX[name]
    worst = np.zeros(3)
    for index in range(len(natural)):
        for offset in OFFSETS_DEG:
            pose((simulator, planar), index, natural, depth, offset=offset)
            errors = np.abs(residuals(simulator, planar))
            assert np.all(errors <= tolerance), (natural.textures[index].name, depth, offset,
                                                 errors)
            worst = np.maximum(worst, errors)
    print(f"{name} at {depth} m: worst |left|, |right|, |disparity| residual (px): {worst}")


@pytest.mark.parametrize("insult", [dict(tilt_deg=2.0), dict(roll_deg=5.0), dict(pan_deg=2.0),
                                    dict(tilt_deg=1.0, pan_deg=-1.0, roll_deg=3.0)],
                         ids=["tilt2", "roll5", "pan2", "mixed"])
def test_central_disparity_agrees_under_the_insults(simulator: Backend, planar: Backend,
                                                    natural: TextureSet,
                                                    insult: dict[str, float]) -> None:
    name = type(simulator).__name__.removesuffix("Backend").lower()
    rotation = CameraRotation(planar.camera, **insult)
    worst = np.zeros(3)
    eyes = Viewer(planar, WINDOW, (rotation,))
    for index, depth in ((3, 0.5), (8, 1.0), (12, 2.0)):
        pose((planar,), index, natural, depth)
        target = eyes.target_vergence_deg()  # nulls the disparity through the insult
        for offset in OFFSETS_DEG:
            pose((simulator, planar), index, natural, depth, vergence=target, offset=offset)
            errors = np.abs(residuals(simulator, planar, (rotation,)))
            assert np.all(errors <= TOLERANCE_PX[name]), (insult, depth, offset, errors)
            worst = np.maximum(worst, errors)
    print(f"{name} under {insult}: worst |left|, |right|, |disparity| residual (px): {worst}")
