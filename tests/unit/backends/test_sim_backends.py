"""The mujoco and pybullet backends keep the Backend contract as planar does."""

from __future__ import annotations

import math
import sys
from collections.abc import Iterator

import numpy as np
import pytest
from pydantic import ValidationError
from simulators import SIMULATORS, build, simulator_fixture
from support import require

from vbench._host.plugins import Registry
from vbench.api import Backend, Box, ComponentError, Texture, TextureSet
from vbench_headmodel import HeadModel, to_mjcf, to_urdf
from vbench_mujoco import MujocoParams, gl
from vbench_mujoco.backend import import_mujoco
from vbench_pybullet import PybulletParams
from vbench_pybullet.backend import import_pybullet, mip_chain

require("mujoco", "mujoco")
require("pybullet", "pybullet")

# a GL render of a sub-box may round a pixel differently from the whole image's
GL_ROUNDING = 2.0 / 255.0


@pytest.fixture(scope="module", params=SIMULATORS)
def simulator(request: pytest.FixtureRequest, registry: Registry) -> Iterator[Backend]:
    yield from simulator_fixture(request, registry)


def test_render_shape_dtype_and_values(simulator: Backend, natural: TextureSet) -> None:
    simulator.set_stimulus(natural.textures[0], 2.0)
    simulator.set_vergence(simulator.target_vergence_deg())
    for box in (simulator.camera.central_box(128, 128), Box(3, 7, 50, 20),
                Box(-10, -10, 340, 260), simulator.camera.sensor):
        image = simulator.render("left", box)
        assert image.shape == box.shape and image.dtype == np.float32
        assert np.all(np.isfinite(image)) and image.min() >= 0.0 and image.max() <= 1.0
    image = simulator.render("right", Box(-10, -10, 340, 260))
    assert np.all(image[:10, :] == 0.0) and np.all(image[:, :10] == 0.0)
    assert np.all(image[-10:, :] == 0.0) and np.all(image[:, -10:] == 0.0)
    # at 2 m the 1 m plane spans ~128 px: the image corners show the gray background
    assert image[20, 20] == pytest.approx(0.5, abs=1.0 / 255.0)
    assert simulator.render("left", simulator.camera.central_box(64, 64)).std() > 0.01
    assert np.all(simulator.render("left", Box(400, 300, 8, 8)) == 0.0)


def test_a_box_is_the_crop_of_the_full_image(simulator: Backend, natural: TextureSet) -> None:
    simulator.set_stimulus(natural.textures[4], 1.3)
    simulator.set_vergence(simulator.target_vergence_deg() + 0.7)
    for eye in ("left", "right"):
        full = simulator.render(eye, simulator.camera.sensor)
        for box in (Box(3, 7, 50, 20), simulator.camera.central_box(128, 128),
                    simulator.camera.central_box(72, 72), Box(250, 180, 70, 60)):
            crop = simulator.camera.sensor.crop(full, box)
            difference = np.abs(simulator.render(eye, box) - crop)
            assert difference.max() <= GL_ROUNDING + 1e-6, (eye, box)
            assert difference.mean() < 1e-3, (eye, box)


def test_vergence_is_clipped_to_its_range(simulator: Backend) -> None:
    assert simulator.vergence_limits == (0.0, 20.0)
    assert simulator.set_vergence(35.0) == 20.0 and simulator.vergence_deg == 20.0
    assert simulator.set_vergence(-3.0) == 0.0
    assert simulator.set_vergence(4.5) == 4.5


@pytest.mark.parametrize("name", ["mujoco", "pybullet"])
def test_vergence_limits_are_also_the_joints(registry: Registry, name: str) -> None:
    backend = build(registry, name, vergence_min_deg=-10.0, vergence_max_deg=90.0)
    try:
        lo, hi = HeadModel().vergence_limits_deg()
        assert backend.vergence_limits == (max(-10.0, lo), min(90.0, hi))
        assert backend.set_vergence(95.0) == backend.vergence_limits[1]
    finally:
        backend.close()


