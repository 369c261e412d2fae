"""The conformance checks, one function per kind of component."""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from vbench._host.plugins import ComponentKind, ComponentSpec, default_registry
from vbench._host.textures import texture_resolver
from vbench.api import (
    Backend,
    BackendContext,
    Box,
    CameraModel,
    Controller,
    ControllerContext,
    Executor,
    ExecutorContext,
    Eye,
    JobOutcome,
    JobReporter,
    Params,
    Perturbation,
    PerturbationContext,
    StereoFrame,
    TextureSet,
    TextureSetContext,
)
from vbench.scene import SCENE_PARAM
from vbench.testing.helpers import noise_texture, shifted_pair

#: The widest window a shipped controller looks at (the AEC's coarse scale), px.
WIDEST_WINDOW = 128
SEED = 20130


class ConformanceError(AssertionError):
    """A component that breaks its contract: which one, which check, what was seen."""

    def __init__(self, component: str, check: str, seen: str) -> None:
        super().__init__(f"{component}: check '{check}' failed: {seen}")
        self.component, self.check, self.seen = component, check, seen


@dataclass
class CheckReport:
    """The checks a component passed (and those that did not apply, with why)."""

    component: str
    passed: list[str] = field(default_factory=list)
    not_applicable: dict[str, str] = field(default_factory=dict)


def component(kind: ComponentKind, name: str, factory: Callable[[Any, Any], Any],
              params: type[Params], argument: str | None = None) -> ComponentSpec:
    """A component described in place (not registered), to check it before registering."""
    return ComponentSpec(kind, name, factory, params, description="", plugin="(in place)",
                         argument=argument)


class _Checker:
    """Runs named checks on one component and records them."""

    def __init__(self, spec: ComponentSpec) -> None:
        self.spec = spec
        self.report = CheckReport(f"{spec.kind.replace('_', ' ')} '{spec.name}'")

    def fail(self, check: str, seen: str) -> ConformanceError:
        return ConformanceError(self.report.component, check, seen)

    @contextmanager
    def check(self, name: str) -> Iterator[None]:
        try:
            yield
        except ConformanceError:
            raise
        except Exception as exc:  # the component raised: that is what was seen
            raise self.fail(name, f"raised {type(exc).__name__}: {exc}") from exc
        self.report.passed.append(name)

    def skip(self, name: str, why: str) -> None:
        self.report.not_applicable[name] = why


def _resolve(kind: ComponentKind, target: str | ComponentSpec) -> ComponentSpec:
    if isinstance(target, ComponentSpec):
        if target.kind != kind:
            raise TypeError(f"{target.name} is a {target.kind}, not a {kind}")
        return target
    return default_registry().get(kind, target)


def _example_values(model: type[Params]) -> dict[str, Any]:
    """Values for the required fields, from their ``examples``."""
    out = {}
    for name, info in model.model_fields.items():
        if info.is_required() and info.examples:
            out[name] = info.examples[0]
    return out


def _check_params(checker: _Checker, overrides: Mapping[str, Any] | None) -> Params:
    """Every field described, defaulted or exemplified; unknown keys refused."""
    model = checker.spec.params
    with checker.check("params are described"):
        for name, info in model.model_fields.items():
            if not (info.description or "").strip():
                raise checker.fail("params are described", f"field '{name}' of "
                                   f"{model.__name__} has no description")
            if info.is_required() and not info.examples and name not in (overrides or {}):
                raise checker.fail("params are described", f"required field '{name}' of "
                                   f"{model.__name__} has neither a default nor examples")
    raw = {**_example_values(model), **(overrides or {})}
    with checker.check("params reject unknown keys"):
        try:
            model.model_validate({**raw, "no_such_key_anywhere": 1})
        except ValidationError as exc:
            if not any(e["type"] == "extra_forbidden" for e in exc.errors()):
                raise checker.fail("params reject unknown keys",
                                   f"an unknown key gave {exc.errors()[0]['type']}") from None
        else:
            raise checker.fail("params reject unknown keys",
                               f"{model.__name__} accepted the key 'no_such_key_anywhere'")
    with checker.check("params validate"):
        return model.model_validate(raw)
    raise AssertionError("unreachable")  # pragma: no cover - the check re-raises


