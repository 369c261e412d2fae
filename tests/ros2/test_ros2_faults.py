"""Faults on real DDS: the sim killed mid-run, the images stopped while the joint states go
on, the joint states gone stale, Ctrl-C while the eyes move.

Each is a clear error (or a stop) naming the topic, no traceback, no further motion, and
what finished before is kept. The ``vbench run`` tests run two jobs and strike during the
second: the first must stay finished. (A wrong encoding and a second sim on the same
domain: test_ros2_backend.py and test_ros2_sim.py.)
"""

from __future__ import annotations

import math
import os
import signal
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rclpy", reason="needs the [ros2] extra: pip install 'vbench[ros2]'")

from process_rig import vbench, wait_for
from ros2_rig import HeadSim, Watcher, processes
from support import random_texture, runs_by_status, write_scenario

from vbench.api import ComponentError, Texture
from vbench_ros2.backend import Ros2Backend
from vbench_ros2.params import Ros2Params

TEXTURE = Texture("noise", random_texture(256, seed=4))
TIMEOUT_S = 1.5


def _scenario(name: str, sim: HeadSim, iterations: int = 40, seeds: int = 2, extra: str = "",
              controller: str = 'name = "correlation"', speed_deg_s: float = 100.0) -> str:
    return f"""
[scenario]
name = "{name}"
seeds = {seeds}
seed = 7

[backend]
name = "ros2"
params = {{ domain_id = {sim.domain_id}, localhost_only = true, speed_deg_s = {speed_deg_s}, \
timeout_s = {TIMEOUT_S} }}

[protocol.train]
enabled = false

[protocol.test]
iterations = {iterations}

[[controllers]]
{controller}
{extra}
"""


def _wait_for_second_job(watcher: Watcher, run: Any, log: Any) -> None:
    """Until the run's second backend (its node ``vbench_ros2_PID_1``) commands the eyes."""
    wait_for(lambda: f"vbench_ros2_{run.pid}_1" in watcher.node.get_node_names(),
             "the second job's node", 90, run, log)
    sent = len(watcher.commands)
    wait_for(lambda: len(watcher.commands) > sent + 5, "the second job's commands", 30, run,
             log)


def test_the_sim_killed_mid_run_fails_the_job_naming_the_topic(sim: HeadSim,
                                                               tmp_path: Path) -> None:
    # 300 test iterations a job (several seconds): the second job's node must still be
    # there once discovery shows it (with 40, a run on a busy machine ended first)
    scenario = write_scenario(tmp_path, _scenario("ros2_killed", sim, iterations=300))
    db = tmp_path / "r.db"
    started = processes(tmp_path / "logs")
    watcher = Watcher(sim.domain_id)
    try:
        run = started.start("run", vbench("run", str(scenario), "--db", str(db),
                                          "--no-progress"))
        _wait_for_second_job(watcher, run, lambda: started.log("run"))
        os.killpg(sim.sim.process.pid, signal.SIGKILL)  # the sim and its nodes
        struck = time.monotonic()
        assert run.wait(60) == 1, started.log("run")
        print(f"the run stopped {time.monotonic() - struck:.1f} s after the sim died")
        log = started.log("run")
        assert "Traceback" not in log, log
        assert "joint states /joint_states" in log or "camera /stereo/" in log, log
        runs = runs_by_status(db, "ros2_killed")
        assert len(runs["finished"]) == 1 and len(runs["failed"]) == 1
        (failed,) = runs["failed"]
        assert failed.error is not None and "no further motion" in failed.error
        assert "/joint_states" in failed.error or "/stereo/" in failed.error
    finally:
        watcher.close()
        started.close()


