"""One vbench process at a time drives a head: a lock file per domain and command topic.

Held (``flock``) while a backend is open; a backend of another process on the same
head, e.g. another worker of ``vbench run --jobs 2``, is refused at once instead of
mixing its commands in. Within one process (the serial executor, the conformance kit)
the lock is shared: jobs there run one after another.
"""

from __future__ import annotations

import fcntl
import hashlib
import os
import tempfile
from pathlib import Path
from typing import IO

from vbench.api import ComponentError

_held: dict[Path, tuple[IO[str], int]] = {}  # this process's locks and their holders


class HeadLock:
    """An exclusive, non-blocking lock named after the head (shared within the process)."""

    def __init__(self, domain_id: int, command_topic: str) -> None:
        digest = hashlib.sha1(command_topic.encode()).hexdigest()[:10]
        self.path = Path(tempfile.gettempdir()) / f"vbench-ros2-d{domain_id}-{digest}.lock"
        self._held = False
        if self.path in _held:
            file, holders = _held[self.path]
            _held[self.path] = (file, holders + 1)
            self._held = True
            return
        file = open(self.path, "a")  # noqa: SIM115 - held until the last release
        try:
            fcntl.flock(file.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            file.close()
            raise ComponentError(f"another vbench process drives the head of {command_topic} "
                                 f"on ROS domain {domain_id} (lock {self.path}): run the "
                                 f"robot with --jobs 1") from None
        file.write(f"{os.getpid()}\n")
        file.flush()
        _held[self.path] = (file, 1)
        self._held = True

    def release(self) -> None:
        if not self._held:
            return
        self._held = False
        file, holders = _held.pop(self.path)
        if holders > 1:
            _held[self.path] = (file, holders - 1)
        else:
            file.close()
