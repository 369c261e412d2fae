"""Faults against the real servers: frames from one eye only, the name server gone, Ctrl-C.

Each is a clear error (or a stop), no traceback, no further motion, and what finished
before is kept. The ``vbench run`` tests run two jobs and strike during the second: the
first must stay finished.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import pytest
from icub_rig import NetNamespace, Processes, Sim, YarpNetwork, alive, start_sim, vbench, wait_for
from support import random_texture, runs_by_status, write_scenario

from vbench.api import ComponentError, Texture
from vbench_icub import yarp_env
from vbench_icub.backend import IcubBackend
from vbench_icub.head import Head
from vbench_icub.params import IcubParams

TEXTURE = Texture("noise", random_texture(256, seed=4))
TIMEOUT_S = 1.5
OWN = 'robot = "/icubOwn", stimulus_port = "/vbench/own/stimulus:i"'


def _scenario(name: str, backend: str, iterations: int = 40, seeds: int = 2,
              extra: str = "", controller: str = 'name = "correlation"') -> str:
    return f"""
[scenario]
name = "{name}"
seeds = {seeds}
seed = 7

[backend]
name = "icub"
params = {{ {backend} }}

[protocol.train]
enabled = false

[protocol.test]
iterations = {iterations}

[[controllers]]
{controller}
{extra}
"""


def _clean(log: str) -> None:
    assert "Traceback" not in log, log


# --- frames from one eye only ------------------------------------------------------------

def test_a_camera_that_drops_out_is_named_and_nothing_moves_after(
        sim: Sim, in_network: Any) -> None:
    """The right camera's stream stops reaching the backend (its connection drops, as when
    that eye's feeder stops); the left one goes on."""
    yarp = in_network
    icub = IcubBackend(IcubParams(robot="/icubOwn", stimulus_port="/vbench/own/stimulus:i",
                                  speed_deg_s=100.0, timeout_s=TIMEOUT_S))
    watcher = Head(yarp, "/icubOwn/head", "/test/eyes/head")
    try:
        icub.set_stimulus(TEXTURE, 1.0)
        icub.set_vergence(4.0)
        assert yarp.Network.disconnect("/icubOwn/cam/right", f"{icub.local_prefix}/cam/right:i")
        with pytest.raises(ComponentError) as error:
            icub.set_vergence(6.0)
        message = str(error.value)
        assert "camera /icubOwn/cam/right is disconnected" in message
        assert "/icubOwn/cam/left" not in message and "no further motion" in message
        target = watcher.target(5)
        with pytest.raises(ComponentError, match="no further motion"):
            icub.set_vergence(9.0)
        with pytest.raises(ComponentError, match="no further motion"):
            icub.set_stimulus(TEXTURE, 0.7)
        time.sleep(0.3)
        assert watcher.target(5) == pytest.approx(target)
        assert watcher.encoder(5)[0] == pytest.approx(target)
    finally:
        watcher.close()
        icub.close()


def test_a_camera_that_never_publishes_is_named(shared_sim: Sim, in_network: Any) -> None:
    """Only the left camera publishes: the right port is up, connected, and silent."""
    yarp = in_network
    mute = yarp.BufferedPortImageRgb()
    assert mute.open("/test/mute/right")
    try:
        icub = IcubBackend(IcubParams(right_port="/test/mute/right", speed_deg_s=100.0,
                                      timeout_s=TIMEOUT_S))
        try:
            icub.set_stimulus(TEXTURE, 1.0)
            with pytest.raises(ComponentError) as error:
                icub.set_vergence(5.0)
            message = str(error.value)
            assert "camera /test/mute/right is silent or stale (never sent a frame)" in message
            assert "/icubSim/cam/left" not in message
        finally:
            icub.close()
    finally:
        mute.close()


def test_one_eye_lost_during_a_run_fails_that_job_alone(
        sim: Sim, yarp_network: YarpNetwork, in_network: Any, tmp_path: Path) -> None:
    yarp = in_network
    scenario = write_scenario(tmp_path, _scenario(
        "icub_one_eye", f'{OWN}, local_prefix = "/vbench/eyefault", speed_deg_s = 100.0, '
        f"timeout_s = {TIMEOUT_S}"))
    db = tmp_path / "r.db"
    processes = Processes(yarp_network.netns, yarp_network.env, tmp_path / "logs")
    try:
        run = processes.start("run", vbench("run", str(scenario), "--db", str(db),
                                            "--no-progress"))
        second = f"/vbench/eyefault/{run.pid}-1/cam/right:i"  # the second job's backend
        wait_for(lambda: bool(yarp.Network.exists(second, True)), f"port {second}", 90,
                 run, lambda: processes.log("run"))
        time.sleep(0.3)
        assert yarp.Network.disconnect("/icubOwn/cam/right", second)
        assert run.wait(60) == 1
        log = processes.log("run")
        _clean(log)
        assert "camera /icubOwn/cam/right is disconnected" in log
        runs = runs_by_status(db, "icub_one_eye")
        assert len(runs["finished"]) == 1 and len(runs["failed"]) == 1
        (failed,) = runs["failed"]
        assert failed.error is not None and "/icubOwn/cam/right" in failed.error
        assert "no further motion" in failed.error
    finally:
        processes.close()


# --- the name server gone ----------------------------------------------------------------

