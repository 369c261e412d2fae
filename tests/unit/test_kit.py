"""The conformance kit itself: every check is seen to fail on a component broken for it."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import ConfigDict, Field

from vbench.api import (
    Backend,
    BackendContext,
    Box,
    Controller,
    ControllerContext,
    Executor,
    ExecutorContext,
    JobOutcome,
    JobReporter,
    JobT,
    NoParams,
    Params,
    Perturbation,
    PerturbationContext,
    ProgressSink,
    StereoFrame,
    Texture,
    TextureSet,
    TextureSetContext,
)
from vbench.testing import (
    ConformanceError,
    check_backend,
    check_controller,
    check_executor,
    check_perturbation,
    check_texture_set,
    component,
)
from vbench_perturbations import CameraRotation
from vbench_planar import PlanarBackend, PlanarParams


def fails(check: str, run: Callable[[], object]) -> ConformanceError:
    with pytest.raises(ConformanceError) as info:
        run()
    assert info.value.check == check, str(info.value)
    return info.value


# --- parameters ----------------------------------------------------------------------------

class Undescribed(Params):
    gain: float = 1.0


class Lenient(Params):
    model_config = ConfigDict(extra="allow", frozen=True)
    gain: float = Field(1.0, description="a gain")


class Required(Params):
    gain: float = Field(..., description="a gain without a default or an example")


def still(params: Params, context: ControllerContext) -> Controller:
    class Still(Controller):
        def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
            return 0.0
    return Still()


@pytest.mark.parametrize(("model", "check"), [
    (Undescribed, "params are described"), (Required, "params are described"),
    (Lenient, "params reject unknown keys")])
def test_parameter_checks_fail(model: type[Params], check: str) -> None:
    error = fails(check, lambda: check_controller(component("controller", "x", still, model)))
    assert "controller 'x'" in str(error)


def test_a_required_parameter_may_be_given() -> None:
    assert check_controller(component("controller", "x", still, Required),
                            params={"gain": 2.0}).passed


# --- backends ------------------------------------------------------------------------------

class Planar(PlanarBackend):
    """The planar backend, to be broken one way at a time."""

    @classmethod
    def make(cls, params: PlanarParams, context: BackendContext) -> Backend:
        return cls(params)


class WrongShape(Planar):
    def render(self, eye: Any, box: Box) -> np.ndarray:
        return super().render(eye, box)[1:]


class Float64(Planar):
    def render(self, eye: Any, box: Box) -> np.ndarray:
        return super().render(eye, box).astype(np.float64)


class NaNs(Planar):
    def render(self, eye: Any, box: Box) -> np.ndarray:
        image = super().render(eye, box)
        image[0, 0] = np.nan
        return image


class Unclipped(Planar):
    def set_vergence(self, vergence_deg: float) -> float:
        self._vergence = vergence_deg
        return vergence_deg


class Noisy(Planar):
    def render(self, eye: Any, box: Box) -> np.ndarray:
        image = super().render(eye, box)
        image[image.shape[0] // 2, image.shape[1] // 2] += np.random.default_rng().random()
        return image


class WrongTarget(Planar):
    def target_vergence_deg(self) -> float:
        return super().target_vergence_deg() + 0.5


@pytest.mark.parametrize(("backend", "check"), [
    (WrongShape, "renders boxes"), (Float64, "renders boxes"), (NaNs, "renders boxes"),
    (Unclipped, "keeps the vergence within its limits"), (Noisy, "is deterministic"),
    (WrongTarget, "target agrees with the camera")])
def test_backend_checks_fail(backend: type[Planar], check: str) -> None:
    fails(check, lambda: check_backend(component("backend", "b", backend.make, PlanarParams)))


def test_the_planar_backend_passes() -> None:
    assert "target agrees with the camera" in check_backend(
        component("backend", "b", Planar.make, PlanarParams)).passed


# --- perturbations -----------------------------------------------------------------------

class Shift(Perturbation):
    """Moves the image 3 px right; honest or not about it."""

    def __init__(self, honest: bool, shape_ok: bool = True) -> None:
        self.honest, self.shape_ok = honest, shape_ok

    def source_box(self, box: Box) -> Box:
        return Box(box.x0 - 3, box.y0, box.width, box.height)

    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        out = np.ascontiguousarray(image, dtype=np.float32)
        return out if self.shape_ok else out[:, :-1]

    def source_point(self, x: float, y: float) -> tuple[float, float]:
        return (x - 3.0, y) if self.honest else (x, y)


def shift(honest: bool, shape_ok: bool = True) -> Callable[[Params, PerturbationContext],
                                                          Perturbation]:
    return lambda params, context: Shift(honest, shape_ok)


def test_perturbation_checks_fail() -> None:
    assert check_perturbation(component("perturbation", "p", shift(True), NoParams)).passed
    fails("source_point agrees with apply",
          lambda: check_perturbation(component("perturbation", "p", shift(False), NoParams)))
    fails("transforms boxes", lambda: check_perturbation(
        component("perturbation", "p", shift(True, shape_ok=False), NoParams)))


def test_a_lying_rotation_is_caught() -> None:
    class Lying(CameraRotation):
        def source_point(self, x: float, y: float) -> tuple[float, float]:
            return x, y

    def factory(params: Params, context: PerturbationContext) -> Perturbation:
        return Lying(context.camera, pan_deg=2.0)

    fails("source_point agrees with apply",
          lambda: check_perturbation(component("perturbation", "p", factory, NoParams)))


# --- controllers ----------------------------------------------------------------------------

class Scripted(Controller):
    """Acts by a rule, broken as asked."""

    observation_size = (32, 32)

    def __init__(self, mode: str, context: ControllerContext) -> None:
        self.mode, self.rng, self.offset = mode, context.rng, 0.0

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        if self.mode == "nan" and not frame.left.any():
            return float("nan")
        if self.mode == "unseeded":
            return float(np.random.default_rng().integers(3))
        self.offset += 0.25
        return self.offset

    def save_state(self, path: Path) -> None:
        path.write_text(str(self.offset))

    def load_state(self, path: Path) -> None:
        if self.mode != "forgets":
            self.offset = float(path.read_text())


def scripted(mode: str) -> Callable[[Params, ControllerContext], Controller]:
    return lambda params, context: Scripted(mode, context)


@pytest.mark.parametrize(("mode", "check"), [
    ("nan", "acts finitely"), ("unseeded", "one seed, one sequence"),
    ("forgets", "state round-trips")])
def test_controller_checks_fail(mode: str, check: str) -> None:
    assert "state round-trips" in check_controller(
        component("controller", "c", scripted("good"), NoParams)).passed
    fails(check, lambda: check_controller(component("controller", "c", scripted(mode),
                                                    NoParams)))


def test_a_window_larger_than_the_camera_fails() -> None:
    class Greedy(Scripted):
        observation_size = (640, 32)

    fails("asks for a window that fits the camera", lambda: check_controller(
        component("controller", "c", lambda p, c: Greedy("good", c), NoParams)))


# --- texture sets -------------------------------------------------------------------------------

def texture_set(*pixels: np.ndarray) -> Callable[[Params, TextureSetContext], TextureSet]:
    textures = tuple(Texture(f"t{i}", p) for i, p in enumerate(pixels))
    return lambda params, context: TextureSet("s", textures)


@pytest.mark.parametrize("pixels", [
    (), (np.full((256, 256), 0.5, np.float32),), (np.random.default_rng(0).random(
        (64, 64), dtype=np.float32),), (np.random.default_rng(0).random((256, 200),
                                                                         dtype=np.float32),),
    (np.random.default_rng(0).random((256, 256)),)],
    ids=["empty", "constant", "too small", "not square", "float64"])
def test_texture_set_checks_fail(pixels: Sequence[np.ndarray]) -> None:
    fails("textures are usable",
          lambda: check_texture_set(component("texture_set", "s", texture_set(*pixels),
                                              NoParams)))


# --- executors ---------------------------------------------------------------------------

class Sloppy(Executor):
    """Runs jobs in this process; drops or repeats outcomes as asked."""

    in_process = True

    def __init__(self, mode: str) -> None:
        self.mode = mode

    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        for index, job in enumerate(jobs):
            if self.mode == "drops" and index == 0:
                continue
            def report(phase: str, done: int, total: int, key: str = job.key) -> None:
                if self.mode != "mute":
                    on_progress(key, phase, done, total)
            outcome = run_job(job, report)
            on_outcome(outcome)
            if self.mode == "repeats":
                on_outcome(outcome)


def sloppy(mode: str) -> Callable[[Params, ExecutorContext], Executor]:
    return lambda params, context: Sloppy(mode)


@pytest.mark.parametrize(("mode", "check"), [
    ("drops", "runs every job once"), ("repeats", "runs every job once"),
    ("mute", "relays progress")])
def test_executor_checks_fail(mode: str, check: str) -> None:
    assert check_executor(component("executor", "e", sloppy("good"), NoParams)).passed
    fails(check, lambda: check_executor(component("executor", "e", sloppy(mode), NoParams)))