def test_every_natural_texture_is_shown(simulator: Backend, natural: TextureSet) -> None:
    box = simulator.camera.central_box(32, 32)
    for index, texture in enumerate(natural.textures):
        depth = (0.5, 1.0, 2.0)[index % 3]
        simulator.set_stimulus(texture, depth)
        simulator.set_vergence(simulator.target_vergence_deg())
        image = simulator.render("right", box)
        assert np.all(np.isfinite(image)) and image.std() > 0.005, texture.name
        assert simulator.depth_m == depth


def test_a_texture_of_another_size(simulator: Backend, natural: TextureSet) -> None:
    pixels = natural.textures[2].pixels[:200, :200].copy()
    simulator.set_stimulus(Texture("crop200", pixels), 1.0)
    assert simulator.render("left", simulator.camera.central_box(32, 32)).std() > 0.005
    simulator.set_stimulus(natural.textures[2], 1.0)


def test_bad_stimuli_are_errors(simulator: Backend) -> None:
    with pytest.raises(ComponentError, match="square"):
        simulator.set_stimulus(Texture("x", np.zeros((8, 9), np.float32)), 1.0)
    with pytest.raises(ComponentError, match="depth"):
        simulator.set_stimulus(Texture("y", np.zeros((8, 8), np.float32)), -1.0)


@pytest.mark.parametrize("name", ["mujoco", "pybullet"])
def test_render_before_stimulus_and_after_close_are_errors(registry: Registry,
                                                           name: str) -> None:
    backend = build(registry, name)
    with pytest.raises(ComponentError, match="set_stimulus"):
        backend.render("left", Box(0, 0, 8, 8))
    backend.close()
    backend.close()
    with pytest.raises(ComponentError, match="closed"):
        backend.render("left", Box(0, 0, 8, 8))


@pytest.mark.parametrize("model", [MujocoParams, PybulletParams])
def test_params_are_validated(model: type[MujocoParams] | type[PybulletParams]) -> None:
    assert model().width == 320 and model().focal_px == 257.0 and model().baseline_m == 0.068
    with pytest.raises(ValidationError):
        model(focal_px=-1)
    with pytest.raises(ValidationError, match="vergence_min_deg"):
        model(vergence_min_deg=10, vergence_max_deg=5)
    with pytest.raises(ValidationError):
        model(colour=True)  # type: ignore[call-arg]
    for name, field in model.model_fields.items():
        assert field.description, name


def test_the_registry_lists_both(registry: Registry) -> None:
    assert {"mujoco", "pybullet"} <= set(registry.names("backend"))
    assert registry.get("backend", "mujoco").params is MujocoParams
    assert registry.get("backend", "pybullet").params is PybulletParams