def _finite_float32(checker: _Checker, check: str, array: object, shape: tuple[int, ...],
                    what: str) -> np.ndarray:
    if not isinstance(array, np.ndarray):
        raise checker.fail(check, f"{what} is a {type(array).__name__}, not a numpy array")
    if array.shape != shape:
        raise checker.fail(check, f"{what} has shape {array.shape}, expected {shape}")
    if array.dtype != np.float32:
        raise checker.fail(check, f"{what} is {array.dtype}, expected float32")
    if not np.all(np.isfinite(array)):
        raise checker.fail(check, f"{what} holds {int((~np.isfinite(array)).sum())} non-finite "
                           f"values")
    return array


def _context_seed(offset: int = 0) -> np.random.SeedSequence:
    return np.random.SeedSequence(SEED, spawn_key=(offset,))


# --- backends ------------------------------------------------------------------------------

def check_backend(target: str | ComponentSpec, *, params: Mapping[str, Any] | None = None
                  ) -> CheckReport:
    """Renders boxes of the right shape and type, keeps the vergence within its limits, is
    deterministic, and has a target its camera agrees with (no disparity at the centre)."""
    checker = _Checker(_resolve("backend", target))
    model = _check_params(checker, params)

    first, second = _backend_pair(checker, model, "builds")
    try:
        _check_backend_pair(checker, first, second)
    finally:
        first.close()
        second.close()
    _check_backend_scene(checker, {**_example_values(checker.spec.params), **(params or {})})
    return checker.report


#: The kit's scene: a noise-textured background plane at 2.5 m and, on the gaze ray, a
#: 0.2 m box wearing the stimulus texture, centred at the stimulus depth (jittered a little).
KIT_SCENE: dict[str, Any] = {"objects": [
    {"kind": "plane", "size_m": [5.0], "position_m": [0.0, 0.0, 2.5], "texture": "noise:7"},
    {"kind": "box", "size_m": [0.2], "anchor": "stimulus", "position_m": [0.0, 0.0, 0.0],
     "jitter_m": [0.02, 0.02, 0.0]}]}
KIT_BACKGROUND_M, KIT_BOX_HALF_M = 2.5, 0.1


def _check_backend_scene(checker: _Checker, raw: Mapping[str, Any]) -> None:
    """A backend with a ``scene`` parameter shows the kit's scene and reports the surface the
    cyclopean gaze ray meets first (the box in front, the background when the box stands
    behind it), with a target that nulls the disparity there; one without refuses a scene
    at validation, naming the key."""
    model = checker.spec.params
    name = "scene: refused at validation, naming the key"
    try:
        scened = model.model_validate({**raw, SCENE_PARAM: KIT_SCENE})
    except ValidationError as exc:
        with checker.check(name):
            if not any(SCENE_PARAM in map(str, e["loc"]) for e in exc.errors()):
                raise checker.fail(name, f"the errors name {[e['loc'] for e in exc.errors()]}, "
                                   f"not '{SCENE_PARAM}'") from None
        checker.skip("scene: the gaze ray's first surface", "the backend shows no scene")
        return
    checker.skip(name, "the backend takes a scene")
    check = "scene: bad objects refused at validation, naming the key"
    with checker.check(check):
        bad: dict[str, tuple[dict[str, Any], str]] = {
            "behind the eyes": ({"position_m": [0.0, 0.0, -0.5]}, "position_m"),
            "an unknown texture": ({"texture": "no-such-texture-anywhere"}, "texture")}
        for what, (change, key) in bad.items():
            objects = [KIT_SCENE["objects"][0], {**KIT_SCENE["objects"][1], "anchor": "head",
                                                 **change}]
            try:
                model.model_validate({**raw, SCENE_PARAM: {"objects": objects}})
            except ValidationError as exc:
                where = [".".join(map(str, e["loc"])) for e in exc.errors()]
                if not any(SCENE_PARAM in w and (key in w or key in e["msg"] or "objects.1"
                                                 in e["msg"])
                           for w, e in zip(where, exc.errors(), strict=True)):
                    raise checker.fail(check, f"an object {what} was refused at {where}, "
                                       f"naming neither {SCENE_PARAM}...{key} nor the "
                                       "object") from None
            else:
                raise checker.fail(check, f"an object {what} was accepted")

    first, second = _backend_pair(checker, scened, "scene: builds")
    try:
        _check_scene_pair(checker, first, second)
    finally:
        first.close()
        second.close()


