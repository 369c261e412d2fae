"""The test rig of the iCub plugin: one network namespace with only ``lo`` up.

yarpserver always opens a multicast fallback (224.2.1.1): everything YARP runs in a
namespace of its own, held by a sleeping process. Subprocesses enter it with
``nsenter``; the pytest process enters it (its calling thread, with ``setns``) around
each test and leaves afterwards. Every process started here is killed at teardown.
The fixtures are in conftest.py; what tests import lives here (a module named
``conftest`` would shadow tests/conftest.py).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import subprocess
import threading
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from process_rig import Processes, Sim, alive, die_with_parent, start_sim, stop, vbench, wait_for

__all__ = ["NetNamespace", "Processes", "Sim", "YarpNetwork", "alive", "setns", "start_sim",
           "stop", "vbench", "wait_for"]

CLONE_NEWNET = 0x40000000
_libc = ctypes.CDLL(None, use_errno=True)


def setns(fd: int) -> None:
    """Move the calling thread into the network namespace of ``fd``."""
    if _libc.setns(fd, CLONE_NEWNET) != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, f"setns: {os.strerror(errno)}")


class NetNamespace:
    """A network namespace with only loopback up, held by ``unshare -n sleep``."""

    def __init__(self) -> None:
        own = os.readlink("/proc/self/ns/net")
        self.holder = subprocess.Popen(["unshare", "-n", "sleep", "infinity"],
                                       start_new_session=True, preexec_fn=die_with_parent)
        try:
            deadline = time.monotonic() + 10.0
            while os.readlink(f"/proc/{self.holder.pid}/ns/net") == own:
                if self.holder.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("unshare -n did not make a network namespace "
                                       "(the rig needs root)")
                time.sleep(0.005)
            subprocess.run(self.argv(["ip", "link", "set", "lo", "up"]), check=True)
            self._fd = os.open(f"/proc/{self.holder.pid}/ns/net", os.O_RDONLY)
        except BaseException:
            self.close()
            raise
        self._home = os.open("/proc/self/ns/net", os.O_RDONLY)

    def argv(self, argv: Sequence[str]) -> list[str]:
        """``argv`` run inside the namespace."""
        return ["nsenter", "-t", str(self.holder.pid), "-n", "--", *argv]

    @contextlib.contextmanager
    def entered(self) -> Iterator[None]:
        """The calling thread inside the namespace for the duration."""
        if threading.current_thread() is not threading.main_thread():
            raise RuntimeError("enter the namespace from the main thread")
        setns(self._fd)
        try:
            yield
        finally:
            setns(self._home)

    def close(self) -> None:
        for fd in ("_fd", "_home"):
            if hasattr(self, fd):
                os.close(getattr(self, fd))
                delattr(self, fd)
        stop(self.holder)


@dataclass
class YarpNetwork:
    """A name server on 127.0.0.1 inside ``netns``; ``env`` is the clients' environment."""

    netns: NetNamespace
    env: dict[str, str]
    logs: Path
