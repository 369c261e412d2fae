"""The ``icub`` backend against the simulated iCub: motion, images, safety, watchdog."""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
from icub_rig import Sim
from support import images_follow_the_vergence, random_texture

from vbench.api import ComponentError, Texture
from vbench.testing import check_backend
from vbench.testing.checks import component
from vbench_icub.backend import IcubBackend
from vbench_icub.head import Head
from vbench_icub.params import IcubParams

TEXTURE = Texture("noise", random_texture(256, seed=3))
OWN_TIMEOUT_S = 1.5  # the watchdog of the tests that kill or stop a part of the sim


@pytest.fixture
def backend(shared_sim: Sim, in_network: Any) -> Iterator[IcubBackend]:
    """A backend on the shared sim (/icubSim)."""
    icub = IcubBackend(IcubParams(speed_deg_s=100.0, timeout_s=5.0))
    try:
        yield icub
    finally:
        icub.close()


@pytest.fixture
def own_backend(sim: Sim, in_network: Any) -> Iterator[IcubBackend]:
    """A backend on this test's own sim (/icubOwn), whose parts the test may kill."""
    icub = IcubBackend(IcubParams(robot="/icubOwn", stimulus_port="/vbench/own/stimulus:i",
                                  speed_deg_s=100.0, timeout_s=OWN_TIMEOUT_S))
    try:
        yield icub
    finally:
        icub.close()


def test_the_backend_moves_the_vergence_and_reads_it_back(backend: IcubBackend) -> None:
    backend.set_stimulus(TEXTURE, 0.8)
    assert backend.depth_m == pytest.approx(0.8)
    for wanted in (3.0, 7.5, 7.0):
        started = time.monotonic()
        reached = backend.set_vergence(wanted)
        assert reached == pytest.approx(wanted, abs=1e-6)
        assert backend.vergence_deg == reached
        left = backend.render("left", backend.camera.sensor)
        right = backend.render("right", backend.camera.central_box(64, 48))
        assert left.shape == (240, 320) and right.shape == (48, 64)
        assert left.dtype == np.float32 and float(left.std()) > 0.0
        assert time.monotonic() - started < 2.0


def test_a_settle_time_instead_of_motion_done(shared_sim: Sim, in_network: Any) -> None:
    icub = IcubBackend(IcubParams(wait="settle", settle_s=0.3, speed_deg_s=100.0,
                                  timeout_s=5.0))
    try:
        icub.set_stimulus(TEXTURE, 1.0)
        icub.set_vergence(5.0)
        started = time.monotonic()
        assert icub.set_vergence(6.0) == pytest.approx(6.0)  # 10 ms of motion, 0.3 s wait
        assert time.monotonic() - started >= 0.3
    finally:
        icub.close()


def test_the_images_follow_the_vergence(backend: IcubBackend) -> None:
    images_follow_the_vergence(backend, TEXTURE)


def test_the_backend_passes_the_conformance_kit(shared_sim: Sim, in_network: Any) -> None:
    spec = component("backend", "icub", IcubBackend.create, IcubParams)
    report = check_backend(spec, params={"speed_deg_s": 100.0, "timeout_s": 5.0})
    assert len(report.passed) >= 5, report


def test_a_command_of_1e6_deg_is_clipped(shared_sim: Sim, in_network: Any) -> None:
    icub = IcubBackend(IcubParams(speed_deg_s=100.0, max_step_deg=30.0, timeout_s=5.0))
    try:
        icub.set_stimulus(TEXTURE, 1.0)
        assert icub.vergence_limits == (0.0, 20.0)  # the robot's (0, 90) and vbench's (0, 20)
        assert icub.set_vergence(1e6) == pytest.approx(20.0)
        assert icub.set_vergence(-1e6) == pytest.approx(0.0)
        assert icub.set_vergence(float("nan")) == pytest.approx(0.0)
    finally:
        icub.close()
    stepped = IcubBackend(IcubParams(speed_deg_s=100.0, max_step_deg=3.0, timeout_s=5.0))
    try:
        stepped.set_vergence(0.0)
        assert stepped.set_vergence(1e6) == pytest.approx(3.0)
    finally:
        stepped.close()
    head = Head(in_network, "/icubSim/head", "/test/clip/head")  # out of vbench's range
    try:
        head.move(5, 40.0)
        head.wait_motion_done(5, 5.0)
    finally:
        head.close()
    far = IcubBackend(IcubParams(speed_deg_s=100.0, max_step_deg=3.0, timeout_s=5.0))
    try:
        assert far.vergence_deg == pytest.approx(40.0)
        assert far.set_vergence(39.0) == pytest.approx(20.0)  # the limits win over the step
    finally:
        far.close()