def test_a_missing_simulator_says_what_to_install(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pybullet", None)
    with pytest.raises(ComponentError, match=r"pip install 'vbench\[pybullet\]'"):
        import_pybullet()
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(ComponentError, match=r"pip install 'vbench\[mujoco\]'"):
        import_mujoco(MujocoParams())


def test_a_missing_gl_is_a_clear_error_not_a_crash(monkeypatch: pytest.MonkeyPatch) -> None:
    """The probe runs in a child process: a GL that cannot come up is reported with the
    apt packages to install."""
    assert gl.run_probe("egl", 60.0) is None
    message = gl.run_probe("no-such-platform", 60.0)
    assert message is not None and gl.APT_PACKAGES in message
    # no EGL vendor library (what a missing libegl-mesa0 looks like to libglvnd)
    monkeypatch.setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/egl_vendor.json")
    message = gl.run_probe("egl", 60.0)
    assert message is not None and gl.APT_PACKAGES in message


def test_the_head_model_describes_both_simulators() -> None:
    head = HeadModel()
    urdf, mjcf = to_urdf(head), to_mjcf(head)
    for name in ("eyes_tilt", "l_eye_pan", "r_eye_pan"):
        assert f'name="{name}"' in urdf and f'name="{name}"' in mjcf
    assert head.eye_offset("left") == (-0.034, 0.0, 0.0)
    assert head.fovy_deg == pytest.approx(math.degrees(2 * math.atan(120 / 257)))
    assert head.vergence_limits_deg() == (-100.0, 100.0)
    with pytest.raises(ValueError):
        HeadModel(focal_px=0.0)


def test_the_mip_chain_keeps_the_texture_in_place() -> None:
    ramp = np.tile(np.linspace(0.0, 1.0, 426, dtype=np.float32), (426, 1))
    chain = mip_chain(ramp)
    assert [level.shape[0] for level in chain] == [426, 213, 106, 53, 26, 13]
    for level in chain:
        m = level.shape[0]
        centres = (np.arange(m) + 0.5) / m  # where texel k sits on the square
        np.testing.assert_allclose(level[0], centres * 426 / 425 - 0.5 / 425, atol=2e-3)


@pytest.mark.parametrize("name", ["mujoco", "pybullet"])
def test_the_head_shell_stays_out_of_the_eyes(natural: TextureSet, name: str) -> None:
    """Even a shell right in front of the eyes (MuJoCo: a geom group the eye cameras skip;
    pybullet: loaded without visual shapes) leaves the images as they were."""
    from vbench_mujoco import MujocoBackend
    from vbench_pybullet import PybulletBackend

    factory = MujocoBackend if name == "mujoco" else PybulletBackend
    visor = HeadModel(head_geoms=(((0.0, 0.0, 0.2), (0.3, 0.3, 0.01)),))
    images = []
    for head in (HeadModel(), visor):
        backend = factory(head=head)
        backend.set_stimulus(natural.textures[1], 1.0)
        backend.set_vergence(backend.target_vergence_deg())
        images.append([backend.render(eye, backend.camera.central_box(64, 64))
                       for eye in ("left", "right")])
        backend.close()
    np.testing.assert_array_equal(images[0], images[1])
    with pytest.raises(ComponentError, match="head model"):
        factory(head=HeadModel(focal_px=300.0))


def test_textures_are_told_apart_by_their_pixels_not_their_names(simulator: Backend,
                                                                 natural: TextureSet) -> None:
    box = simulator.camera.central_box(32, 32)
    images = []
    for index in (6, 7):
        simulator.set_stimulus(Texture("same name", natural.textures[index].pixels), 1.0)
        simulator.set_vergence(simulator.target_vergence_deg())
        images.append(simulator.render("left", box))
    assert np.abs(images[0] - images[1]).mean() > 0.01


def test_both_eyes_in_one_pass_match_one_eye_at_a_time(registry: Registry,
                                                        natural: TextureSet) -> None:
    """mujoco renders a left box like the last right one together with the right eye (side
    by side); the images are those of separate renders, and a move in between is seen."""
    backend = build(registry, "mujoco")
    single = build(registry, "mujoco")
    try:
        box = backend.camera.central_box(128, 128)
        for vergence in (3.0, 3.5, 3.5, 9.0):
            for each in (backend, single):
                each.set_stimulus(natural.textures[9], 0.8)
                each.set_vergence(vergence)
            single._pair_box = None  # type: ignore[attr-defined]  # never paired
            for eye in ("left", "right"):
                paired, alone = backend.render(eye, box), single.render(eye, box)
                assert paired.flags.c_contiguous
                assert np.abs(paired - alone).max() <= GL_ROUNDING + 1e-6, (vergence, eye)
            assert backend._pair_box == box  # type: ignore[attr-defined]
        # a right box holding the left one (an insult's source box): cropped from the pair
        source = box.expand(9)
        backend.render("right", source)
        for eye, wanted in (("left", box), ("right", source)):
            assert np.abs(backend.render(eye, wanted) - single.render(eye, wanted)).max() <= (
                GL_ROUNDING + 1e-6), eye
        backend.render("left", box)
        backend.set_vergence(12.0)  # the right image rendered with the left one is stale
        single.set_vergence(12.0)
        assert np.abs(backend.render("right", box) - single.render("right", box)).max() <= (
            GL_ROUNDING + 1e-6)
    finally:
        backend.close()
        single.close()


def test_the_simulators_put_the_eyes_where_planar_does(simulator: Backend, registry: Registry,
                                                        natural: TextureSet) -> None:
    """The kinematic chain loaded from the head model (URDF / MJCF) poses each camera as
    planar's closed form: centre at (-+b/2, 0, 0), turned inward by alpha / 2."""
    planar = build(registry, "planar")
    simulator.set_stimulus(natural.textures[0], 1.0)
    planar.set_stimulus(natural.textures[0], 1.0)
    for vergence in (0.0, 3.7, 12.0, 20.0):
        simulator.set_vergence(vergence)
        planar.set_vergence(vergence)
        for eye in ("left", "right"):
            rotation, centre = simulator.eye_pose(eye)  # type: ignore[attr-defined]
            expected_rotation, expected_centre = planar.eye_pose(eye)  # type: ignore[attr-defined]
            np.testing.assert_allclose(rotation, expected_rotation, atol=1e-6)
            np.testing.assert_allclose(centre, expected_centre, atol=1e-7)


@pytest.mark.parametrize("name", ["mujoco", "pybullet"])
def test_the_tilt_carries_the_pan_axes_in_both_simulators(registry: Registry,
                                                          natural: TextureSet,
                                                          name: str) -> None:
    """The joints' order and axes as each simulator loads them (from the one head model):
    eyes_tilt about x first, then each eye's pan, the optical centres on the tilt axis."""
    backend = build(registry, name)
    head = HeadModel()
    try:
        backend.set_stimulus(natural.textures[0], 1.0)
        for tilt, left, right in ((10.0, 5.0, -3.0), (-30.0, -20.0, 40.0), (14.0, 0.0, 0.0)):
            pans = {"left": left, "right": right}
            for eye in ("left", "right"):
                joint = head.pan_joints[eye].name
                if name == "mujoco":
                    mj, data = backend._mj, backend._data  # type: ignore[attr-defined]
                    data.qpos[backend._qpos["eyes_tilt"]] = math.radians(tilt)  # type: ignore[attr-defined]
                    data.qpos[backend._qpos[joint]] = math.radians(pans[eye])  # type: ignore[attr-defined]
                    mj.mj_kinematics(backend._model, data)  # type: ignore[attr-defined]
                    mj.mj_camlight(backend._model, data)  # type: ignore[attr-defined]
                    backend._posed = True  # type: ignore[attr-defined]
                else:
                    pb, robot = backend._pb, backend._robot  # type: ignore[attr-defined]
                    client, joints = backend._client, backend._joints  # type: ignore[attr-defined]
                    pb.resetJointState(robot, joints["eyes_tilt"], math.radians(tilt),
                                       physicsClientId=client)
                    pb.resetJointState(robot, joints[joint], math.radians(pans[eye]),
                                       physicsClientId=client)
                    backend._views = {"cached": []}  # type: ignore[attr-defined]  # keep joints
                rotation, centre = backend.eye_pose(eye)  # type: ignore[attr-defined]
                expected_rotation, expected_centre = head.eye_pose(eye, tilt, pans[eye])
                np.testing.assert_allclose(rotation, expected_rotation, atol=1e-6)
                np.testing.assert_allclose(centre, expected_centre, atol=1e-7)
    finally:
        backend.close()


def test_each_simulator_says_what_rendered(simulator: Backend) -> None:
    """Software GL must be visible in a run's provenance: MuJoCo names its GL renderer
    (llvmpipe here), pybullet its CPU rasterizer."""
    found = simulator.provenance()
    if "gl_renderer" in found:
        assert found["gl_renderer"] and found["gl_vendor"] and found["gl_version"]
    else:
        assert "TinyRenderer" in found["renderer"]