def _check_scene_pair(checker: _Checker, first: Backend, second: Backend) -> None:
    texture = noise_texture(512, seed=3)
    camera = first.camera
    window = camera.central_box(min(96, camera.width), min(64, camera.height))
    check = "scene: the gaze ray's first surface"
    # the box's front face at d - 0.1 m; at 3.2 m it stands behind the background
    cases = {0.8: ("scene.objects.1", 0.8 - KIT_BOX_HALF_M),
             1.6: ("scene.objects.1", 1.6 - KIT_BOX_HALF_M),
             3.2: ("scene.objects.0", KIT_BACKGROUND_M)}
    with checker.check(check):
        for depth, (surface, expected) in cases.items():
            first.set_stimulus(texture, depth)
            hit = first.gaze_hit()
            if hit.surface != surface or abs(hit.depth_m - expected) > 2e-3:
                raise checker.fail(check, f"stimulus depth {depth} m: the gaze ray met "
                                   f"{hit.surface} at {hit.depth_m:.4f} m, expected {surface} "
                                   f"at {expected:.4f} m")
            if not math.isclose(first.depth_m, hit.depth_m, abs_tol=1e-9) or not math.isclose(
                    first.target_vergence_deg(), camera.target_vergence_deg(hit.depth_m),
                    abs_tol=1e-6):
                raise checker.fail(check, f"stimulus depth {depth} m: depth_m {first.depth_m} "
                                   f"and the target {first.target_vergence_deg():.4f} deg do "
                                   f"not follow the gaze hit at {hit.depth_m:.4f} m")
            target = first.target_vergence_deg()
            if not math.isclose(first.set_vergence(target), target, abs_tol=1e-6):
                continue
            disparity = _centre_disparity(first.render("left", window),
                                          first.render("right", window))
            if abs(disparity) > 0.5:
                raise checker.fail(check, f"stimulus depth {depth} m: at the target "
                                   f"{target:.3f} deg the centre disparity on {surface} is "
                                   f"{disparity:+.2f} px (want 0)")
    check = "scene: deterministic"
    with checker.check(check):
        for backend in (first, second):
            backend.set_stimulus(texture, 1.1)
            backend.set_vergence(4.0)
        box = camera.central_box(min(128, camera.width), min(128, camera.height))
        if first.gaze_hit() != second.gaze_hit():
            raise checker.fail(check, f"two builds met {first.gaze_hit()} and "
                               f"{second.gaze_hit()}")
        for eye in ("left", "right"):
            if not np.array_equal(first.render(eye, box), second.render(eye, box)):
                raise checker.fail(check, f"two builds render the {eye} eye's scene "
                                   "differently")


def _backend_pair(checker: _Checker, model: Params, check: str) -> tuple[Backend, Backend]:
    """Two backends built from ``model`` (each with a fresh context), under ``check``."""

    def build() -> Backend:
        seed = _context_seed()
        backend = checker.spec.build(model, BackendContext(
            np.random.default_rng(seed), seed, textures=texture_resolver(default_registry())))
        if not isinstance(backend, Backend):
            raise checker.fail(check, f"the factory returned {type(backend).__name__}")
        return backend

    with checker.check(check):
        pair = build(), build()
    return pair


