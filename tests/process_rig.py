"""Processes of the middleware tests (icub, ros2): started in groups, logged, all stopped.

Each process runs where a ``Place`` says (``argv`` wraps its command line: inside a
network namespace for YARP, as it is on loopback for ROS 2), in a process group of its
own, dies with pytest, and takes Ctrl-C (support's helper). What the sims print
(``started NAME pid N: ...``, then ``ready``) is read by :func:`start_sim`.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import queue
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from support import catch_sigint

PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


def die_with_parent() -> None:
    """In the child before exec: SIGKILL if pytest dies; Ctrl-C taken (support's helper)."""
    _libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    catch_sigint()


class Place(Protocol):
    def argv(self, argv: Sequence[str]) -> list[str]: ...


class Loopback:
    """This machine's own network (ROS 2 confines itself: localhost discovery, a domain id)."""

    def argv(self, argv: Sequence[str]) -> list[str]:
        return list(argv)


def stop(process: subprocess.Popen[bytes] | subprocess.Popen[str],
         timeout: float = 5.0) -> None:
    """SIGTERM the process's group, SIGKILL it after ``timeout``; reap the process."""
    for sig, wait in ((signal.SIGTERM, timeout), (signal.SIGKILL, timeout)):
        if process.poll() is not None:
            break
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, sig)
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(wait)
    # whatever the group still holds (children of a process that died first)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)


class Processes:
    """Processes started in the namespace, each in a group of its own; all stopped at close."""

    def __init__(self, netns: Place, env: dict[str, str], logs: Path) -> None:
        self.netns, self.env, self.logs = netns, env, logs
        self.started: list[subprocess.Popen[str]] = []

    def start(self, name: str, argv: Sequence[str], *,
              stdout_pipe: bool = False) -> subprocess.Popen[str]:
        """Start ``argv`` in the namespace; stderr (and stdout unless piped) go to a log."""
        self.logs.mkdir(parents=True, exist_ok=True)
        log = open(self.logs / f"{name}.log", "w")  # noqa: SIM115 - closed with the child
        try:
            process = subprocess.Popen(
                self.netns.argv(argv), env=self.env, text=True, start_new_session=True,
                stdin=subprocess.DEVNULL, stderr=log, preexec_fn=die_with_parent,
                stdout=subprocess.PIPE if stdout_pipe else log)
        finally:
            log.close()
        self.started.append(process)
        return process

    def log(self, name: str) -> str:
        path = self.logs / f"{name}.log"
        return path.read_text(errors="replace") if path.is_file() else ""

    def close(self) -> None:
        while self.started:
            process = self.started.pop()
            stop(process)
            if process.stdout is not None:
                process.stdout.close()


@dataclass
class Sim:
    """A running ``vbench icub sim``: its process, the pids of its parts, what it printed."""

    process: subprocess.Popen[str]
    pids: dict[str, int] = field(default_factory=dict)
    output: list[str] = field(default_factory=list)


def start_sim(processes: Processes, *args: str, timeout_s: float = 90.0,
              command: Sequence[str] = ("icub", "sim"), name: str = "sim") -> Sim:
    """Start ``vbench COMMAND ARGS`` (a sim) and wait for its ``ready`` line."""
    process = processes.start(name, [sys.executable, "-m", "vbench", *command, *args],
                              stdout_pipe=True)
    lines: queue.Queue[str | None] = queue.Queue()

    def pump() -> None:
        assert process.stdout is not None
        for line in process.stdout:
            lines.put(line.rstrip("\n"))
        lines.put(None)

    threading.Thread(target=pump, daemon=True).start()
    sim = Sim(process)
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            line = lines.get(timeout=max(deadline - time.monotonic(), 0.01))
        except queue.Empty:
            line = None
        if line is None:
            raise AssertionError(f"the sim printed no 'ready' (exit code {process.poll()}); "
                                 f"stdout {sim.output}; stderr:\n{processes.log(name)}")
        sim.output.append(line)
        started = re.match(r"started (\S+) pid (\d+):", line)
        if started:
            sim.pids[started.group(1)] = int(started.group(2))
        if line == "ready":
            return sim


def vbench(*args: str) -> list[str]:
    """The argv of ``vbench ARGS`` (this interpreter's)."""
    return [sys.executable, "-m", "vbench", *args]


def wait_for(ready: Callable[[], bool], what: str, timeout_s: float,
             process: subprocess.Popen[str] | None = None,
             log: Callable[[], str] = str) -> None:
    """Poll ``ready``; AssertionError naming ``what`` on time-out or if ``process`` ends."""
    deadline = time.monotonic() + timeout_s
    while not ready():
        if process is not None and process.poll() is not None:
            raise AssertionError(f"the process ended (code {process.returncode}) before "
                                 f"{what}; its log:\n{log()}")
        if time.monotonic() > deadline:
            raise AssertionError(f"no {what} after {timeout_s:.0f} s; the log:\n{log()}")
        time.sleep(0.05)


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie does not)."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False
