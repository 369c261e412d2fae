"""A real Ray cluster on 127.0.0.1 for the tests: nodes started with ``ray start --block``.

Each node is a ``ray start --block`` process in a session of its own, with its Ray
processes below it; stopping a node kills exactly that tree, by id (``ray stop`` would
stop every Ray on the machine).
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping
from pathlib import Path

LAUNCHER = Path(__file__).with_name("loopback_ray.py")
TASK_TITLE = "ray::run_job_task"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        tree.setdefault(int(fields[1]), []).append(int(entry.name))
    return tree


def descendants(pid: int) -> list[int]:
    tree, found, todo = _children(), [], [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def title(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode().strip()
    except OSError:
        return ""


class Node:
    """One node of the cluster: its ``ray start --block`` process and what it started."""

    def __init__(self, args: list[str], log: Path, env: Mapping[str, str]) -> None:
        self.log = log
        with log.open("wb") as out:
            self.process = subprocess.Popen(
                [sys.executable, str(LAUNCHER), "start", "--block", *args], stdout=out,
                stderr=subprocess.STDOUT, env=dict(env), start_new_session=True)
        self.seen: set[int] = set()

    def wait_started(self, timeout_s: float = 90.0) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if "Ray runtime started" in self.log.read_text(errors="replace"):
                return
            if self.process.poll() is not None:
                break
            time.sleep(0.2)
        raise RuntimeError(f"ray start did not start:\n{self.log.read_text(errors='replace')}")

    def tree(self) -> list[int]:
        """Its processes now (remembered, so that a kill finds the ones orphaned since)."""
        self.seen.update(descendants(self.process.pid))
        return sorted(self.seen)

    def task_processes(self) -> list[int]:
        return [pid for pid in self.tree() if title(pid).startswith(TASK_TITLE)]

    def kill(self) -> None:
        """SIGKILL the node: its ``ray start`` process and every process below it."""
        for pid in [self.process.pid, *self.tree()]:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, signal.SIGKILL)
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.process.wait(timeout=10)


class Cluster:
    """A head (GCS on ``port``) and the nodes that joined it, all on 127.0.0.1."""

    def __init__(self, folder: Path, env: Mapping[str, str]) -> None:
        self.folder, self.env = folder, {**env, "RAY_USAGE_STATS_ENABLED": "0"}
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.nodes: list[Node] = []

    def start_head(self, cpus: int) -> Node:
        node = Node(["--head", "--node-ip-address", "127.0.0.1", "--port", str(self.port),
                     "--num-cpus", str(cpus), "--include-dashboard", "false"],
                    self.folder / f"head-{self.port}.log", self.env)
        self.nodes.append(node)
        node.wait_started()
        return node

    def add_node(self, cpus: int) -> Node:
        node = Node(["--address", self.address, "--num-cpus", str(cpus)],
                    self.folder / f"node{len(self.nodes)}-{self.port}.log", self.env)
        self.nodes.append(node)
        node.wait_started()
        return node

    def task_processes(self) -> list[int]:
        return [pid for node in self.nodes for pid in node.task_processes()]

    def stop(self) -> None:
        for node in reversed(self.nodes):
            node.kill()


def cluster(folder: Path, env: Mapping[str, str], head_cpus: int = 1,
            node_cpus: tuple[int, ...] = (1,)) -> Iterator[Cluster]:
    """A fixture body: the cluster up, then torn down whatever happened."""
    made = Cluster(folder, env)
    try:
        made.start_head(head_cpus)
        for cpus in node_cpus:
            made.add_node(cpus)
        yield made
    finally:
        made.stop()
