"""`vbench ros2 sim`: real ROS 2 nodes, `ready` once up, gone with its process group; a
second sim on the same domain is refused, not mixed in."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from process_rig import alive, start_sim
from ros2_rig import HeadSim, Watcher, processes

from vbench_ros2.backend import Ros2Backend
from vbench_ros2.params import Ros2Params
from vbench_ros2.sim import JOINT_STATES, LEFT_TOPIC, RIGHT_TOPIC


def test_the_sim_publishes_the_head_and_stops_with_its_process_group(sim: HeadSim) -> None:
    assert sim.sim.output[-1] == "ready"
    assert set(sim.sim.pids) == {"controller", "cameras"}
    watcher = Watcher(sim.domain_id)
    try:
        node = watcher.node
        deadline = time.monotonic() + 10
        while watcher.vergence() != watcher.vergence() and time.monotonic() < deadline:
            time.sleep(0.05)  # nan until the first joint state
        assert watcher.vergence() == pytest.approx(0.0)
        expected = {"/stereo/left/image_raw", "/joint_states", "/eye_position_controller/commands",
                    "/eye_trajectory_controller/joint_trajectory"}
        names = dict(node.get_topic_names_and_types())
        while not expected <= set(names) and time.monotonic() < deadline + 10:
            time.sleep(0.1)  # the cameras' node may be discovered after the controller's
            names = dict(node.get_topic_names_and_types())
        assert names["/stereo/left/image_raw"] == ["sensor_msgs/msg/Image"]
        assert names["/joint_states"] == ["sensor_msgs/msg/JointState"]
        assert names["/eye_position_controller/commands"] == ["std_msgs/msg/Float64MultiArray"]
        assert names["/eye_trajectory_controller/joint_trajectory"] == [
            "trajectory_msgs/msg/JointTrajectory"]
    finally:
        watcher.close()
    os.killpg(sim.sim.process.pid, signal.SIGTERM)
    assert sim.sim.process.wait(20) == 0
    time.sleep(0.5)
    for name, pid in sim.sim.pids.items():
        assert not alive(pid), f"{name} (pid {pid}) outlived the sim"


def test_a_second_sim_on_the_same_domain_is_refused_and_the_first_serves_on(
        sim: HeadSim, tmp_path: Path) -> None:
    started = processes(tmp_path / "second")
    try:
        with pytest.raises(AssertionError, match="no 'ready'"):
            start_sim(started, "--domain-id", str(sim.domain_id), command=("ros2", "sim"),
                      name="second")
        second = started.started[0]
        assert second.wait(20) == 1
        log = started.log("second")
        assert f"another head already runs on ROS domain {sim.domain_id}" in log, log
        # the topics found taken so far are named: which come first is discovery's order
        assert any(f"{topic} (1 publisher)" in log
                   for topic in (JOINT_STATES, LEFT_TOPIC, RIGHT_TOPIC)), log
        assert "Traceback" not in log
    finally:
        started.close()
    backend = Ros2Backend(Ros2Params(**sim.params()))
    try:
        assert backend.set_vergence(3.0) == pytest.approx(3.0, abs=1e-6)
    finally:
        backend.close()
