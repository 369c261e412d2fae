"""Fixtures of the iCub tests: a private YARP network in a network namespace, the sim.

Needs vbench's YARP build (`vbench icub install-yarp`, which CI runs first) and root
(for ``unshare -n``). Nothing is skipped: a missing build fails with the command to run.
"""

from __future__ import annotations

import contextlib
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from icub_rig import NetNamespace, Processes, Sim, YarpNetwork, start_sim

from vbench_icub import yarp_env

SERVER_PORT = 10000
SIM_ARGS = ("--fps", "100", "--speed", "100")


@pytest.fixture(scope="session")
def yarp_prefix() -> Path:
    prefix = yarp_env.find_prefix()
    if prefix is None:
        pytest.fail(f"vbench's YARP is not built (no finished build in {yarp_env.prefix_path()})"
                    f": run `vbench icub install-yarp` first", pytrace=False)
    return prefix


# module, not session: the name server and the sim go away with the iCub tests instead of
# rendering at 100 frames/s through the rest of the suite
@pytest.fixture(scope="module")
def yarp_network(yarp_prefix: Path, tmp_path_factory: pytest.TempPathFactory
                 ) -> Iterator[YarpNetwork]:
    root = tmp_path_factory.mktemp("yarp")
    env = yarp_env.subprocess_env(prefix=yarp_prefix)
    env["YARP_CONFIG_HOME"] = str(root / "config")
    subprocess.run([yarp_env.executable("yarp", yarp_prefix), "conf", "127.0.0.1",
                    str(SERVER_PORT)], env=env, check=True, capture_output=True)
    netns = NetNamespace()
    processes = Processes(netns, env, root / "logs")
    try:
        processes.start("yarpserver", [yarp_env.executable("yarpserver", yarp_prefix), "--ip",
                                       "127.0.0.1", "--socket", str(SERVER_PORT)])
        network = YarpNetwork(netns, env, root / "logs")
        deadline = time.monotonic() + 30
        while subprocess.run(netns.argv([yarp_env.executable("yarp", yarp_prefix), "detect"]),
                             env=env, capture_output=True).returncode != 0:
            if time.monotonic() > deadline:
                pytest.fail(f"yarpserver did not come up:\n{processes.log('yarpserver')}")
            time.sleep(0.1)
        yield network
    finally:
        processes.close()
        netns.close()


@pytest.fixture
def in_network(yarp_network: YarpNetwork, monkeypatch: pytest.MonkeyPatch) -> Iterator[Any]:
    """This test's thread inside the namespace, with the private YARP config; the bindings."""
    monkeypatch.setenv("YARP_CONFIG_HOME", yarp_network.env["YARP_CONFIG_HOME"])
    with yarp_network.netns.entered():
        yarp = yarp_env.import_yarp()
        yarp.Network.init()
        try:
            yield yarp
        finally:
            yarp.Network.fini()


@pytest.fixture(scope="module")
def shared_sim(yarp_network: YarpNetwork, tmp_path_factory: pytest.TempPathFactory
               ) -> Iterator[Sim]:
    """A simulated iCub (/icubSim) for the tests that leave it running as they found it."""
    processes = Processes(yarp_network.netns, yarp_network.env,
                          tmp_path_factory.mktemp("shared-sim-logs"))
    try:
        yield start_sim(processes, *SIM_ARGS)
    finally:
        with contextlib.suppress(Exception):
            processes.close()


@pytest.fixture
def sim(yarp_network: YarpNetwork, tmp_path: Path) -> Iterator[Sim]:
    """A simulated iCub of this test's own (to kill or stop parts of), stopped afterwards.

    It runs as /icubSim too: the shared one, if started, must not run meanwhile.
    """
    processes = Processes(yarp_network.netns, yarp_network.env, tmp_path / "sim-logs")
    try:
        yield start_sim(processes, "--robot", "/icubOwn", "--stimulus-port",
                        "/vbench/own/stimulus:i", *SIM_ARGS)
    finally:
        with contextlib.suppress(Exception):
            processes.close()