def test_images_that_stop_while_the_joint_states_go_on_are_named(sim: HeadSim) -> None:
    ros2 = Ros2Backend(Ros2Params(**sim.params(timeout_s=TIMEOUT_S)))
    watcher = Watcher(sim.domain_id)
    try:
        ros2.set_stimulus(TEXTURE, 1.0)
        ros2.set_vergence(4.0)
        os.kill(sim.sim.pids["cameras"], signal.SIGKILL)
        time.sleep(0.2)
        with pytest.raises(ComponentError) as error:
            ros2.set_vergence(6.0)
        message = str(error.value)
        assert "camera /stereo/left/image_raw is silent or stale" in message
        assert "camera /stereo/right/image_raw is silent or stale" in message
        assert "/joint_states" not in message and "no further motion" in message
        held = watcher.vergence()
        assert held == pytest.approx(6.0, abs=1e-6)  # the motion was done; the images not
        with pytest.raises(ComponentError, match="no further motion"):
            ros2.set_vergence(9.0)
        time.sleep(0.3)
        assert watcher.vergence() == pytest.approx(held, abs=1e-9)
    finally:
        watcher.close()
        ros2.close()


def test_stale_joint_states_are_named_and_nothing_moves_after(sim: HeadSim) -> None:
    ros2 = Ros2Backend(Ros2Params(**sim.params(timeout_s=TIMEOUT_S)))
    controller = sim.sim.pids["controller"]
    try:
        ros2.set_stimulus(TEXTURE, 1.0)
        ros2.set_vergence(4.0)
        os.kill(controller, signal.SIGSTOP)
        try:
            started = time.monotonic()
            with pytest.raises(ComponentError) as error:
                ros2.set_vergence(6.0)
            assert "joint states /joint_states are stale" in str(error.value)
            assert time.monotonic() - started < 3 * TIMEOUT_S
            with pytest.raises(ComponentError, match="no further motion"):
                ros2.set_stimulus(TEXTURE, 0.7)
        finally:
            os.kill(controller, signal.SIGCONT)
    finally:
        ros2.close()


#: The slow condition's eye speed (deg/s) in the Ctrl-C test.
SLOW_DEG_S = 0.5


def test_ctrl_c_holds_the_eyes_and_keeps_the_finished_job(sim: HeadSim, tmp_path: Path) -> None:
    """SIGINT to `vbench run` while the eyes move slowly (0.5 deg/s, the random controller
    stepping 3 deg): the eyes are held where they are (the last command is where they
    stopped, short of the target), exit 130, the first job stays finished."""
    conditions = f"""
[[conditions]]
id = "fast"

[[conditions]]
id = "slow"
backend = {{ params = {{ speed_deg_s = {SLOW_DEG_S} }} }}
"""
    scenario = write_scenario(tmp_path, _scenario(
        "ros2_ctrl_c", sim, iterations=20, seeds=1, extra=conditions,
        controller='name = "random"\nparams = { actions_deg = [-3.0, 3.0] }'))
    db = tmp_path / "r.db"
    started = processes(tmp_path / "logs")
    watcher = Watcher(sim.domain_id)
    try:
        run = started.start("run", vbench("run", str(scenario), "--db", str(db),
                                          "--no-progress"))
        _wait_for_second_job(watcher, run, lambda: started.log("run"))
        first = len(watcher.commands)

        def moving_slowly() -> bool:  # the slow ramp: many small commands, 1 deg along
            with watcher.lock:
                sent = watcher.commands[first:]
            return len(sent) > 100 and abs(sent[-1][0] - sent[0][0]) > 0.5
        wait_for(moving_slowly, "a slow motion under way", 60, run, lambda: started.log("run"))
        before = watcher.vergence()
        os.kill(run.pid, signal.SIGINT)
        assert run.wait(30) == 130, started.log("run")
        time.sleep(0.3)
        stopped = watcher.vergence()
        with watcher.lock:
            last = watcher.commands[-1]
        time.sleep(0.5)
        assert watcher.vergence() == pytest.approx(stopped, abs=1e-9)  # it stays
        assert last[1] - last[0] == pytest.approx(stopped, abs=0.01)  # held where it was
        assert abs(stopped - before) < 0.2  # stopped at once: 0.5 deg/s
        print(f"held at {stopped:.3f} deg, {abs(stopped - before):.3f} deg after the SIGINT")
        log = started.log("run")
        assert "Traceback" not in log and "interrupted" in log, log
        runs = runs_by_status(db, "ros2_ctrl_c")
        assert [run.condition for run in runs["finished"]] == ["fast"]
        assert not math.isnan(stopped)
    finally:
        watcher.close()
        started.close()