def test_a_killed_head_stops_the_run_naming_its_port(sim: Sim, own_backend: IcubBackend) -> None:
    own_backend.set_stimulus(TEXTURE, 1.0)
    own_backend.set_vergence(4.0)
    os.kill(sim.pids["head"], signal.SIGKILL)
    time.sleep(0.2)
    with pytest.raises(ComponentError, match="/icubOwn/head"):
        own_backend.set_vergence(6.0)
    with pytest.raises(ComponentError, match="no further motion"):
        own_backend.set_vergence(5.0)


def test_a_hung_head_is_given_up_after_the_timeout(sim: Sim, own_backend: IcubBackend) -> None:
    own_backend.set_stimulus(TEXTURE, 1.0)
    own_backend.set_vergence(4.0)
    os.kill(sim.pids["head"], signal.SIGSTOP)
    try:
        started = time.monotonic()
        with pytest.raises(ComponentError, match="head /icubOwn/head: does not answer"):
            own_backend.set_vergence(6.0)
        assert time.monotonic() - started < 3 * OWN_TIMEOUT_S
        with pytest.raises(ComponentError, match="no further motion"):
            own_backend.set_vergence(5.0)
    finally:
        os.kill(sim.pids["head"], signal.SIGCONT)


def test_a_hung_camera_process_stops_the_run(sim: Sim, own_backend: IcubBackend) -> None:
    own_backend.set_stimulus(TEXTURE, 1.0)
    own_backend.set_vergence(4.0)
    os.kill(sim.pids["cameras"], signal.SIGSTOP)
    try:
        with pytest.raises(ComponentError, match="camera /icubOwn/cam/left is silent"):
            own_backend.set_vergence(6.0)
    finally:
        os.kill(sim.pids["cameras"], signal.SIGCONT)


def test_a_hung_stimulus_port_is_given_up(sim: Sim, own_backend: IcubBackend) -> None:
    os.kill(sim.pids["cameras"], signal.SIGSTOP)
    try:
        started = time.monotonic()
        with pytest.raises(ComponentError, match="stimulus port /vbench/own/stimulus:i"):
            own_backend.set_stimulus(TEXTURE, 1.0)
        assert time.monotonic() - started < 3 * OWN_TIMEOUT_S
    finally:
        os.kill(sim.pids["cameras"], signal.SIGCONT)


def test_a_killed_camera_process_stops_the_run_naming_its_ports(
        sim: Sim, own_backend: IcubBackend) -> None:
    own_backend.set_stimulus(TEXTURE, 1.0)
    own_backend.set_vergence(4.0)
    os.kill(sim.pids["cameras"], signal.SIGKILL)
    time.sleep(0.2)
    with pytest.raises(ComponentError, match="/icubOwn/cam/left") as error:
        own_backend.set_vergence(6.0)
    assert "/icubOwn/cam/right" in str(error.value)
    with pytest.raises(ComponentError, match="no further motion"):
        own_backend.render("left", own_backend.camera.sensor)


def test_no_robot_is_a_clear_error(yarp_network: Any, in_network: Any) -> None:
    with pytest.raises(ComponentError, match="/nobot/head"):
        IcubBackend(IcubParams(robot="/nobot", timeout_s=0.5))


def test_close_closes_every_port(shared_sim: Sim, in_network: Any) -> None:
    yarp = in_network
    icub = IcubBackend(IcubParams(timeout_s=5.0))
    icub.set_stimulus(TEXTURE, 1.0)
    ports = [f"{icub.local_prefix}/{name}" for name in
             ("head/rpc:o", "head/stateExt:i", "cam/left:i", "cam/right:i", "stimulus:o")]
    assert all(yarp.Network.exists(port, True) for port in ports)
    icub.close()
    icub.close()  # twice is fine
    assert not any(yarp.Network.exists(port, True) for port in ports)
