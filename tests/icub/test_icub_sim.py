"""``vbench icub sim`` on a real YARP network: ports, joints, limits, stimulus port."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any

from icub_rig import NetNamespace, Processes, Sim, start_sim

from vbench_icub import yarp_env
from vbench_icub.head import Head

ICUB_AXES = ["neck_pitch", "neck_roll", "neck_yaw", "eyes_tilt", "eyes_vers", "eyes_verg"]


def test_the_sim_starts_prints_ready_and_serves_the_head_and_cameras(
        shared_sim: Sim, in_network: Any) -> None:
    yarp = in_network
    assert "ready" in shared_sim.output and {"head", "cameras"} <= set(shared_sim.pids)
    for port in ("/icubSim/head/rpc:i", "/icubSim/head/state:o", "/icubSim/cam/left",
                 "/icubSim/cam/right", "/vbench/stimulus:i"):
        assert yarp.Network.exists(port, True), port
    head = Head(yarp, "/icubSim/head", "/test/sim/head")
    try:
        assert head.axes == 6
        assert [head.axis_name(j) for j in range(6)] == ICUB_AXES
        assert head.limits(5) == (0.0, 90.0) and head.limits(4) == (-50.0, 52.0)
        assert head.speed_limit(5) > 0
    finally:
        head.close()
    client = yarp.RpcClient()
    client.open("/test/sim/stimulus:o")
    try:
        assert yarp.Network.connect("/test/sim/stimulus:o", "/vbench/stimulus:i")
        request, reply = yarp.Bottle(), yarp.Bottle()
        request.addString("status")
        assert client.write(request, reply)
        assert reply.toString() == "none" or reply.get(0).asString() == "shown"
        request.clear()
        request.addString("dance")
        assert client.write(request, reply) and reply.get(0).asString() == "fail"
    finally:
        client.close()


def test_the_sim_stops_its_parts_on_sigterm(sim: Sim) -> None:
    sim.process.send_signal(signal.SIGTERM)
    assert sim.process.wait(15) == 0
    for name, pid in sim.pids.items():
        assert not _alive(pid), f"{name} (pid {pid}) outlived the sim"


def test_with_no_name_server_the_sim_configures_and_starts_one(
        yarp_prefix: Path, tmp_path: Path) -> None:
    """In a namespace of its own, with an empty YARP configuration; Ctrl-C stops it all."""
    netns = NetNamespace()
    env = yarp_env.subprocess_env(prefix=yarp_prefix)
    env["YARP_CONFIG_HOME"] = str(tmp_path / "config")
    processes = Processes(netns, env, tmp_path / "logs")
    try:
        sim = start_sim(processes, "--server-port", "10123")
        assert "yarpserver" in sim.pids
        assert "127.0.0.1 10123" in (tmp_path / "config" / "yarp.conf").read_text()
        sim.process.send_signal(signal.SIGINT)
        assert sim.process.wait(15) == 0
        for pid in sim.pids.values():
            assert not _alive(pid)
    finally:
        processes.close()
        netns.close()


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split()[2] != "Z"  # a zombie is gone too
    except FileNotFoundError:
        return False
