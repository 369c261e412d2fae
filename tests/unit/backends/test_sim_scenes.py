"""Scenes on the mujoco and pybullet backends: the gaze ray's first surface is the ground
truth, the images agree with it, the protocol scores it unchanged, bad scenes are errors."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError
from simulators import SIMULATORS, build
from support import measure_shift, require, texture_set_plugin, write_scenario

from vbench._engine.job_run import run_job
from vbench._engine.jobs import digest
from vbench._engine.scenario import load_scenario
from vbench._host.plugins import Registry, load_registry
from vbench.api import Backend, BackendContext, ComponentError, GazeHit, TextureSet
from vbench.scene import Scene
from vbench.testing import ConformanceError, check_backend, component, noise_texture
from vbench_mujoco import MujocoParams
from vbench_pybullet import PybulletBackend, PybulletParams

require("mujoco", "mujoco")
require("pybullet", "pybullet")

BACKGROUND_M = 2.5
SIZES = {"plane": [0.3, 0.25], "box": [0.3, 0.25, 0.2], "sphere": [0.3]}


def scene(kind: str, **moved: Any) -> dict[str, Any]:
    """A noise background at 2.5 m and an object at the stimulus depth, moved per stimulus."""
    item = {"kind": kind, "size_m": SIZES[kind], "anchor": "stimulus",
            "position_m": [0.0, 0.0, 0.0], "jitter_m": [0.25, 0.1, 0.0], **moved}
    return {"objects": [{"kind": "plane", "size_m": [5.0], "position_m": [0, 0, BACKGROUND_M],
                         "texture": "noise:1"}, item]}


def first_hit(model: Scene, placements: tuple[tuple[float, float, float], ...]
              ) -> tuple[str, float, float]:
    """The first surface on the z axis, its depth, and how far the axis passes from the
    object's outline (m; negative: outside), in closed form."""
    hits = [("scene.objects.0", BACKGROUND_M)]
    item, (x, y, z) = model.objects[1], placements[1]
    hx, hy, hz = item.half_extents_m
    if item.kind == "sphere":
        margin = hx - math.hypot(x, y)
        if margin > 0:
            hits.append(("scene.objects.1", z - math.sqrt(hx * hx - x * x - y * y)))
    else:
        margin = min(hx - abs(x), hy - abs(y))
        if margin > 0:
            hits.append(("scene.objects.1", z - hz))
    surface, depth = min(hits, key=lambda hit: hit[1])
    return surface, depth, margin


@pytest.fixture(scope="module", params=[(name, kind) for name in SIMULATORS
                                        for kind in ("plane", "box", "sphere")],
                ids=lambda p: f"{p[0]}-{p[1]}")