def _check_backend_pair(checker: _Checker, first: Backend, second: Backend) -> None:
    camera = first.camera
    texture = noise_texture(512, seed=1)
    with checker.check("has a camera and vergence limits"):
        if not isinstance(camera, CameraModel):
            raise checker.fail("has a camera and vergence limits",
                               f"camera is a {type(camera).__name__}")
        low, high = first.vergence_limits
        if not low < high:
            raise checker.fail("has a camera and vergence limits",
                               f"vergence_limits {first.vergence_limits}")
    for backend in (first, second):
        backend.set_stimulus(texture, 1.0)
        backend.set_vergence(backend.target_vergence_deg())
    boxes = {"central 128": camera.central_box(min(128, camera.width), min(128, camera.height)),
             "whole sensor": camera.sensor,
             "off the sensor's corner": Box(-16, -8, 48, 40)}
    with checker.check("renders boxes"):
        for label, box in boxes.items():
            for eye in ("left", "right"):
                image = _finite_float32(checker, "renders boxes", first.render(eye, box),
                                        box.shape, f"the {eye} eye's {label} box")
        corner = first.render("left", boxes["off the sensor's corner"])
        if np.any(corner[:8, :] != 0.0) or np.any(corner[:, :16] != 0.0):
            raise checker.fail("renders boxes", "pixels outside the sensor are not 0")
        del image
    with checker.check("keeps the vergence within its limits"):
        low, high = first.vergence_limits
        for wanted in (-1e6, low - 1.0, 0.5 * (low + high), high + 1.0, 1e6):
            reached = first.set_vergence(wanted)
            if not (math.isfinite(reached) and low - 1e-9 <= reached <= high + 1e-9):
                raise checker.fail("keeps the vergence within its limits",
                                   f"asked {wanted}, reached {reached} (limits {low}, {high})")
            if not math.isclose(first.vergence_deg, reached, abs_tol=1e-9):
                raise checker.fail("keeps the vergence within its limits",
                                   f"vergence_deg {first.vergence_deg} after reaching {reached}")
    with checker.check("is deterministic"):
        for backend in (first, second):
            backend.set_stimulus(texture, 0.8)
            backend.set_vergence(5.0)
        box = boxes["central 128"]
        eyes: tuple[Eye, ...] = ("left", "right")
        for eye in eyes:
            if not np.array_equal(first.render(eye, box), second.render(eye, box)):
                raise checker.fail("is deterministic", f"two builds from one seed render the "
                                   f"{eye} eye differently")
    with checker.check("target agrees with the camera"):
        window = camera.central_box(min(96, camera.width), min(64, camera.height))
        for depth in (0.6, 1.5):
            first.set_stimulus(texture, depth)
            target = first.target_vergence_deg()
            measured = {}
            for offset in (0.0, -1.0, 1.0):
                reached = first.set_vergence(target + offset)
                if not math.isclose(reached, target + offset, abs_tol=1e-6):
                    continue  # beyond the limits at this depth
                measured[offset] = _centre_disparity(first.render("left", window),
                                                     first.render("right", window))
            if 0.0 not in measured or abs(measured[0.0]) > 0.5:
                raise checker.fail("target agrees with the camera", f"at depth {depth} m and "
                                   f"the target vergence {target:.3f} deg the centre disparity "
                                   f"is {measured.get(0.0, float('nan')):+.2f} px (want 0)")
            if -1.0 in measured and 1.0 in measured and not (
                    measured[-1.0] * measured[1.0] < 0 and min(abs(measured[-1.0]),
                                                               abs(measured[1.0])) > 1.0):
                raise checker.fail("target agrees with the camera", f"at depth {depth} m a "
                                   f"+-1 deg offset gives disparities {measured[-1.0]:+.2f} / "
                                   f"{measured[1.0]:+.2f} px (want opposite, over 1 px)")


def _centre_disparity(left: np.ndarray, right: np.ndarray, size: int = 24,
                      search: int = 12) -> float:
    """The horizontal shift (px) of the right view's centre against the left's (ZNCC)."""
    rows, cols = left.shape
    r0, c0 = (rows - size) // 2, (cols - size) // 2
    patch = left[r0:r0 + size, c0:c0 + size].astype(np.float64)
    patch = (patch - patch.mean()) / (np.linalg.norm(patch - patch.mean()) + 1e-12)
    scores = []
    for shift in range(-search, search + 1):
        window = right[r0:r0 + size, c0 + shift:c0 + shift + size].astype(np.float64)
        window = (window - window.mean()) / (np.linalg.norm(window - window.mean()) + 1e-12)
        scores.append(float(np.sum(patch * window)))
    values = np.array(scores)
    best = int(np.argmax(values))
    offset = 0.0
    if 0 < best < len(values) - 1:
        a, b, c = values[best - 1], values[best], values[best + 1]
        if a - 2 * b + c < 0:
            offset = 0.5 * (a - c) / (a - 2 * b + c)
    return best - search + offset


# --- perturbations ----------------------------------------------------------------------------

