"""The ``ros2`` backend against the simulated head: motion, images, limits, speed, modes."""

from __future__ import annotations

import math
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from ros2_rig import HeadSim, Watcher, processes, start_head
from support import images_follow_the_vergence, random_texture

from vbench.api import ComponentError, Texture
from vbench.testing import check_backend
from vbench.testing.checks import component
from vbench_ros2.backend import Ros2Backend
from vbench_ros2.params import Ros2Params

TEXTURE = Texture("noise", random_texture(256, seed=3))


@pytest.fixture
def backend(shared_sim: HeadSim) -> Iterator[Ros2Backend]:
    ros2 = Ros2Backend(Ros2Params(**shared_sim.params(timeout_s=5.0)))
    try:
        yield ros2
    finally:
        ros2.close()


def test_the_backend_moves_the_eyes_and_reads_them_back(backend: Ros2Backend,
                                                         shared_sim: HeadSim) -> None:
    watcher = Watcher(shared_sim.domain_id)
    try:
        backend.set_stimulus(TEXTURE, 0.8)
        assert backend.depth_m == pytest.approx(0.8)
        for wanted in (3.0, 7.5, 7.0):
            reached = backend.set_vergence(wanted)
            assert reached == pytest.approx(wanted, abs=1e-6)
            assert backend.vergence_deg == reached
            left = backend.render("left", backend.camera.sensor)
            right = backend.render("right", backend.camera.central_box(64, 48))
            assert left.shape == (240, 320) and right.shape == (48, 64)
            assert left.dtype == np.float32 and float(left.std()) > 0.0
        time.sleep(0.1)
        assert watcher.vergence() == pytest.approx(7.0, abs=1e-6)
        with watcher.lock:  # the split: each eye half of it, version 0
            assert watcher.joints["left_eye_pan_joint"] == pytest.approx(-3.5, abs=1e-6)
            assert watcher.joints["right_eye_pan_joint"] == pytest.approx(3.5, abs=1e-6)
    finally:
        watcher.close()


def test_the_images_follow_the_vergence(backend: Ros2Backend) -> None:
    images_follow_the_vergence(backend, TEXTURE)


def test_the_backend_passes_the_conformance_kit(shared_sim: HeadSim) -> None:
    spec = component("backend", "ros2", Ros2Backend.create, Ros2Params)
    report = check_backend(spec, params=shared_sim.params(timeout_s=5.0))
    assert len(report.passed) >= 5, report


def test_commands_are_clipped_and_the_speed_capped(shared_sim: HeadSim) -> None:
    """1e6 deg ends at vbench's 20; each forward command moves an eye at most speed / rate
    (40 deg/s at 100 commands/s: 0.4 deg)."""
    watcher = Watcher(shared_sim.domain_id)
    ros2 = Ros2Backend(Ros2Params(**shared_sim.params(max_step_deg=30.0, speed_deg_s=40.0,
                                                      command_rate_hz=100.0)))
    try:
        ros2.set_stimulus(TEXTURE, 1.0)
        assert ros2.vergence_limits == (0.0, 20.0)  # the joints' (-60, 60) and vbench's
        assert ros2.set_vergence(1e6) == pytest.approx(20.0)
        assert ros2.set_vergence(-1e6) == pytest.approx(0.0)
        assert ros2.set_vergence(float("nan")) == pytest.approx(0.0)
        time.sleep(0.1)
        with watcher.lock:
            commands = np.array(watcher.commands)
        steps = np.abs(np.diff(commands, axis=0)).max(axis=1)
        assert [-10.0, 10.0] in commands.tolist()  # 20 deg: each eye turned in by 10
        assert len(commands) >= 10.0 / 0.4  # back to 0 from there: 0.4 deg a command at most
        assert float(steps.max()) <= 40.0 / 100.0 + 1e-9
    finally:
        ros2.close()
        watcher.close()
    stepped = Ros2Backend(Ros2Params(**shared_sim.params(max_step_deg=3.0)))
    try:
        assert stepped.set_vergence(1e6) == pytest.approx(3.0)
    finally:
        stepped.close()


def test_the_trajectory_controller_mode(shared_sim: HeadSim) -> None:
    topic = "/eye_trajectory_controller/joint_trajectory"
    watcher = Watcher(shared_sim.domain_id, topic)
    ros2 = Ros2Backend(Ros2Params(**shared_sim.params(command="trajectory",
                                                      speed_deg_s=50.0)))
    try:
        ros2.set_stimulus(TEXTURE, 1.0)
        ros2.set_vergence(2.0)
        assert ros2.set_vergence(12.0) == pytest.approx(12.0, abs=1e-6)
        time.sleep(0.1)
        with watcher.lock:
            last = watcher.trajectories[-1]
        assert list(last.joint_names) == ["left_eye_pan_joint", "right_eye_pan_joint"]
        (point,) = last.points
        assert [math.degrees(v) for v in point.positions] == pytest.approx([-6.0, 6.0])
        duration = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9
        assert duration == pytest.approx(5.0 / 50.0, abs=1e-6)  # 5 deg an eye at 50 deg/s
    finally:
        ros2.close()
        watcher.close()


def test_a_second_process_on_the_same_head_is_refused(backend: Ros2Backend,
                                                      shared_sim: HeadSim) -> None:
    """As a second worker of `vbench run --jobs 2` would be: one process drives a head."""
    code = ("from vbench_ros2.backend import Ros2Backend\n"
            "from vbench_ros2.params import Ros2Params\n"
            f"Ros2Backend(Ros2Params(**{shared_sim.params()!r}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode != 0
    assert "another vbench process drives the head of /eye_position_controller/commands" \
        in result.stderr and "--jobs 1" in result.stderr, result.stderr
    assert backend.set_vergence(2.0) == pytest.approx(2.0, abs=1e-6)  # the first goes on


def test_no_head_on_the_domain_is_a_clear_error(shared_sim: HeadSim) -> None:
    with pytest.raises(ComponentError) as error:
        Ros2Backend(Ros2Params(**shared_sim.params(left_image_topic="/nohead/left",
                                                   discovery_timeout_s=3.0)))
    assert "no publisher on /nohead/left" in str(error.value)
    assert "/stereo/right/image_raw" not in str(error.value)


def test_a_wrong_encoding_is_refused_naming_it(tmp_path: Path) -> None:
    started = processes(tmp_path / "logs")
    try:
        head = start_head(started, "--encoding", "rgba8")
        ros2 = Ros2Backend(Ros2Params(**head.params()))
        try:
            ros2.set_stimulus(TEXTURE, 1.0)
            with pytest.raises(ComponentError) as error:
                ros2.set_vergence(4.0)
            message = str(error.value)
            assert "camera /stereo/left/image_raw sends images encoded 'rgba8'" in message
            assert "mono8, rgb8, bgr8" in message and "no further motion" in message
        finally:
            ros2.close()
    finally:
        started.close()
