"""The ros2 plugin's pieces without a sim: image encodings, the eye split, params, the lock."""

from __future__ import annotations

import array
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from pydantic import ValidationError

from vbench.api import ComponentError
from vbench_ros2 import ros_env
from vbench_ros2.exclusive import HeadLock
from vbench_ros2.eyes import EyeSplit
from vbench_ros2.images import gray_message, to_gray_frame
from vbench_ros2.params import Ros2Params

GRAY = np.random.default_rng(0).random((24, 32)).astype(np.float32)


@pytest.mark.parametrize("encoding", ["mono8", "rgb8", "bgr8"])
def test_each_read_encoding_gives_the_same_gray_image(encoding: str) -> None:
    ros = ros_env.load()
    message = gray_message(ros, GRAY, encoding, 12.5, "cam")
    assert ros_env.stamp_seconds(message.header.stamp) == pytest.approx(12.5)
    gray = to_gray_frame(message, "/cam", 32, 24)
    assert gray.dtype == np.float32
    assert np.abs(gray - GRAY).max() <= 1.0 / 255  # 8-bit levels (and the gray weights)


def test_bgr8_is_read_as_blue_green_red() -> None:
    ros = ros_env.load()
    pixels = np.zeros((2, 2, 3), dtype=np.uint8)
    pixels[..., 0] = 255  # blue, in bgr8
    rgb, bgr = ros.Image(), ros.Image()
    for message, encoding in ((rgb, "rgb8"), (bgr, "bgr8")):
        message.height, message.width, message.step = 2, 2, 6
        message.encoding = encoding
        message.data = array.array("B", pixels.tobytes())
    assert not np.allclose(to_gray_frame(rgb, "/c", 2, 2), to_gray_frame(bgr, "/c", 2, 2))


def test_a_padded_row_step_is_honoured() -> None:
    ros = ros_env.load()
    message = ros.Image()
    message.height, message.width, message.step, message.encoding = 2, 3, 8, "mono8"
    message.data = array.array("B", [10, 20, 30, 0, 0, 0, 0, 0, 40, 50, 60, 0, 0, 0, 0, 0])
    gray = to_gray_frame(message, "/c", 3, 2)
    assert np.allclose(gray * 255, [[10, 20, 30], [40, 50, 60]], atol=1e-3)


@pytest.mark.parametrize("encoding", ["rgba8", "16UC1", "yuv422"])
def test_another_encoding_is_refused_naming_it_and_the_topic(encoding: str) -> None:
    message = ros_env.load().Image()
    message.height, message.width, message.encoding = 24, 32, encoding
    with pytest.raises(ComponentError, match=f"camera /head/left sends images encoded "
                                             f"'{encoding}'; the ros2 backend reads mono8"):
        to_gray_frame(message, "/head/left", 32, 24)


def test_a_wrong_size_or_short_buffer_is_refused() -> None:
    ros = ros_env.load()
    message = gray_message(ros, GRAY, "mono8", 0.0, "cam")
    with pytest.raises(ComponentError, match="sends 32x24 images, expected 320x240"):
        to_gray_frame(message, "/c", 320, 240)
    message.data = array.array("B", bytes(100))
    with pytest.raises(ComponentError, match="too short"):
        to_gray_frame(message, "/c", 32, 24)


def test_the_vergence_is_split_onto_the_eyes_and_back() -> None:
    split = EyeSplit()
    assert split.pans(6.0) == (-3.0, 3.0)  # REP 103: converging turns the left eye right
    assert split.vergence(-3.0, 3.0) == 6.0
    turned = EyeSplit(pan_sign=-1, version_deg=2.0)
    left, right = turned.pans(6.0)
    assert (left, right) == (1.0, -5.0) and turned.vergence(left, right) == pytest.approx(6.0)
    assert EyeSplit(version_deg=10.0).vergence_range(-30.0, 30.0) == (-40.0, 40.0)


def test_params_are_checked() -> None:
    with pytest.raises(ValidationError, match="depth_m is the fixed scene's depth"):
        Ros2Params(stimulus="fixed")
    with pytest.raises(ValidationError, match="must hold left_eye_joint"):
        Ros2Params(controller_joints=["neck", "left_eye_pan_joint"])
    with pytest.raises(ValidationError, match="less than or equal to 232"):
        Ros2Params(domain_id=300)
    params = Ros2Params(command="trajectory", controller_joints=[
        "neck", "left_eye_pan_joint", "right_eye_pan_joint"])
    assert params.topic_of_commands() == "/eye_trajectory_controller/joint_trajectory"
    assert params.joints() == ["neck", "left_eye_pan_joint", "right_eye_pan_joint"]


def test_a_bad_ros_domain_id_variable_is_named(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "lots")
    with pytest.raises(ComponentError, match="ROS_DOMAIN_ID='lots'"):
        ros_env.resolve_domain(None)
    monkeypatch.setenv("ROS_DOMAIN_ID", "7")
    assert ros_env.resolve_domain(None) == 7 and ros_env.resolve_domain(3) == 3


def test_the_head_lock_is_shared_in_a_process_and_refused_to_another() -> None:
    first, second = HeadLock(231, "/unit/commands"), HeadLock(231, "/unit/commands")
    code = ("from vbench_ros2.exclusive import HeadLock\n"
            "HeadLock(231, '/unit/commands')")
    try:
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                timeout=60)
        assert result.returncode != 0 and "run the robot with --jobs 1" in result.stderr
        first.release()
        result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                timeout=60)
        assert result.returncode != 0  # the second still holds it
    finally:
        first.release()
        second.release()
    assert subprocess.run([sys.executable, "-c", code], timeout=60).returncode == 0