def check_perturbation(target: str | ComponentSpec, *,
                       params: Mapping[str, Any] | None = None,
                       camera: CameraModel | None = None) -> CheckReport:
    """Transforms boxes into the right shape and type, deterministically, and shows at each
    output pixel what :meth:`~vbench.api.Perturbation.source_point` says (a bright dot)."""
    checker = _Checker(_resolve("perturbation", target))
    model = _check_params(checker, params)
    camera = camera or CameraModel()

    def build() -> Perturbation:
        seed = _context_seed(1)
        made = checker.spec.build(model, PerturbationContext(
            camera, np.random.default_rng(seed), seed))
        if not isinstance(made, Perturbation):
            raise checker.fail("builds", f"the factory returned {type(made).__name__}")
        return made

    with checker.check("builds"):
        first, second = build(), build()
    texture = noise_texture(640, seed=2).pixels
    boxes = [camera.central_box(128, 128), camera.central_box(72, 72), Box(10, 12, 40, 30)]

    def source_image(source: Box) -> np.ndarray:
        return np.ascontiguousarray(texture[:source.height, :source.width])

    with checker.check("transforms boxes"):
        for box in boxes:
            source = first.source_box(box)
            if not isinstance(source, Box):
                raise checker.fail("transforms boxes", f"source_box gave {source!r}")
            _finite_float32(checker, "transforms boxes",
                            first.apply(source_image(source), source, box), box.shape,
                            f"the output of box {box}")
    with checker.check("is deterministic"):
        box = boxes[0]
        source = first.source_box(box)
        image = source_image(source)
        if not np.array_equal(first.apply(image, source, box), second.apply(image, source, box)):
            raise checker.fail("is deterministic", "two builds from one seed transform one "
                               "image differently")
    with checker.check("source_point agrees with apply"):
        for x, y in ((camera.cx, camera.cy), (camera.cx + 17.0, camera.cy - 11.0)):
            _check_source_point(checker, first, x, y)
    return checker.report


def _check_source_point(checker: _Checker, perturbation: Perturbation, x: float,
                        y: float) -> None:
    box = Box(int(round(x)) - 24, int(round(y)) - 24, 48, 48)
    source = perturbation.source_box(box)
    sx, sy = perturbation.source_point(x, y)
    rows = np.arange(source.y0, source.y1, dtype=np.float64)[:, None]
    cols = np.arange(source.x0, source.x1, dtype=np.float64)[None, :]
    dot = np.exp(-((cols - sx) ** 2 + (rows - sy) ** 2) / (2 * 1.5 ** 2)).astype(np.float32)
    out = np.asarray(perturbation.apply(dot, source, box), dtype=np.float64)
    weights = np.where(out > 0.5 * out.max(), out, 0.0)
    if weights.sum() <= 0:
        raise checker.fail("source_point agrees with apply", f"the dot placed at the source "
                           f"point ({sx:.1f}, {sy:.1f}) of ({x:.1f}, {y:.1f}) left the output box")
    gy, gx = np.mgrid[box.y0:box.y1, box.x0:box.x1]
    cx, cy = float((weights * gx).sum() / weights.sum()), float((weights * gy).sum()
                                                                / weights.sum())
    if math.hypot(cx - x, cy - y) > 1.0:
        raise checker.fail("source_point agrees with apply", f"a dot at source_point"
                           f"({x:.1f}, {y:.1f}) = ({sx:.1f}, {sy:.1f}) shows at ({cx:.1f}, "
                           f"{cy:.1f}), not at ({x:.1f}, {y:.1f})")


# --- controllers -----------------------------------------------------------------------------