def test_the_name_server_gone_mid_run_stops_the_run_cleanly(
        yarp_prefix: Path, tmp_path: Path) -> None:
    """A YARP network of its own (its name server started by the sim), killed mid-run."""
    netns = NetNamespace()
    env = yarp_env.subprocess_env(prefix=yarp_prefix)
    env["YARP_CONFIG_HOME"] = str(tmp_path / "config")
    processes = Processes(netns, env, tmp_path / "logs")
    pids: dict[str, int] = {}
    try:
        sim = start_sim(processes, "--server-port", "10131", "--fps", "100", "--speed", "100")
        pids = dict(sim.pids)
        scenario = write_scenario(tmp_path, _scenario(
            "icub_no_server", 'local_prefix = "/vbench/noserver", speed_deg_s = 100.0, '
            f"timeout_s = {TIMEOUT_S}, name_server_check_s = 0.0"))
        db = tmp_path / "r.db"
        run = processes.start("run", vbench("run", str(scenario), "--db", str(db),
                                            "--no-progress"))
        second = f"/vbench/noserver/{run.pid}-1/head/rpc:o"

        def exists(port: str) -> bool:
            return subprocess.run(netns.argv([yarp_env.executable("yarp", yarp_prefix),
                                              "exists", port]), env=env,
                                  capture_output=True).returncode == 0

        wait_for(lambda: exists(second), f"port {second}", 90, run,
                 lambda: processes.log("run"))
        time.sleep(0.3)
        os.kill(sim.pids["yarpserver"], signal.SIGKILL)
        started = time.monotonic()
        assert run.wait(60) == 1, processes.log("run")
        log = processes.log("run")
        print(f"the run stopped {time.monotonic() - started:.1f} s after the name server died")
        _clean(log)
        assert "the YARP name server does not answer any more" in log
        runs = runs_by_status(db, "icub_no_server")
        assert len(runs["finished"]) == 1 and len(runs["failed"]) == 1
        (failed,) = runs["failed"]
        assert failed.error is not None and "name server" in failed.error
        sim.process.send_signal(signal.SIGINT)
        sim.process.wait(20)
    finally:
        processes.close()
        netns.close()
    for name, pid in pids.items():
        assert not alive(pid), f"{name} (pid {pid}) outlived the test"


# --- Ctrl-C ---------------------------------------------------------------------------------

#: The slow condition's eye speed (deg/s) in the Ctrl-C test.
SLOW_DEG_S = 0.5


def test_ctrl_c_stops_the_motion_and_keeps_the_finished_job(
        sim: Sim, yarp_network: YarpNetwork, in_network: Any, tmp_path: Path) -> None:
    """SIGINT to `vbench run` while the eyes move slowly (0.5 deg/s): the joint stops where
    it is (its target becomes where it stopped, short of the one commanded), exit 130, the
    first job stays finished. The controller moves 3 deg every step, so every step of the
    slow job spends 3 s with more than 1.5 deg to go (the correlation baseline's first
    step alone did)."""
    yarp = in_network
    conditions = f"""
[[conditions]]
id = "fast"

[[conditions]]
id = "slow"
backend = {{ params = {{ speed_deg_s = {SLOW_DEG_S} }} }}
"""
    scenario = write_scenario(tmp_path, _scenario(
        "icub_ctrl_c", f'{OWN}, local_prefix = "/vbench/ctrlc", speed_deg_s = 100.0, '
        "timeout_s = 5.0", iterations=20, seeds=1, extra=conditions,
        controller='name = "random"\nparams = { actions_deg = [-3.0, 3.0] }'))
    db = tmp_path / "r.db"
    processes = Processes(yarp_network.netns, yarp_network.env, tmp_path / "logs")
    watcher = Head(yarp, "/icubOwn/head", "/test/ctrlc/head")
    try:
        run = processes.start("run", vbench("run", str(scenario), "--db", str(db),
                                            "--no-progress"))
        second = f"/vbench/ctrlc/{run.pid}-1/head/rpc:o"
        wait_for(lambda: bool(yarp.Network.exists(second, True)), f"port {second}", 90,
                 run, lambda: processes.log("run"))

        def far_from_target() -> bool:
            return abs(watcher.target(5) - watcher.encoder(5)[0]) > 1.5

        wait_for(far_from_target, "slow motion with 1.5 deg to go", 60, run,
                 lambda: processes.log("run"))
        target, moving = watcher.target(5), watcher.encoder(5)[0]
        os.kill(run.pid, signal.SIGINT)
        assert run.wait(30) == 130, processes.log("run")
        stopped = watcher.encoder(5)[0]
        time.sleep(0.5)
        assert watcher.encoder(5)[0] == pytest.approx(stopped, abs=1e-9)  # it stays
        assert watcher.target(5) == pytest.approx(stopped, abs=1e-6)  # stopped, no new target
        assert abs(target - stopped) > 0.5, (target, stopped)  # short of where it went
        print(f"stopped {abs(stopped - moving):.3f} deg after the SIGINT (at {SLOW_DEG_S} "
              f"deg/s: {abs(stopped - moving) / SLOW_DEG_S * 1000:.0f} ms), "
              f"{abs(target - stopped):.2f} deg "
              f"short of the target")
        log = processes.log("run")
        _clean(log)
        assert "interrupted" in log
        runs = runs_by_status(db, "icub_ctrl_c")
        assert [run.condition for run in runs["finished"]] == ["fast"]
    finally:
        watcher.close()
        processes.close()