def scened(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    name, kind = request.param
    backend = build(registry, name, scene=scene(kind))
    yield backend
    backend.close()


def test_the_gaze_ray_meets_the_object_in_front_and_the_background_otherwise(
        scened: Backend) -> None:
    model = scened.params.scene  # type: ignore[attr-defined]
    texture = noise_texture(256, seed=4)
    seen = {"scene.objects.0": 0, "scene.objects.1": 0}
    for depth in np.linspace(0.55, 2.0, 30):
        scened.set_stimulus(texture, float(depth))
        placements = scened.placements  # type: ignore[attr-defined]
        assert placements == model.placements(float(depth))  # the API's rule, not its own
        surface, expected, margin = first_hit(model, placements)
        if abs(margin) < 2e-3:
            continue  # the ray grazes the outline
        hit = scened.gaze_hit()
        assert hit.surface == surface, (depth, placements[1], hit)
        assert hit.depth_m == pytest.approx(expected, abs=1e-3), (depth, hit)
        assert scened.depth_m == hit.depth_m
        assert scened.target_vergence_deg() == pytest.approx(
            scened.camera.target_vergence_deg(expected), abs=0.01)
        seen[surface] += 1
    assert min(seen.values()) >= 5, seen  # both outcomes, several times


@pytest.mark.parametrize("name", SIMULATORS)
@pytest.mark.parametrize("kind", ["box", "sphere"])
def test_the_images_agree_with_the_ray(registry: Registry, name: str, kind: str,
                                       natural: TextureSet) -> None:
    """At the target the centre of the fixated surface shows no disparity; 1 deg off it
    shows the disparity 1 deg makes, of opposite signs: the surface is drawn where the
    ray found it. At 2.8 m the object stands behind the background, which is fixated."""
    backend = build(registry, name, scene=scene(kind, jitter_m=[0.0, 0.0, 0.0]))
    window = backend.camera.central_box(96, 96)
    try:
        for depth, surface in ((0.7, "scene.objects.1"), (1.4, "scene.objects.1"),
                               (2.8, "scene.objects.0")):
            backend.set_stimulus(natural.textures[3], depth)
            assert backend.gaze_hit().surface == surface
            target = backend.target_vergence_deg()
            shifts = {}
            for offset in (0.0, -1.0, 1.0):
                backend.set_vergence(target + offset)
                shifts[offset], peak = measure_shift(backend.render("left", window),
                                                     backend.render("right", window), size=24)
                assert peak > 0.8, (depth, offset, peak)
            assert abs(shifts[0.0]) < 0.3, (depth, shifts)
            one_degree = backend.camera.focal_px * math.radians(1.0)  # ~4.5 px
            for offset in (-1.0, 1.0):
                assert abs(abs(shifts[offset]) - one_degree) < 0.6, (depth, shifts)
            assert shifts[-1.0] * shifts[1.0] < 0
    finally:
        backend.close()


def test_both_simulators_draw_the_same_scene(registry: Registry, natural: TextureSet) -> None:
    """Mujoco's and pybullet's left windows of one scene match (position within 0.75 px)."""
    backends = [build(registry, name, scene=scene("box")) for name in SIMULATORS]
    try:
        for depth in (0.8, 1.1, 1.7):
            images = []
            for backend in backends:
                backend.set_stimulus(natural.textures[5], depth)
                backend.set_vergence(backend.target_vergence_deg())
                images.append(backend.render("left", backend.camera.central_box(128, 128)))
            assert backends[0].gaze_hit().surface == backends[1].gaze_hit().surface
            assert backends[0].depth_m == pytest.approx(backends[1].depth_m, abs=1e-3)
            for axis in (0, 1):
                shift, peak = measure_shift(images[0], images[1], size=64, axis=axis)
                assert abs(shift) < 0.75 and peak > 0.8, (depth, axis, shift, peak)
    finally:
        for backend in backends:
            backend.close()


def test_the_correlation_baseline_is_scored_on_a_scene(registry: Registry,
                                                       tmp_path: Path) -> None:
    """The protocol unchanged, the ground truth the ray's: the correlation baseline's greedy
    test error on the scene is small, and the random policy's is not."""
    path = write_scenario(tmp_path, """
        [scenario]
        name = "scene-test"
        seed = 7

        [backend]
        name = "mujoco"

        [[backend.params.scene.objects]]
        kind = "plane"
        size_m = [8.0]
        position_m = [0.0, 0.0, 3.0]
        texture = "natural[0]"

        [[backend.params.scene.objects]]
        kind = "box"
        size_m = [0.3]
        anchor = "stimulus"
        position_m = [0.0, 0.0, 0.0]
        jitter_m = [0.2, 0.1, 0.0]

        [protocol.train]
        enabled = false

        [protocol.test]
        iterations = 400
        texture_period = 10

        [[controllers]]
        name = "correlation"

        [[controllers]]
        name = "random"
        """)
    jobs = load_scenario(path, registry).jobs()
    medians = {job.controller.name: run_job(job, registry=registry).metrics["test_median"]
               for job in jobs}
    assert medians["correlation"] <= 0.1, medians
    assert medians["random"] > 1.0, medians


@pytest.mark.parametrize("name", SIMULATORS)
def test_the_conformance_kit_passes_with_a_scene(name: str) -> None:
    report = check_backend(name)
    assert {"scene: the gaze ray's first surface", "scene: deterministic",
            "scene: bad objects refused at validation, naming the key"} <= set(report.passed)


class Blind(PybulletBackend):
    """A backend that takes a scene but reports the stimulus plane's depth regardless."""

    def gaze_hit(self) -> GazeHit:
        return GazeHit(self._depth, "stimulus")

    @property
    def depth_m(self) -> float:
        return self._depth

    @classmethod
    def make(cls, params: PybulletParams, context: BackendContext | None = None) -> Blind:
        return cls(params)


def test_the_kit_fails_a_backend_blind_to_its_scene() -> None:
    with pytest.raises(ConformanceError, match="gaze ray's first surface"):
        check_backend(component("backend", "blind", Blind.make, PybulletParams))


def test_planar_refuses_a_scene_naming_the_key(registry: Registry) -> None:
    spec = registry.get("backend", "planar")
    with pytest.raises(ComponentError, match=r"backend\.params\.scene: planar renders one"):
        spec.parse({"scene": scene("box")}, "backend.params")
    assert spec.validate({}).model_dump(mode="json")["scene"] is None


@pytest.mark.parametrize("model", [MujocoParams, PybulletParams])
def test_a_scene_is_in_the_key_only_when_there_is_one(model: type[MujocoParams]) -> None:
    """In a version-1 key only (the clean form of version 2 always names it)."""
    plain = model().model_dump(mode="json")
    assert plain["scene"] is None
    scened = model.model_validate({"scene": scene("box")})
    assert digest(scened.model_dump(mode="json")) != digest(plain)
    assert model.model_validate(scened.model_dump(mode="json")) == scened


BAD_SCENES: dict[str, tuple[dict[str, Any], str]] = {
    "behind the eyes": ({"anchor": "head", "position_m": [0.0, 0.0, -1.0]},
                        r"backend\.params\.scene\.objects\.1\.position_m: .*behind the eyes"),
    "out of view": ({"anchor": "head", "position_m": [6.0, 0.0, 1.0], "jitter_m": [0, 0, 0]},
                    r"backend\.params\.scene: objects\.1 .*outside both eyes' view"),
    "above the view": ({"anchor": "head", "position_m": [0.0, -3.0, 1.0],
                        "jitter_m": [0, 0, 0]}, r"objects\.1 .*outside both eyes' view"),
    "an unknown texture": ({"texture": "marble"},
                           r"backend\.params\.scene\.objects\.1\.texture: unknown texture "
                           r"'marble'"),
    "a bad gray": ({"texture": "gray:2"}, r"objects\.1\.texture: .*gray level"),
    "a box of two sizes": ({"size_m": [0.1, 0.2]},
                           r"objects\.1\.size_m: a box takes 1 or 3"),
    "a speck": ({"size_m": [0.001]}, r"objects\.1\.size_m: sizes are 0\.01 to 1000 m"),
}


@pytest.mark.parametrize("name", SIMULATORS)
@pytest.mark.parametrize("case", sorted(BAD_SCENES))
def test_a_bad_scene_is_a_validation_error_naming_the_key(registry: Registry, name: str,
                                                          case: str) -> None:
    change, message = BAD_SCENES[case]
    with pytest.raises(ComponentError, match=message):
        registry.get("backend", name).parse({"scene": scene("box", **change)}, "backend.params")


def test_a_scene_without_a_surface_on_the_gaze_is_refused() -> None:
    with pytest.raises(ValidationError, match="no surface meets the cyclopean gaze ray"):
        Scene.model_validate({"objects": [scene("box")["objects"][1]]})


@pytest.mark.parametrize("name", SIMULATORS)
def test_a_scene_loads_its_texture_sets_from_the_registry_of_its_job(name: str) -> None:
    """Through the backend's context: a set registered in-process serves the scene (and an
    index beyond it is an error naming the key); the contract checks names no registry."""
    extra = load_registry([texture_set_plugin("test-stripes", "stripes", count=2)])
    build(extra, name, scene=scene("box", texture="stripes[1]")).close()
    with pytest.raises(ComponentError, match=r"scene\.objects\.1\.texture: texture set "
                                             r"'stripes' has 2 textures, no \[2\]"):
        build(extra, name, scene=scene("box", texture="stripes[2]"))
    with pytest.raises(ComponentError, match=r"scene\.objects\.1\.texture: unknown texture "
                                             r"set 'stripe'; did you mean 'stripes'\?"):
        build(extra, name, scene=scene("box", texture="stripe[0]"))
    unwired = bare_builder(extra, name)
    with pytest.raises(ComponentError, match=r"scene\.objects\.1\.texture: texture set "
                                             r"'stripes' cannot be loaded here"):
        unwired(scene=scene("box", texture="stripes[0]"))


def bare_builder(registry: Registry, name: str) -> Any:
    """Builds backend ``name`` with a context that carries no texture sets."""
    spec = registry.get("backend", name)

    def build_bare(**params: Any) -> Backend:
        seed = np.random.SeedSequence(0)
        backend: Backend = spec.factory(spec.validate(params),
                                        BackendContext(np.random.default_rng(seed), seed))
        return backend

    return build_bare


@pytest.mark.parametrize("name", SIMULATORS)
def test_bad_placements_and_textures_fail_at_build_or_stimulus(registry: Registry,
                                                               name: str) -> None:
    """What only the stimulus or the texture set can tell: clear errors, no crash."""
    with pytest.raises(ComponentError, match=r"scene\.objects\.1\.texture: texture set "
                                             r"'natural' has 24 textures, no \[99\]"):
        build(registry, name, scene=scene("box", texture="natural[99]"))
    # anchored to the stimulus 0.4 m nearer than it: at 0.3 m it is behind the eyes
    backend = build(registry, name, scene=scene("box", position_m=[0.0, 0.0, -0.4]))
    try:
        backend.set_stimulus(noise_texture(128), 1.0)
        with pytest.raises(ComponentError, match=r"scene\.objects\.1 .*behind the eyes"):
            backend.set_stimulus(noise_texture(128), 0.3)
    finally:
        backend.close()


def test_the_window_s_surfaces_are_those_its_lines_of_sight_meet(registry: Registry) -> None:
    """mujoco: a box near enough fills a 96 px window; farther, its front face covers what
    its outline projects to (0.3 x 0.25 m at 1.2 m: 64 x 53 px), the background the rest.
    pybullet cannot trace a scene's lines of sight yet, and says so."""
    texture = noise_texture(256, seed=4)
    backend = build(registry, "mujoco", scene=scene("box", jitter_m=[0.0, 0.0, 0.0]))
    try:
        window = backend.camera.central_box(96, 96)
        backend.set_stimulus(texture, 0.7)
        backend.set_vergence(backend.target_vergence_deg())
        assert backend.surface_shares("left", window) == {"scene.objects.1": 1.0}
        backend.set_stimulus(texture, 1.3)
        backend.set_vergence(backend.target_vergence_deg())
        shares = backend.surface_shares("left", window, step=1)
        f = backend.camera.focal_px
        assert shares["scene.objects.1"] == pytest.approx(
            (f * 0.3 / 1.2) * (f * 0.25 / 1.2) / 96 ** 2, abs=0.03)
        assert set(shares) == {"scene.objects.0", "scene.objects.1"}
        assert sum(shares.values()) == pytest.approx(1.0)
    finally:
        backend.close()
    other = build(registry, "pybullet", scene=scene("box"))
    try:
        other.set_stimulus(texture, 1.0)
        with pytest.raises(ComponentError, match="pybullet: cannot trace"):
            other.surface_shares("left", window)
    finally:
        other.close()