def check_controller(target: str | ComponentSpec, *,
                     params: Mapping[str, Any] | None = None, steps: int = 30) -> CheckReport:
    """Acts finitely on blank, noise and textured frames, in training and in testing; one
    seed gives one sequence of actions; a saved state, loaded, gives the same actions."""
    checker = _Checker(_resolve("controller", target))
    model = _check_params(checker, params)

    def build() -> Controller:
        seed = _context_seed(2)
        made = checker.spec.build(model, ControllerContext(np.random.default_rng(seed), seed))
        if not isinstance(made, Controller):
            raise checker.fail("builds", f"the factory returned {type(made).__name__}")
        return made

    with checker.check("builds"):
        first, second = build(), build()
    with checker.check("asks for a window that fits the camera"):
        size = first.observation_size
        camera = CameraModel()
        if size is not None and not (0 < size[0] <= camera.width and 0 < size[1] <= camera.height):
            raise checker.fail("asks for a window that fits the camera",
                               f"observation_size {size} (the iCub's camera is "
                               f"{camera.width}x{camera.height})")
    shape = (0, 0) if first.observation_size is None else (first.observation_size[1],
                                                           first.observation_size[0])
    rng = np.random.default_rng(3)
    frames = {"blank": StereoFrame(np.zeros(shape, np.float32), np.zeros(shape, np.float32)),
              "noise": StereoFrame(rng.random(shape, dtype=np.float32),
                                   rng.random(shape, dtype=np.float32)),
              "textured": shifted_pair(shape, 2) if shape != (0, 0) else StereoFrame(
                  np.zeros(shape, np.float32), np.zeros(shape, np.float32))}
    sequence = [frames[name] for name in ("textured", "noise", "blank")] * (steps // 3 + 1)
    with checker.check("acts finitely"):
        for training in (True, False):
            first.set_training(training)
            for name, frame in frames.items():
                for new in (True, False):
                    _finite_action(checker, first.act(frame, new), f"{name} frame, "
                                   f"{'training' if training else 'testing'}")
            for key, value in {**first.diagnostics(), **first.probe(frames["textured"])}.items():
                if not math.isfinite(float(value)):
                    raise checker.fail("acts finitely", f"diagnostics/probe {key!r} = {value}")
    with checker.check("one seed, one sequence"):
        a, b = build(), build()
        for step, frame in enumerate(sequence[:steps]):
            one, two = a.act(frame, step % 10 == 0), b.act(frame, step % 10 == 0)
            if one != two:
                raise checker.fail("one seed, one sequence", f"step {step}: {one} vs {two}")
    with tempfile.TemporaryDirectory(prefix="vbench-kit-") as folder:
        state = Path(folder) / "state"
        for step, frame in enumerate(sequence[:steps]):
            first.act(frame, step % 10 == 0)
        first.save_state(state)
        if not state.exists():
            checker.skip("state round-trips", "save_state wrote nothing (no learned state)")
        else:
            with checker.check("state round-trips"):
                second.load_state(state)
                for controller in (first, second):
                    controller.set_training(False)
                for step, frame in enumerate(sequence[:10]):
                    one, two = first.act(frame, step == 0), second.act(frame, step == 0)
                    if one != two:
                        raise checker.fail("state round-trips", f"after loading, step {step} "
                                           f"acts {two} where the saved one acts {one}")
        with checker.check("summary and artifacts"):
            for key, value in first.summary().items():
                if not math.isfinite(float(value)):
                    raise checker.fail("summary and artifacts", f"summary {key!r} = {value}")
            out = Path(folder) / "artifacts"
            out.mkdir()
            for path in first.artifacts(out):
                if not Path(path).is_file():
                    raise checker.fail("summary and artifacts", f"artifact {path} not written")
    return checker.report


def _finite_action(checker: _Checker, action: object, where: str) -> None:
    try:
        value = float(action)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise checker.fail("acts finitely", f"{where}: the action {action!r} is not a "
                           f"number") from None
    if not math.isfinite(value):
        raise checker.fail("acts finitely", f"{where}: the action is {value}")


# --- texture sets ------------------------------------------------------------------------------

def check_texture_set(target: str | ComponentSpec, *,
                      params: Mapping[str, Any] | None = None) -> CheckReport:
    """A non-empty set of square gray float32 textures in [0, 1], large enough for the widest
    window and with contrast, the same each time it is built."""
    checker = _Checker(_resolve("texture_set", target))
    model = _check_params(checker, params)
    context = TextureSetContext(checker.spec.name)
    with checker.check("builds"):
        first = checker.spec.build(model, context)
        second = checker.spec.build(model, context)
        if not isinstance(first, TextureSet):
            raise checker.fail("builds", f"the factory returned {type(first).__name__}")
    with checker.check("textures are usable"):
        if len(first) == 0:
            raise checker.fail("textures are usable", "the set is empty")
        for texture in first.textures:
            pixels = texture.pixels
            what = f"texture '{texture.name}'"
            if not isinstance(pixels, np.ndarray) or pixels.ndim != 2 or \
                    pixels.shape[0] != pixels.shape[1]:
                raise checker.fail("textures are usable", f"{what} is not a square 2-D array "
                                   f"(shape {getattr(pixels, 'shape', None)})")
            _finite_float32(checker, "textures are usable", pixels, pixels.shape, what)
            if pixels.min() < 0.0 or pixels.max() > 1.0:
                raise checker.fail("textures are usable", f"{what} leaves [0, 1]")
            if pixels.shape[0] < WIDEST_WINDOW:
                raise checker.fail("textures are usable", f"{what} is {pixels.shape[0]} px, "
                                   f"smaller than the widest window ({WIDEST_WINDOW} px)")
            if float(pixels.std()) < 1e-3:
                raise checker.fail("textures are usable", f"{what} has no contrast")
    with checker.check("is deterministic"):
        if [t.name for t in first.textures] != [t.name for t in second.textures] or not all(
                np.array_equal(a.pixels, b.pixels)
                for a, b in zip(first.textures, second.textures, strict=True)):
            raise checker.fail("is deterministic", "two builds give different textures")
    return checker.report


# --- executors ------------------------------------------------------------------------------

@dataclass(frozen=True)
class KitJob:
    """A job of the executor check: it doubles its value, or fails."""

    key: str
    value: int
    fails: bool = False


def run_kit_job(job: KitJob, reporter: JobReporter) -> JobOutcome:
    """The ``run_job`` of the executor check (module level: it must pickle)."""
    reporter("kit", 0, 1)
    if job.fails:
        return JobOutcome(job.key, error="RuntimeError: this job fails on purpose")
    reporter("kit", 1, 1)
    return JobOutcome(job.key, result=job.value * 2)


def check_executor(target: str | ComponentSpec, *, params: Mapping[str, Any] | None = None,
                   workers: int = 2) -> CheckReport:
    """Runs every job once, hands back each outcome exactly once (a failed job's error too)
    and relays progress of known jobs."""
    checker = _Checker(_resolve("executor", target))
    model = _check_params(checker, params)
    with checker.check("builds"):
        executor = checker.spec.build(model, ExecutorContext(workers=workers))
        if not isinstance(executor, Executor):
            raise checker.fail("builds", f"the factory returned {type(executor).__name__}")
    jobs = [KitJob(f"job{i}", i, fails=(i == 2)) for i in range(5)]
    outcomes: list[JobOutcome] = []
    progress: list[tuple[str, str, int, int]] = []
    with checker.check("runs every job once"):
        executor.run(jobs, run_kit_job, outcomes.append,
                     lambda *message: progress.append(message))
        keys = sorted(o.key for o in outcomes)
        if keys != sorted(j.key for j in jobs):
            raise checker.fail("runs every job once", f"outcomes for {keys}, expected "
                               f"{sorted(j.key for j in jobs)}")
        for outcome in outcomes:
            job = next(j for j in jobs if j.key == outcome.key)
            if job.fails and outcome.error is None:
                raise checker.fail("runs every job once", f"{job.key} should have failed")
            if not job.fails and outcome.result != job.value * 2:
                raise checker.fail("runs every job once", f"{job.key} gave {outcome.result!r} "
                                   f"({outcome.error}), expected {job.value * 2}")
    with checker.check("relays progress"):
        if executor.in_process and not progress:
            raise checker.fail("relays progress", "no progress reached the caller")
        unknown = {key for key, *_ in progress} - {j.key for j in jobs}
        if unknown:
            raise checker.fail("relays progress", f"progress of unknown jobs {unknown}")
    return checker.report


CHECKS: dict[ComponentKind, Callable[..., CheckReport]] = {
    "backend": check_backend, "perturbation": check_perturbation,
    "controller": check_controller, "texture_set": check_texture_set,
    "executor": check_executor}


def check_component(spec: ComponentSpec, *, params: Mapping[str, Any] | None = None
                    ) -> CheckReport:
    """Run the checks of ``spec``'s kind."""
    return CHECKS[spec.kind](spec, params=params)
